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
    // 3 tasks (robot, corridor, robot+1) × 6 quick settings × 2 seeds.
    assert_eq!(rows, 3 * 6 * 2);
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), header.len(), "{line}");
        if !f[6].is_empty() {
            let error: f64 = f[6].parse().unwrap();
            assert!((0.0..=500.0).contains(&error), "{line}");
        }
    }
    let md = std::fs::read_to_string(dir.path().join("compare.md")).unwrap();
    assert!(md.contains("| robot | 1 | anticipate |"), "{md}");
    for stem in [
        "error-vs-samples-robot",
        "error-vs-samples-corridor-4",
        "memory-vs-dims",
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
