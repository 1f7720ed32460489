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

/// The entries of `dir` whose names mark a temporary or set-aside output of a run.
fn leftovers(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".rotcal-"))
        .collect()
}

/// Runs `args` (whose output goes into `parent`), waits until its temporary output exists
/// (or `wait_for_staging` is false: a fixed 300 ms), sends SIGINT and returns the exit code.
fn interrupt(
    args: &[&std::ffi::OsStr],
    parent: &std::path::Path,
    wait_for_staging: bool,
) -> Option<i32> {
    let mut child = rotcal()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        let staged = !leftovers(parent).is_empty();
        if (wait_for_staging && staged) || (!wait_for_staging && start.elapsed().as_millis() > 300)
        {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("{args:?} ended before the interrupt: {status:?}");
        }
        assert!(
            start.elapsed().as_secs() < 60,
            "{args:?}: no temporary output appeared"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let killed = Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    out.status.code()
}

#[test]
fn an_interrupted_run_leaves_the_old_output_intact_and_no_partial_files() {
    let dir = tempfile::tempdir().unwrap();
    let old = |name: &str| {
        let folder = dir.path().join(name);
        std::fs::create_dir_all(&folder).unwrap();
        std::fs::write(folder.join("old.txt"), "the earlier run").unwrap();
        folder
    };
    let intact = |folder: &std::path::Path| {
        let names: Vec<_> = std::fs::read_dir(folder)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["old.txt"], "{}", folder.display());
        assert_eq!(
            std::fs::read_to_string(folder.join("old.txt")).unwrap(),
            "the earlier run"
        );
    };
    let os = |s: &'static str| std::ffi::OsStr::new(s);
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scenarios/paper_2d.toml");

    let reproduce = old("report");
    let args = [
        os("reproduce"),
        os("--quick"),
        os("--force"),
        os("--out"),
        reproduce.as_os_str(),
    ];
    assert_eq!(interrupt(&args, dir.path(), true), Some(130));
    intact(&reproduce);

    let bench = old("bench");
    let args = [
        os("bench"),
        os(scenario),
        os("--trials"),
        os("200"),
        os("--force"),
        os("--out"),
        bench.as_os_str(),
    ];
    assert_eq!(interrupt(&args, dir.path(), true), Some(130));
    intact(&bench);

    let simulate = old("simulate");
    let args = [
        os("simulate"),
        os("--step"),
        os("2e-5"),
        os("--force"),
        os("--out"),
        simulate.as_os_str(),
    ];
    assert_eq!(interrupt(&args, dir.path(), true), Some(130));
    intact(&simulate);

    // `plan` stages its file at the end of the search: interrupted during the search (an
    // unsolvable scenario searched for up to 30 s), it leaves the old file alone.
    let blocked = dir.path().join("blocked.toml");
    std::fs::write(
        &blocked,
        std::fs::read_to_string(scenario).unwrap().replace("max_iterations = ", "max_iterations = 100000000 #")
            + "\n[[obstacles]]\nkind = \"rectangle\"\ncenter = [500.0, 500.0]\nsize = [40.0, 1200.0]\n",
    )
    .unwrap();
    let path = dir.path().join("path.csv");
    std::fs::write(&path, "the earlier run").unwrap();
    let args = [
        os("plan"),
        blocked.as_os_str(),
        os("--force"),
        os("--out"),
        path.as_os_str(),
    ];
    assert_eq!(interrupt(&args, dir.path(), false), Some(130));
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "the earlier run");

    assert_eq!(leftovers(dir.path()), Vec::<String>::new());
}

#[test]
fn a_failed_run_leaves_the_old_output_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("simulate");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("old.txt"), "the earlier run").unwrap();
    // The loop diverges after the output folder was staged: nothing of it is left.
    let run = rotcal()
        .args([
            "simulate",
            "--controller",
            "ctc",
            "--step",
            "0.3",
            "--force",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("diverged"));
    assert_eq!(
        std::fs::read_to_string(out.join("old.txt")).unwrap(),
        "the earlier run"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
    assert_eq!(leftovers(dir.path()), Vec::<String>::new());
}

#[test]
fn errors_about_a_file_name_it() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scenarios/paper_2d.toml");
    let text = std::fs::read_to_string(scenario)
        .unwrap()
        .replace("start = [50.0, 50.0]", "start = [500.0, 500.0]")
        + "\n[[obstacles]]\nkind = \"circle\"\ncenter = [500.0, 500.0]\nradius = 30.0\n";
    let collides = write("collides.toml", &text);
    let geometry = write(
        "geometry.urdf",
        r#"<robot name="x"><link name="a"><visual><geometry><box size="-1 1 1"/></geometry></visual></link></robot>"#,
    );
    let looped = write(
        "looped.urdf",
        r#"<robot name="x"><link name="a"/><link name="b"/>
<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
<joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#,
    );
    let sim = dir.path().join("sim");
    let cases: [(&[&std::ffi::OsStr], &std::path::Path, &str); 4] = [
        (
            &["plan".as_ref(), collides.as_os_str()],
            &collides,
            "in collision",
        ),
        (
            &["robot".as_ref(), "info".as_ref(), geometry.as_os_str()],
            &geometry,
            "invalid robot model",
        ),
        (
            &["robot".as_ref(), "info".as_ref(), looped.as_os_str()],
            &looped,
            "kinematic loop",
        ),
        (
            &[
                "simulate".as_ref(),
                "--robot".as_ref(),
                geometry.as_os_str(),
                "--out".as_ref(),
                sim.as_os_str(),
            ],
            &geometry,
            "invalid robot model",
        ),
    ];
    for (args, file, words) in cases {
        let out = rotcal().args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&file.display().to_string()) && stderr.contains(words),
            "{args:?}: {stderr}"
        );
    }
}
