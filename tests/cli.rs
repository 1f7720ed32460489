//! The `rotcal` binary: reproduce writes its report and refuses to overwrite; robot info.

use std::process::Command;

fn rotcal() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rotcal"))
}

#[test]
fn reproduce_quick_writes_report_and_protects_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let status = rotcal()
        .args(["reproduce", "--quick", "--trials", "200", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Table 1"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("kinematics.json")).unwrap())
            .unwrap();
    assert_eq!(json["trials"], 200);
    assert_eq!(json["analytic"]["generating_found"], 200);
    assert!(report.contains("Table 7"));
    assert!(report.contains("improved nine-point"));
    assert!(report.contains("Table 5") && report.contains("Table 6"));
    assert!(report.contains("Table 8") && report.contains("Table 9"));
    let alignment: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("alignment.json")).unwrap())
            .unwrap();
    assert!(alignment["table9"]["mean_distance_mm"].as_f64().unwrap() < 0.2);
    assert!(out.join("figure13_alignment.svg").is_file());
    let table5 = std::fs::read_to_string(out.join("table5.csv")).unwrap();
    assert!(table5.lines().count() >= 5, "{table5}");
    let nine: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("nine_point.json")).unwrap())
            .unwrap();
    for row in nine["rows"].as_array().unwrap() {
        assert!(row["improved_rms_m"].as_f64().unwrap() < row["plain_rms_m"].as_f64().unwrap());
    }
    let table7: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("table7.json")).unwrap()).unwrap();
    assert_eq!(table7["joints"].as_array().unwrap().len(), 6);
    let series = std::fs::read_to_string(out.join("tracking.csv")).unwrap();
    assert!(series.starts_with("time,q1_desired") && series.lines().count() > 400);
    let again = rotcal()
        .args(["reproduce", "--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let forced = rotcal()
        .args(["reproduce", "--quick", "--trials", "50", "--force", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(forced.success());
}

#[test]
fn robot_info_and_bad_models() {
    let out = rotcal()
        .args(["robot", "info", "rotcal6"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("joint_6") && text.contains("closed form"),
        "{text}"
    );
    let bad = rotcal()
        .args(["robot", "info", "no_such_robot"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown built-in robot"));
    let missing = rotcal()
        .args(["robot", "info", "/nonexistent/arm.urdf"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&missing.stderr).contains("cannot read"));
}

#[test]
fn plan_and_bench_commands() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scenarios/paper_2d.toml");
    let path = dir.path().join("path.csv");
    let out = rotcal()
        .args(["plan", scenario, "--seed", "1", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("solved true"));
    let text = std::fs::read_to_string(&path).unwrap();
    let states: Vec<&str> = text.lines().collect();
    assert_eq!(states.first(), Some(&"50.000000,50.000000"));
    assert_eq!(states.last(), Some(&"800.000000,800.000000"));
    let again = rotcal()
        .args(["plan", scenario, "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        !again.status.success(),
        "must not overwrite without --force"
    );
    let bench = rotcal()
        .args([
            "bench",
            scenario,
            "--trials",
            "2",
            "--no-ablations",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        bench.status.success(),
        "{}",
        String::from_utf8_lossy(&bench.stderr)
    );
    assert!(String::from_utf8_lossy(&bench.stdout).contains("RRT-Connect"));
    assert!(dir.path().join("paper-2d.csv").is_file());
    let bad = rotcal()
        .args(["plan", "/nonexistent.toml"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
}
