//! `anticipate compare` writes its files, and they parse; bad flags are named.

use crate::anticipate;

#[test]
fn a_quick_compare_writes_files_that_parse() {
    let dir = tempfile::tempdir().unwrap();
    let o = anticipate(&[
        "compare",
        "--quick",
        "--seeds",
        "2",
        "--budget",
        "500",
        "--max-dims",
        "2",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("compare.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[..5], ["task", "dims", "method", "setting", "seed"]);
    let rows = csv.lines().skip(1).count();
    // 5 tasks (robot, corridor-4, corridor-7, arena, robot+1) × 8 quick settings (one per
    // method, the scale-free learner included) × 2 seeds.
    assert_eq!(rows, 5 * 8 * 2);
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), header.len(), "{line}");
        if !f[6].is_empty() {
            // At most the range's diagonal: 500 on a corridor, 500·√2 in the arena.
            let error: f64 = f[6].parse().unwrap();
            let most = if f[1] == "1" {
                500.0
            } else {
                500.0 * 2f64.sqrt() + 0.01
            };
            assert!((0.0..=most).contains(&error), "{line}");
        }
    }
    // The new method on every task, the new tasks with every method.
    let tasks: std::collections::BTreeSet<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(
        tasks.into_iter().collect::<Vec<_>>(),
        ["arena", "corridor-4", "corridor-7", "robot", "robot+1"]
    );
    for task in ["robot", "corridor-7", "arena"] {
        let many = csv
            .lines()
            .filter(|l| l.starts_with(&format!("{task},")) && l.split(',').nth(2) == Some("many"))
            .count();
        assert_eq!(many, 2, "{task}");
    }
    // The arena's read-outs are points of the plane, punishments marked `p`.
    let arena_many = csv
        .lines()
        .find(|l| l.starts_with("arena,2,many,"))
        .unwrap();
    let readout = arena_many.split(',').nth(8).unwrap();
    for found in readout.split_whitespace() {
        let place = found.trim_start_matches('p').split('@').next().unwrap();
        let xy: Vec<f64> = place.split(':').map(|v| v.parse().unwrap()).collect();
        assert_eq!(xy.len(), 2, "{found}");
    }
    let md = std::fs::read_to_string(dir.path().join("compare.md")).unwrap();
    assert!(md.contains("| robot | 1 | anticipate |"), "{md}");
    assert!(md.contains("| arena | 2 | many |"), "{md}");
    for stem in [
        "error-vs-samples-robot",
        "error-vs-samples-corridor-4",
        "error-vs-samples-corridor-7",
        "error-vs-samples-arena",
        "memory-vs-dims",
        "arena-map",
    ] {
        let img = image::open(dir.path().join(format!("{stem}.png")))
            .unwrap()
            .to_rgb8();
        assert!(
            img.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 10_000,
            "{stem} is blank"
        );
    }
}

#[test]
fn bad_compare_flags_are_named() {
    for (args, needle) in [
        (&["--seeds", "0"][..], "invalid --seeds = 0"),
        (&["--budget", "5"][..], "invalid --budget = 5"),
        (&["--max-dims", "9"][..], "invalid --max-dims = 9"),
    ] {
        let mut all = vec!["compare"];
        all.extend_from_slice(args);
        let o = anticipate(&all);
        assert!(!o.status.success());
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{args:?}"
        );
    }
}

/// Regression (issue 9): `compare --quick` wrote into the full run's default folder.
#[test]
fn a_quick_compare_has_a_default_folder_of_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args([
            "compare",
            "--quick",
            "--seeds",
            "1",
            "--budget",
            "100",
            "--max-dims",
            "1",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("out/compare-quick/compare.csv").is_file());
    assert!(!dir.path().join("out/compare").exists());
}
