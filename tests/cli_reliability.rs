//! The `rotcal` binary on hostile input and failing outputs: a closed pipe or a full disk on
//! standard output, an output path that is the input, an unsolved plan, CSV files with a
//! byte-order mark or CR line endings.

use std::io::Read;
use std::process::{Command, Stdio};

fn rotcal() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rotcal"))
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    // `rotcal robot urdf rotcal6 | head -c 10`: the reader goes away after a few bytes.
    let mut child = rotcal()
        .args(["robot", "urdf", "rotcal6"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 10];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "status {:?}: {stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{stderr}");

    if std::path::Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = rotcal()
            .args(["robot", "info", "rotcal6"])
            .stdout(full)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("standard output"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn an_output_that_is_the_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("tcp.csv");
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/data/examples/tcp.csv");
    std::fs::copy(data, &csv).unwrap();
    let before = std::fs::read(&csv).unwrap();
    let out = rotcal()
        .args(["calibrate", "tcp"])
        .arg(&csv)
        .arg("--out")
        .arg(dir.path().join(".").join("tcp.csv"))
        .arg("--force")
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("overwrite the input"));
    assert_eq!(std::fs::read(&csv).unwrap(), before);
}

#[test]
fn csv_with_a_byte_order_mark_and_cr_line_endings_reads_like_the_plain_file() {
    let dir = tempfile::tempdir().unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/data/examples/tcp.csv");
    let plain = std::fs::read_to_string(data).unwrap();
    let run = |text: String| {
        let file = dir.path().join("in.csv");
        std::fs::write(&file, text).unwrap();
        let out = rotcal()
            .args(["calibrate", "tcp"])
            .arg(&file)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let expected = run(plain.clone());
    assert_eq!(run(format!("\u{feff}{plain}")), expected);
    assert_eq!(run(plain.replace('\n', "\r\n")), expected);
    assert_eq!(run(plain.replace('\n', "\r")), expected);
}

#[test]
fn an_unsolved_plan_exits_non_zero_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("walled.toml");
    std::fs::write(
        &scenario,
        r#"name = "walled"
lower = [0.0, 0.0]
upper = [1000.0, 1000.0]
start = [50.0, 50.0]
goal = [800.0, 800.0]

[settings]
step = 50.0
max_iterations = 300
distance_gain = 1.0
environment_gain = 3.0
trials = 1

[[obstacles]]
kind = "rectangle"
center = [500.0, 500.0]
size = [40.0, 1200.0]
"#,
    )
    .unwrap();
    let path = dir.path().join("path.csv");
    let log = dir.path().join("plan.mcap");
    let out = rotcal()
        .arg("plan")
        .arg(&scenario)
        .arg("--out")
        .arg(&path)
        .arg("--mcap")
        .arg(&log)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no path found"), "{stderr}");
    assert!(!path.exists() && !log.exists());
}

#[test]
fn a_simulation_with_a_useless_step_fails_instead_of_reporting_zero_error() {
    let dir = tempfile::tempdir().unwrap();
    for step in ["10", "0.3"] {
        let out = rotcal()
            .args(["simulate", "--controller", "ctc", "--step", step, "--out"])
            .arg(dir.path().join(step))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "--step {step}: {stderr}");
        assert!(
            stderr.contains("steps") || stderr.contains("diverged"),
            "--step {step}: {stderr}"
        );
    }
}

#[test]
fn an_mcap_path_that_cannot_be_written_is_a_clean_error() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scenarios/paper_2d.toml");
    let missing = dir.path().join("no/such/folder/plan.mcap");
    let out = rotcal()
        .args(["plan", scenario, "--mcap"])
        .arg(&missing)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("plan.mcap") && !stderr.contains("panicked"),
        "{stderr}"
    );
    // A folder given as the file.
    let out = rotcal()
        .args(["plan", scenario, "--mcap"])
        .arg(dir.path())
        .arg("--force")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}
