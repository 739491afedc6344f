//! `anticipate koala` writes every file, and they parse.

use crate::{anticipate, not_blank};

#[test]
fn koala_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k");
    let o = anticipate(&[
        "koala",
        "--sweeps",
        "6",
        "--seed",
        "9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(
        stdout.contains("desired_max") && stdout.contains("discount") && stdout.contains("power"),
        "{stdout}"
    );
    for stem in [
        "fig9",
        "fig10-power",
        "fig10-discount",
        "fig11-power",
        "fig11-discount",
    ] {
        not_blank(&out.join(format!("{stem}.png")));
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("</svg>"));
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seed"], 9);
    assert_eq!(summary["steps"], 1200);
    assert_eq!(
        summary["parameters"],
        serde_json::json!({"k": 400.0, "gamma": 0.9, "l": 0.1})
    );
    assert_eq!(summary["boxes"], serde_json::json!([75.0, 425.0]));
    for rule in ["power", "discount"] {
        for field in ["desired_max", "desired_min", "avoided_max", "avoided_min"] {
            let v = summary["rules"][rule][field]
                .as_f64()
                .unwrap_or_else(|| panic!("{rule}.{field}"));
            assert!((-50.0..=550.0).contains(&v), "{rule}.{field} = {v}");
        }
        assert!(
            summary["rules"][rule]["checks"]["sweeps_checked"]
                .as_u64()
                .unwrap()
                >= 4
        );
    }
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 5 + 12);
    assert_eq!(&header[..5], ["t", "sweep", "position", "S", "r"]);
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 1200);
    for row in rows {
        let fields: Vec<f64> = row.split(',').map(|f| f.parse().unwrap()).collect();
        assert_eq!(fields.len(), header.len());
    }
}

#[test]
fn one_rule_only_and_no_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let o = anticipate(&[
        "koala",
        "--steps",
        "500",
        "--forgetting",
        "power",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("fig9.png").exists());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["rules"]["power"].is_object());
    assert!(summary["rules"].get("discount").is_none());
}

/// The rows of a CSV file with a header, as columns by name.
fn columns(path: &std::path::Path) -> std::collections::HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut out: std::collections::HashMap<String, Vec<f64>> =
        header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for line in lines {
        for (h, v) in header.iter().zip(line.split(',')) {
            out.get_mut(h).unwrap().push(v.parse().unwrap());
        }
    }
    out
}

