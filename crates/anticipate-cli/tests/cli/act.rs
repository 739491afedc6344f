//! `anticipate act` writes its files with the seeds and every method; its bad flags are
//! refused by name.

use crate::anticipate;

#[test]
fn act_writes_its_files_with_every_method_and_seed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("act");
    let o = anticipate(&[
        "act",
        "--task",
        "arena",
        "--sensors",
        "landmarks",
        "--regime",
        "foraging",
        "--steps",
        "400",
        "--seeds",
        "2",
        "--first-seed",
        "5",
        "--window",
        "50",
        "--rewards",
        "110:390:1;400:120:0.5",
        "--punishments",
        "380:400:1",
        "--start",
        "100:120.5",
        "--spiral",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "per_seed.csv",
        "curves.csv",
        "learning_curves.png",
        "map.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seeds"], serde_json::json!([5, 6]));
    assert_eq!(summary["sensors"], "landmarks");
    assert_eq!(
        summary["layout"]["start"],
        serde_json::json!([100.0, 120.5])
    );
    assert_eq!(summary["agent_params"]["spiral"], 20.0);
    for m in [
        "anticipate",
        "oracle",
        "random",
        "q-learning",
        "sarsa-tiles",
    ] {
        assert!(summary["methods"][m]["bytes"].is_number(), "{m}");
    }
    let csv = std::fs::read_to_string(out.join("per_seed.csv")).unwrap();
    // A header and 2 seeds for each of the 5 methods.
    assert_eq!(csv.lines().count(), 1 + 2 * 5);
}

#[test]
fn act_refuses_flags_of_the_other_task() {
    let o = anticipate(&["act", "--task", "corridor", "--sensors", "landmarks"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--sensors landmarks"));
    let o = anticipate(&["act", "--task", "arena", "--rewards", "1:2:3:4"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--rewards"));
}
