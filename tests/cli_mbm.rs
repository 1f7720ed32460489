//! `rotcal bench mbm`: a MotionBenchMaker-format file of our own on a URDF robot, joint names
//! in another order than the robot's; per-problem JSON; bad input named.

use std::process::Command;

use serde_json::{json, Value};

fn rotcal() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rotcal"))
}

/// The file's joint order: the robot's reversed.
const NAMES: [&str; 6] = [
    "joint_6", "joint_5", "joint_4", "joint_3", "joint_2", "joint_1",
];

fn reversed(q: [f64; 6]) -> Vec<f64> {
    q.iter().rev().copied().collect()
}

fn problem_file(dir: &std::path::Path) -> std::path::PathBuf {
    let pose = |p: [f64; 3]| json!({"position": p, "orientation_xyzw": [0.0, 0.0, 0.0, 1.0]});
    let wall = json!({"type": "box", "name": "wall", "size": [0.1, 0.5, 0.6],
                      "pose": pose([0.75, 0.0, 0.65]), "frame": "world"});
    let on_base = json!({"type": "box", "name": "post", "size": [0.2, 0.2, 0.2],
                         "pose": pose([0.0, 0.0, 0.3]), "frame": "world"});
    let start = reversed([0.9, -0.2, 0.2, 0.0, 0.6, 0.0]);
    let goal = reversed([-0.9, -0.2, 0.2, 0.0, 0.6, 0.0]);
    let file = json!({
        "format": "mbm-json-v1", "robot": "rotcal6", "scenario": "wall", "frame": "world",
        "joint_names": NAMES,
        "problems": [
            {"id": 1, "start": start, "goal": goal, "obstacles": [wall]},
            {"id": 2, "start": start, "goal": goal, "obstacles": [on_base]},
            {"id": 3, "start": goal, "goal": start, "obstacles": [wall]},
        ],
    });
    let path = dir.join("wall.json");
    std::fs::write(&path, serde_json::to_string(&file).unwrap()).unwrap();
    path
}

#[test]
fn any_problem_file_on_a_urdf_robot_with_per_problem_results() {
    let dir = tempfile::tempdir().unwrap();
    let file = problem_file(dir.path());
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/data/rotcal6.urdf");
    let out = dir.path().join("results");
    let run = rotcal()
        .args(["bench", "mbm"])
        .arg(&file)
        .args(["--robot", urdf, "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let table = String::from_utf8_lossy(&run.stdout);
    assert!(table.contains("| wall |"), "{table}");
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("wall.json")).unwrap()).unwrap();
    let problems = results["problems"].as_array().unwrap();
    assert_eq!(problems.len(), 3);
    assert_eq!(results["summary"]["valid"], 2);
    // The post through the base makes problem 2 invalid; the others are solved, their paths
    // in the file's joint order from start to goal, with a positive clearance.
    assert_eq!(problems[1]["valid"], false);
    for k in [0, 2] {
        let p = &problems[k];
        assert_eq!(p["solved"], true, "{p}");
        let path = p["path"].as_array().unwrap();
        let first: Vec<f64> = serde_json::from_value(path[0].clone()).unwrap();
        let start = if k == 0 {
            reversed([0.9, -0.2, 0.2, 0.0, 0.6, 0.0])
        } else {
            reversed([-0.9, -0.2, 0.2, 0.0, 0.6, 0.0])
        };
        assert!(first.iter().zip(&start).all(|(a, b)| (a - b).abs() < 1e-9));
        let clearance = p["clearance_m"].as_f64().unwrap();
        assert!(clearance > 0.0 && clearance < 1.0, "{clearance}");
    }
}

#[test]
fn bad_mbm_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = problem_file(dir.path());
    let missing = dir.path().join("nope.urdf");
    let run = rotcal()
        .args(["bench", "mbm"])
        .arg(&file)
        .arg("--robot")
        .arg(&missing)
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("nope.urdf"));
    // Joint names that the robot does not have.
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("joint_6", "joint_9");
    std::fs::write(&file, text).unwrap();
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/data/rotcal6.urdf");
    let run = rotcal()
        .args(["bench", "mbm"])
        .arg(&file)
        .args(["--robot", urdf])
        .output()
        .unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("joint_9") && err.contains("wall.json"),
        "{err}"
    );
}

#[test]
fn hostile_mbm_arguments_and_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = problem_file(dir.path());
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/data/rotcal6.urdf");
    let run = |extra: &[&str], file: &std::path::Path| {
        rotcal()
            .args(["bench", "mbm"])
            .arg(file)
            .args(["--robot", urdf])
            .args(extra)
            .output()
            .unwrap()
    };
    for (extra, expected) in [
        (&["--max-time", "nan"][..], "max-time"),
        (&["--max-time", "inf"][..], "max-time"),
        (&["--max-time=-1"][..], "max-time"),
        (&["--max-time", "1e308"][..], "max-time"),
        (&["--resolution", "nan"][..], "resolution"),
        (&["--resolution", "0"][..], "resolution"),
        (&["--resolution=-0.02"][..], "resolution"),
        (&["--resolution", "1e-9"][..], "resolution"),
        (&["--resolution", "5"][..], "resolution"),
        (&["--range", "nan"][..], "range"),
        (&["--range", "0"][..], "range"),
        (&["--range=-1"][..], "range"),
        (&["--range", "1e9"][..], "range"),
        (&["--range", "inf"][..], "range"),
        (&["--range", "x"][..], "range"),
        (&["--max-problems=-1"][..], "max-problems"),
        (&["--seed", "x"][..], "seed"),
        (&["--motion-check", "sometimes"][..], "motion-check"),
    ] {
        let out = run(extra, &file);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{extra:?} accepted");
        assert!(err.contains(expected), "{extra:?}: {err}");
    }
    // Malformed, truncated, short and out-of-range problem files name the file.
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("0.6,"));
    for (name, bad) in [
        ("truncated.json", text[..text.len() / 2].to_string()),
        ("not_json.json", "mbm".to_string()),
        ("short.json", text.replacen("0.6,", "", 1)),
        // A configuration far outside the joint limits.
        ("huge.json", text.replacen("0.6,", "1e308,", 1)),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, bad).unwrap();
        let out = run(&[], &path);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name} accepted");
        assert!(err.contains(name), "{name}: {err}");
    }
}