/// Regression (issue 9): koala's trace began with a `# seed=…` line, which `learn` could
/// not read. Now `learn` reads it as it is and, with the same (default) parameters,
/// learns exactly koala's `discount` columns.
#[test]
fn learn_on_a_koala_trace_reproduces_its_discount_columns() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k");
    let o = anticipate(&[
        "koala",
        "--steps",
        "3000",
        "--seed",
        "4",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let learned = dir.path().join("learned.csv");
    let o = anticipate(&[
        "learn",
        "--input",
        out.join("trace.csv").to_str().unwrap(),
        "--sensation",
        "S",
        "--reward",
        "r",
        "--trace",
        learned.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (koala, learn) = (columns(&out.join("trace.csv")), columns(&learned));
    for name in anticipate::OUTPUTS {
        let (k, l) = (
            &koala[&format!("discount_{name}")],
            &learn[&format!("{name}_S")],
        );
        assert_eq!(k.len(), 3000);
        // Bit for bit: both files print numbers that read back exactly.
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(k), bits(l), "{name}");
    }
    // The power rule learns something else: the comparison can tell them apart.
    assert_ne!(koala["power_desired"], learn["desired_S"]);
}

/// The files in `dir`, but the folder's lock (`.anticipate.lock`, which stays, as a state's
/// lock does): a partial file left behind would show here.
fn files_in(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".anticipate.lock")
        .collect();
    names.sort();
    names
}

/// Regression (issue 9): a run into a folder that held another run's files left them
/// mixed (seed 1's fig10-power.* beside seed 2's discount figures). Each run now leaves a
/// complete, self-consistent folder, says what it removed and overwrote, and touches no
/// file that is not koala's.
#[test]
fn koala_into_a_used_folder_leaves_only_its_own_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k");
    let path = out.to_str().unwrap();
    let o = anticipate(&["koala", "--steps", "400", "--seed", "1", "--out", path]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("overwriting"));
    let mut all = files_in(&out);
    assert_eq!(all.len(), 2 + 2 * 5, "{all:?}");
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = anticipate(&[
        "koala",
        "--steps",
        "400",
        "--seed",
        "2",
        "--forgetting",
        "discount",
        "--out",
        path,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("removed")
            && [
                "fig10-power.png",
                "fig10-power.svg",
                "fig11-power.png",
                "fig11-power.svg"
            ]
            .iter()
            .all(|f| stderr.contains(f)),
        "{stderr}"
    );
    assert!(
        stderr.contains("overwriting") && stderr.contains("fig10-discount.png"),
        "{stderr}"
    );
    all.retain(|f| !f.contains("power"));
    all.push("notes.txt".into());
    all.sort();
    assert_eq!(files_in(&out), all);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seed"], 2);
    // Without figures, no figure of an earlier run stays.
    let o = anticipate(&["koala", "--steps", "400", "--no-plots", "--out", path]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(files_in(&out), ["notes.txt", "summary.json", "trace.csv"]);
}

/// A second run into a folder in use is refused before it runs, and an output written whole
/// or not at all: a cold test found two `act` runs into one folder mixing their files (a
/// `curves.csv` of both), and a killed run's half file under the real name.
#[test]
fn a_folder_in_use_is_refused_and_outputs_are_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    std::fs::create_dir(&out).unwrap();
    let lock = std::fs::File::create(out.join(".anticipate.lock")).unwrap();
    lock.try_lock().unwrap();
    let path = out.to_str().unwrap();
    let o = anticipate(&["act", "--steps", "300", "--seeds", "1", "--out", path]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("is in use by another run"), "{stderr}");
    assert_eq!(files_in(&out), Vec::<String>::new(), "nothing written");
    lock.unlock().unwrap();
    let o = anticipate(&["act", "--steps", "300", "--seeds", "1", "--out", path]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        files_in(&out),
        [
            "curves.csv",
            "learning_curves.png",
            "learning_curves.svg",
            "per_seed.csv",
            "summary.json"
        ]
    );
}

/// `compare`, `study` and `parameters` name their files together once all are written: a
/// write that fails half-way (here a figure whose name is taken by a folder, which only the
/// run knows it will draw) leaves every file of the run before as it was. A cold test had
/// found a killed run's new table beside the old one's figures. An output the command always
/// writes is checked before the run.
#[test]
fn compare_and_study_replace_their_files_all_together_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let path = out.to_str().unwrap();
    let compare = [
        "compare",
        "--quick",
        "--seeds",
        "1",
        "--budget",
        "100",
        "--max-dims",
        "1",
        "--out",
        path,
    ];
    let o = anticipate(&compare);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in ["compare.csv", "compare.md"] {
        std::fs::write(out.join(name), "before\n").unwrap();
    }
    // Drawn after the table and its CSV are written.
    std::fs::remove_file(out.join("error-vs-samples-robot.svg")).unwrap();
    std::fs::create_dir(out.join("error-vs-samples-robot.svg")).unwrap();
    let o = anticipate(&compare);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("error-vs-samples-robot.svg"), "{stderr}");
    for name in ["compare.csv", "compare.md"] {
        assert_eq!(
            std::fs::read_to_string(out.join(name)).unwrap(),
            "before\n",
            "{name}"
        );
    }
    let temporaries: Vec<String> = files_in(&out)
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert_eq!(temporaries, Vec::<String>::new(), "no temporary is left");
    // Known before the run: refused at once, with the flag and the file named.
    std::fs::remove_file(out.join("compare.md")).unwrap();
    std::fs::create_dir(out.join("compare.md")).unwrap();
    let o = anticipate(&compare);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("invalid --out") && stderr.contains("compare.md"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("compare.csv")).unwrap(),
        "before\n"
    );

    let out = dir.path().join("s");
    let path = out.to_str().unwrap();
    let study = ["study", "--seeds", "1", "--sweeps", "2", "--out", path];
    std::fs::create_dir_all(out.join("study.md")).unwrap();
    std::fs::write(out.join("study.csv"), "before\n").unwrap();
    let o = anticipate(&study);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("invalid --out") && stderr.contains("study.md"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("study.csv")).unwrap(),
        "before\n"
    );
    std::fs::remove_dir(out.join("study.md")).unwrap();
    let o = anticipate(&study);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read_to_string(out.join("study.csv"))
        .unwrap()
        .starts_with("factor,"));
    assert!(out.join("study.md").is_file());
}

/// `parameters` too: a figure that cannot be written (its name taken by a folder) leaves
/// the table and the figures of before; a run that succeeds removes the figures of an
/// earlier run that it did not draw again, and no other file.
#[test]
fn parameters_replaces_its_files_all_together_and_then_removes_stale_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    std::fs::create_dir(&out).unwrap();
    for name in ["parameters.md", "trace-gone.png", "notes.png"] {
        std::fs::write(out.join(name), "before\n").unwrap();
    }
    std::fs::create_dir(out.join("trace-pendulum.svg")).unwrap();
    let parameters = ["parameters", "--seeds", "1", "--out", out.to_str().unwrap()];
    let o = anticipate(&parameters);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("trace-pendulum.svg"), "{stderr}");
    assert_eq!(
        files_in(&out),
        [
            "notes.png",
            "parameters.md",
            "trace-gone.png",
            "trace-pendulum.svg"
        ],
        "nothing named, no temporary left"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("parameters.md")).unwrap(),
        "before\n"
    );
    std::fs::remove_dir(out.join("trace-pendulum.svg")).unwrap();
    let o = anticipate(&parameters);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = files_in(&out);
    assert!(!files.contains(&"trace-gone.png".to_string()), "{files:?}");
    assert!(files.contains(&"notes.png".to_string()), "{files:?}");
    assert!(
        files.contains(&"trace-pendulum.svg".to_string()),
        "{files:?}"
    );
    assert!(std::fs::read_to_string(out.join("parameters.md"))
        .unwrap()
        .starts_with("Seeds 1–1"));
}
