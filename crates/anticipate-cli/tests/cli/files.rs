//! `anticipate koala` writes every file, and they parse.

use crate::anticipate;

fn not_blank(path: &std::path::Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert!(img.width() >= 800 && img.height() >= 400);
    let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    let total = (img.width() * img.height()) as usize;
    assert!(
        white < total * 98 / 100,
        "{} is nearly blank",
        path.display()
    );
    // Several colours: the curves, not just axes.
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort();
    colours.dedup();
    assert!(
        colours.len() > 20,
        "{}: {} colours",
        path.display(),
        colours.len()
    );
}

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
