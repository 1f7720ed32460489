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
    // Issue 20: the insertion rate, and the identification section (the complete model ends
    // below the D-H one, both below the nominal arm).
    assert!(alignment["table9"]["insertion_rate"].as_f64().is_some());
    assert!(report.contains("Kinematic identification"));
    let ident: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("identification.json")).unwrap())
            .unwrap();
    let rms = |k: &str| ident["validation_rms_m"][k].as_f64().unwrap();
    assert!(rms("complete") < rms("dh") && rms("dh") < rms("nominal"));
    for figure in [
        "figure7_planners_2d.svg",
        "figure8_planners_3d.svg",
        "figure9_joint1_angle.svg",
        "figure10_joint1_error.svg",
        "figure11_joint_errors_ctc.svg",
        "figure11_joint_errors_pid.svg",
        "figure12_joint_velocities.svg",
        "figure13_alignment.svg",
        "figure_registration.svg",
    ] {
        let svg =
            std::fs::read_to_string(out.join(figure)).unwrap_or_else(|e| panic!("{figure}: {e}"));
        assert!(svg.starts_with("<svg") && svg.len() > 5_000, "{figure}");
        assert!(report.contains(figure), "report.md must name {figure}");
    }
    for t in 2..=9 {
        assert!(report.contains(&format!("Table {t}")), "Table {t}");
    }
    check_mcap(&out);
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
    // --force replaces the folder as a whole: no file of the earlier run survives.
    std::fs::write(out.join("stale.txt"), "from an earlier run").unwrap();
    let forced = rotcal()
        .args(["reproduce", "--quick", "--trials", "50", "--force", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(forced.success());
    assert!(!out.join("stale.txt").exists() && out.join("report.md").is_file());
}

/// Reads `rotcal.mcap` back and checks the message count of every topic against what the
/// report's JSON says was logged, the schemas, and the point clouds' payloads.
fn check_mcap(out: &std::path::Path) {
    use base64::Engine as _;
    use std::collections::BTreeMap;
    let bytes = std::fs::read(out.join("rotcal.mcap")).unwrap();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut schemas: BTreeMap<String, String> = BTreeMap::new();
    let mut clouds: BTreeMap<String, Vec<[f32; 3]>> = BTreeMap::new();
    let mut tcp_line_points = 0;
    let mut transforms_per_message: BTreeMap<usize, usize> = BTreeMap::new();
    let mut first_log_time = u64::MAX;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        assert_eq!(m.channel.message_encoding, "json");
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        schemas.insert(topic.clone(), schema.name.clone());
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        first_log_time = first_log_time.min(m.log_time);
        if schema.name == "foxglove.FrameTransforms" {
            *transforms_per_message
                .entry(v["transforms"].as_array().unwrap().len())
                .or_default() += 1;
        }
        if schema.name == "foxglove.PointCloud" {
            assert_eq!(v["point_stride"], 12);
            let data = base64::engine::general_purpose::STANDARD
                .decode(v["data"].as_str().unwrap())
                .unwrap();
            let pts = data
                .chunks_exact(12)
                .map(|c| {
                    std::array::from_fn(|i| {
                        f32::from_le_bytes(c[4 * i..4 * i + 4].try_into().unwrap())
                    })
                })
                .collect();
            clouds.insert(topic.clone(), pts);
        }
        if topic == "/arm_path/scene" {
            for e in v["entities"].as_array().unwrap() {
                for l in e["lines"].as_array().unwrap() {
                    tcp_line_points += l["points"].as_array().unwrap().len();
                }
            }
        }
        *counts.entry(topic).or_default() += 1;
    }
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(name)).unwrap()).unwrap()
    };
    let arm = read("arm_path.json");
    let planned = arm["logged_states"].as_u64().unwrap() as usize;
    let registration = read("registration.json");
    let frames = rotcal::core::robots::rotcal6().frames().len();
    // Table 7 run: 4.5 s at 1 kHz, joint states every 10 ms, link poses every 20 ms; the
    // planned move: joint states every state, link poses every other one; one camera pose.
    let samples: usize = 4501;
    let joint_states = samples.div_ceil(10);
    let instants = samples.div_ceil(20) + planned.div_ceil(2);
    let tf = instants + 1;
    let expected: BTreeMap<String, usize> = [
        ("/tf", tf),
        ("/scene", 1),
        ("/arm_path/scene", 1),
        ("/pointcloud/scene", 1),
        ("/pointcloud/template", 1),
        ("/joint_states/desired", joint_states),
        ("/joint_states/ctc", joint_states),
        ("/joint_states/pid", joint_states),
        ("/joint_states/planned", planned),
    ]
    .into_iter()
    .map(|(t, n)| (t.to_string(), n))
    .collect();
    assert_eq!(counts, expected);
    for (topic, schema) in [
        ("/tf", "foxglove.FrameTransforms"),
        ("/scene", "foxglove.SceneUpdate"),
        ("/arm_path/scene", "foxglove.SceneUpdate"),
        ("/pointcloud/scene", "foxglove.PointCloud"),
        ("/joint_states/ctc", "foxglove.JointStates"),
    ] {
        assert_eq!(schemas[topic], schema);
    }
    assert_eq!(tcp_line_points, planned);
    // Every link pose of an instant in one message; the camera pose on its own.
    assert_eq!(
        transforms_per_message,
        [(1, 1), (frames, instants)].into_iter().collect()
    );
    // Log times are wall-clock times (after 2020-01-01), not seconds from 0.
    assert!(
        first_log_time > 1_577_836_800_000_000_000,
        "{first_log_time}"
    );
    let scene = &clouds["/pointcloud/scene"];
    assert_eq!(
        scene.len() as u64,
        registration["scene_points"].as_u64().unwrap()
    );
    // The registered template lies on the measured surface: every tenth template point has a
    // scene point within 2 mm.
    let template = &clouds["/pointcloud/template"];
    assert!(template.len() >= 1000);
    let near = template
        .iter()
        .step_by(10)
        .filter(|t| {
            scene
                .iter()
                .any(|p| (0..3).map(|i| (p[i] - t[i]).powi(2)).sum::<f32>() < 2e-3f32.powi(2))
        })
        .count();
    // A single view sees about half of the part.
    let checked = template.len().div_ceil(10);
    assert!(near * 10 > checked * 4, "{near} of {checked}");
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
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("arm.urdf");
    let write = |force: bool| {
        let mut c = rotcal();
        c.args(["robot", "urdf", "rotcal6", "--out"]).arg(&urdf);
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    assert!(write(false).status.success());
    let text = std::fs::read_to_string(&urdf).unwrap();
    assert!(text.contains("<robot name=\"rotcal6\">"), "{text}");
    let again = write(false);
    assert!(!again.status.success() && String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(write(true).status.success());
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
        .arg(dir.path().join("bench"))
        .output()
        .unwrap();
    assert!(
        bench.status.success(),
        "{}",
        String::from_utf8_lossy(&bench.stderr)
    );
    assert!(String::from_utf8_lossy(&bench.stdout).contains("RRT-Connect"));
    assert!(dir.path().join("bench/paper-2d.csv").is_file());
    // A folder holding other files is replaced only with --force (as a whole).
    let refused = rotcal()
        .args([
            "bench",
            scenario,
            "--trials",
            "1",
            "--no-ablations",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("not empty (use --force"));
    assert!(path.is_file());
    let bad = rotcal()
        .args(["plan", "/nonexistent.toml"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
}

// ---------------------------------------------------------------------------------------------
// Calibration examples: data/examples/*.csv are generated here from known ground truth
// (ROTCAL_WRITE_EXAMPLES=1 rewrites them); the test checks the shipped files are exactly what
// the generator gives and that `rotcal calibrate` recovers the truth from them.

mod examples {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::fmt::Write as _;

    /// Pixel → robot truth of the nine-point example: x = A (u, v) + c (m).
    pub const NINE_A: [[f64; 2]; 2] = [[2.4e-4, -1.3e-4], [1.25e-4, 2.2e-4]];
    pub const NINE_C: [f64; 2] = [0.45, -0.12];
    /// Tool offset (flange frame) and pivot point (world) of the TCP example, m.
    pub const TCP_TOOL: [f64; 3] = [0.012, -0.004, 0.118];
    pub const TCP_PIVOT: [f64; 3] = [0.65, 0.05, 0.21];

    const HEADER: &str =
        "# generated by tests/cli.rs (module examples) from known ground truth; see data/examples/README.md\n";

    fn gauss(rng: &mut ChaCha8Rng) -> f64 {
        // Box-Muller.
        let u1 = 1.0 - rng.random::<f64>();
        let u2 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    fn random_rotation(rng: &mut ChaCha8Rng, max_angle: f64) -> UnitQuaternion<f64> {
        let axis = Vector3::new(gauss(rng), gauss(rng), gauss(rng)).normalize();
        UnitQuaternion::from_scaled_axis(axis * rng.random_range(0.3..1.0) * max_angle)
    }

    fn pose_fields(p: &Isometry3<f64>) -> String {
        let t = p.translation.vector;
        let q = p.rotation.coords;
        format!(
            "{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9}",
            t.x, t.y, t.z, q.x, q.y, q.z, q.w
        )
    }

    /// 3 x 3 marks, robot coordinates with 0.02 mm noise.
    pub fn nine_point() -> String {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut s = format!("{HEADER}u,v,x,y\n");
        for v in [300.0, 540.0, 780.0] {
            for u in [400.0, 960.0, 1520.0] {
                let x = NINE_A[0][0] * u + NINE_A[0][1] * v + NINE_C[0] + 2e-5 * gauss(&mut rng);
                let y = NINE_A[1][0] * u + NINE_A[1][1] * v + NINE_C[1] + 2e-5 * gauss(&mut rng);
                let _ = writeln!(s, "{u:.3},{v:.3},{x:.9},{y:.9}");
            }
        }
        s
    }

    pub fn tcp_tool() -> Vector3<f64> {
        Vector3::from(TCP_TOOL)
    }

    /// 12 flange poses, tool pointing down and tilted up to 40°, the TCP on the pivot point
    /// (0.05 mm position noise).
    pub fn tcp() -> String {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let mut s = format!("{HEADER}x,y,z,qx,qy,qz,qw\n");
        for _ in 0..12 {
            let r = random_rotation(&mut rng, 40f64.to_radians()) * down;
            let noise = Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)) * 5e-5;
            let p = Vector3::from(TCP_PIVOT) - r * tcp_tool() + noise;
            let _ = writeln!(
                s,
                "{}",
                pose_fields(&Isometry3::from_parts(Translation3::from(p), r))
            );
        }
        s
    }

    /// X (gripper ← camera) and T (base ← target) of the eye-in-hand example.
    pub fn eye_in_hand_truth() -> (Isometry3<f64>, Isometry3<f64>) {
        (
            Isometry3::from_parts(
                Translation3::new(0.03, -0.02, 0.09),
                UnitQuaternion::from_euler_angles(0.05, -0.1, 1.57),
            ),
            Isometry3::from_parts(
                Translation3::new(0.8, 0.1, 0.0),
                UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3),
            ),
        )
    }

    /// X (base ← camera) and T (gripper ← target) of the eye-to-hand example.
    pub fn eye_to_hand_truth() -> (Isometry3<f64>, Isometry3<f64>) {
        (
            Isometry3::from_parts(
                Translation3::new(1.4, 0.2, 0.9),
                UnitQuaternion::from_euler_angles(-2.4, 0.1, 1.7),
            ),
            Isometry3::from_parts(
                Translation3::new(0.0, 0.01, 0.06),
                UnitQuaternion::from_euler_angles(0.0, 0.0, 0.4),
            ),
        )
    }

    /// 10 robot poses around (0.7, 0.1, 0.5) m, flange down, turned up to 30°; the camera's
    /// view of the target with 0.1 mm / 0.01° noise.
    pub fn hand_eye(eye_in_hand: bool) -> String {
        let mut rng = ChaCha8Rng::seed_from_u64(if eye_in_hand { 21 } else { 22 });
        let (x, t) = if eye_in_hand {
            eye_in_hand_truth()
        } else {
            eye_to_hand_truth()
        };
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let mut s = format!("{HEADER}x,y,z,qx,qy,qz,qw,tx,ty,tz,tqx,tqy,tqz,tqw\n");
        for _ in 0..10 {
            let p = Vector3::new(0.7, 0.1, 0.5)
                + Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)) * 0.05;
            let g = Isometry3::from_parts(
                Translation3::from(p),
                random_rotation(&mut rng, 30f64.to_radians()) * down,
            );
            // Eye-in-hand: G X C = T; eye-to-hand: G⁻¹ X C = T.
            let c = if eye_in_hand {
                x.inverse() * g.inverse() * t
            } else {
                x.inverse() * g * t
            };
            let noise = Isometry3::from_parts(
                Translation3::from(
                    Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)) * 1e-4,
                ),
                UnitQuaternion::from_scaled_axis(
                    Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng))
                        * 0.01f64.to_radians(),
                ),
            );
            let _ = writeln!(s, "{},{}", pose_fields(&g), pose_fields(&(c * noise)));
        }
        s
    }

    /// Every example file: name and generated contents.
    pub fn all() -> Vec<(&'static str, String)> {
        vec![
            ("nine_point.csv", nine_point()),
            ("tcp.csv", tcp()),
            ("hand_eye_in_hand.csv", hand_eye(true)),
            ("hand_eye_to_hand.csv", hand_eye(false)),
        ]
    }
}

fn parse_numbers(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect()
}

fn json_file(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn json_pose(v: &serde_json::Value) -> nalgebra::Isometry3<f64> {
    let t: Vec<f64> = serde_json::from_value(v["translation"].clone()).unwrap();
    let q: Vec<f64> = serde_json::from_value(v["quaternion_xyzw"].clone()).unwrap();
    nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(t[0], t[1], t[2]),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[3], q[0], q[1], q[2],
        )),
    )
}

#[test]
fn calibration_examples_are_generated_from_truth_and_recovered() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/examples");
    let write = std::env::var_os("ROTCAL_WRITE_EXAMPLES").is_some();
    for (name, text) in examples::all() {
        let path = dir.join(name);
        if write {
            std::fs::write(&path, &text).unwrap();
        }
        let shipped = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (regenerate with ROTCAL_WRITE_EXAMPLES=1)",
                path.display()
            )
        });
        let (a, b) = (parse_numbers(&shipped), parse_numbers(&text));
        assert_eq!(a.len(), b.len(), "{name}: rows differ from the generator");
        for (ra, rb) in a.iter().zip(&b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() < 1e-8, "{name}: {x} vs generated {y}");
            }
        }
    }
    let out = tempfile::tempdir().unwrap();
    let calibrate = |args: &[&str], file: &str| -> serde_json::Value {
        let json = out.path().join(format!("{}-{file}.json", args.join("_")));
        let o = rotcal()
            .arg("calibrate")
            .args(args)
            .arg(dir.join(file))
            .arg("--out")
            .arg(&json)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        json_file(&json)
    };

    let nine = calibrate(&["nine-point"], "nine_point.csv");
    let h: Vec<Vec<f64>> = serde_json::from_value(nine["matrix"].clone()).unwrap();
    for (u, v) in [(1000.0, 600.0), (450.0, 310.0), (1500.0, 770.0)] {
        let w = h[2][0] * u + h[2][1] * v + h[2][2];
        for (i, c) in [0usize, 1].iter().enumerate() {
            let got = (h[*c][0] * u + h[*c][1] * v + h[*c][2]) / w;
            let truth =
                examples::NINE_A[i][0] * u + examples::NINE_A[i][1] * v + examples::NINE_C[i];
            assert!((got - truth).abs() < 5e-5, "nine-point: {got} vs {truth}");
        }
    }
    assert!(nine["rms_m"].as_f64().unwrap() < 5e-5);

    let tcp = calibrate(&["tcp"], "tcp.csv");
    let tool: Vec<f64> = serde_json::from_value(tcp["tool_offset_m"].clone()).unwrap();
    let pivot: Vec<f64> = serde_json::from_value(tcp["pivot_point_m"].clone()).unwrap();
    for k in 0..3 {
        assert!((tool[k] - examples::TCP_TOOL[k]).abs() < 2e-4, "{tool:?}");
        assert!(
            (pivot[k] - examples::TCP_PIVOT[k]).abs() < 2e-4,
            "{pivot:?}"
        );
    }

    for (mode, file, (x, t)) in [
        (
            "eye-in-hand",
            "hand_eye_in_hand.csv",
            examples::eye_in_hand_truth(),
        ),
        (
            "eye-to-hand",
            "hand_eye_to_hand.csv",
            examples::eye_to_hand_truth(),
        ),
    ] {
        let r = calibrate(&["hand-eye", "--mode", mode], file);
        for (got, truth) in [(json_pose(&r["x"]), x), (json_pose(&r["target"]), t)] {
            let (dp, dr) = rotcal::core::math::pose_distance(&got, &truth);
            assert!(
                dp < 1e-3 && dr < 0.1f64.to_radians(),
                "{mode}: {dp} m, {dr} rad"
            );
        }
    }
    // The wrong setup does not fit: the residuals expose it.
    let wrong = calibrate(
        &["hand-eye", "--mode", "eye-to-hand"],
        "hand_eye_in_hand.csv",
    );
    assert!(wrong["translation_rms_m"].as_f64().unwrap() > 1e-2);
}

#[test]
fn calibrate_reports_bad_files_with_line_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, text: &str, args: &[&str]| -> String {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let o = rotcal()
            .arg("calibrate")
            .args(args)
            .arg(&path)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{name} must fail");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let good = "u,v,x,y\n0,0,0,0\n100,0,0.01,0\n0,100,0,0.01\n100,100,0.01,0.01\n";
    let e = run("columns.csv", &format!("{good}5,5,0.1\n"), &["nine-point"]);
    assert!(
        e.contains("columns.csv:6") && e.contains("expected 4 columns"),
        "{e}"
    );
    let e = run(
        "text.csv",
        &format!("{good}5,abc,0.1,0.2\n"),
        &["nine-point"],
    );
    assert!(
        e.contains("text.csv:6, column 2 (v)") && e.contains("not a number"),
        "{e}"
    );
    let e = run(
        "nan.csv",
        "# comment\nu,v,x,y\n\n1,2,NaN,4\n",
        &["nine-point"],
    );
    assert!(
        e.contains("nan.csv:4, column 3 (x)") && e.contains("finite"),
        "{e}"
    );
    let e = run("header.csv", "u,v,y,x\n1,2,3,4\n", &["nine-point"]);
    assert!(e.contains("expected the header 'u,v,x,y'"), "{e}");
    let e = run(
        "collinear.csv",
        "u,v,x,y\n0,0,0,0\n1,1,1,1\n2,2,2,2\n3,3,3,3\n",
        &["nine-point"],
    );
    assert!(
        e.contains("collinear.csv") && e.contains("collinear"),
        "{e}"
    );
    let e = run(
        "quat.csv",
        "x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,1\n0,0,0,0,0,0,2\n",
        &["tcp"],
    );
    assert!(e.contains("quat.csv:3") && e.contains("norm"), "{e}");
    let same = "x,y,z,qx,qy,qz,qw\n".to_string() + &"0.1,0.2,0.3,0,0,0,1\n".repeat(5);
    let e = run("same.csv", &same, &["tcp"]);
    assert!(e.contains("too similar"), "{e}");
    let e = run(
        "few.csv",
        "x,y,z,qx,qy,qz,qw,tx,ty,tz,tqx,tqy,tqz,tqw\n0,0,0,0,0,0,1,0,0,0,0,0,0,1\n",
        &["hand-eye", "--mode", "eye-in-hand"],
    );
    assert!(e.contains("at least 3 poses, got 1"), "{e}");
    // --out is protected.
    let path = dir.path().join("good.csv");
    std::fs::write(&path, good).unwrap();
    let out = dir.path().join("r.json");
    std::fs::write(&out, "keep").unwrap();
    let o = rotcal()
        .args(["calibrate", "nine-point"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
}

#[test]
fn simulate_matches_the_library_experiment_and_protects_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let sim = |args: &[&str], out: &str| -> (std::process::Output, std::path::PathBuf) {
        let path = dir.path().join(out);
        let o = rotcal()
            .arg("simulate")
            .args(args)
            .arg("--out")
            .arg(&path)
            .output()
            .unwrap();
        (o, path)
    };
    // The defaults are the paper experiment of rotcal_core (TrackingExperiment::default()).
    let truth = rotcal::core::simulation::TrackingExperiment::default()
        .run()
        .unwrap()
        .comparison;
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/data/rotcal6.urdf");
    for (args, out) in [(vec![], "default"), (vec!["--robot", urdf], "urdf")] {
        let (o, path) = sim(&args, out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = json_file(&path.join("summary.json"));
        let joints = s["joints"].as_array().unwrap();
        assert_eq!(joints.len(), 6);
        for (j, row) in joints.iter().enumerate() {
            for (key, want) in [
                ("ctc_max", truth.candidate.max_error[j]),
                ("pid_max", truth.baseline.max_error[j]),
                ("ctc_final", truth.candidate.final_error[j]),
                ("pid_final", truth.baseline.final_error[j]),
            ] {
                let got = row[key].as_f64().unwrap();
                // The URDF twin's mismatched model is built another way (URDF inertials).
                assert!(
                    (got - want).abs() <= 1e-9 * want.max(1e-3),
                    "{out} {key} joint {}: {got} vs {want}",
                    j + 1
                );
            }
        }
        let csv = std::fs::read_to_string(path.join("ctc.csv")).unwrap();
        assert!(csv.starts_with("t,qref_1,q_1,qd_1,tau_1,error_1,qref_2"));
        assert_eq!(csv.lines().count(), 1 + 4501);
        let row: Vec<f64> = csv
            .lines()
            .nth(2000)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert!((row[1] - row[2] - row[5]).abs() < 1e-8, "error = qref - q");
    }
    let (again, _) = sim(&[], "default");
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));

    // A perfect model without noise tracks a waypoint file up to the zero-order hold of the
    // torque, an error of first order in the step.
    let file = dir.path().join("waypoints.csv");
    std::fs::write(
        &file,
        "t,j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0,0\n1,0.2,0.1,0,0,0,0\n2,0.5,0,0,0,0,0\n",
    )
    .unwrap();
    let exact = |step: &str, out: &str| -> f64 {
        let args = [
            "--trajectory",
            file.to_str().unwrap(),
            "--exact-model",
            "--noise-q",
            "0",
            "--noise-v",
            "0",
            "--controller",
            "ctc",
            "--every",
            "10",
            "--step",
            step,
        ];
        let (o, path) = sim(&args, out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!path.join("pid.csv").exists());
        let s = json_file(&path.join("summary.json"));
        s["controllers"][0]["max_error"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (exact("0.001", "exact1"), exact("0.0005", "exact2"));
    assert!(coarse < 2e-5 && fine < 0.6 * coarse, "{coarse} {fine}");

    for (text, want) in [
        (
            "t,j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0,0\n1,0.2,0.1,x,0,0,0\n",
            "waypoints.csv:3, column 4 (j3)",
        ),
        (
            "t,j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0,0\n1,2.0,0,0,0,0,0\n",
            "outside the limits",
        ),
        (
            "t,j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0,0\n0,0.1,0,0,0,0,0\n",
            "waypoints.csv:3: time 0 does not increase",
        ),
        ("t,j1,j2\n0,0,0\n1,0,0\n", "6 joint columns"),
    ] {
        std::fs::write(&file, text).unwrap();
        let (o, _) = sim(&["--trajectory", file.to_str().unwrap()], "bad");
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(want), "{e}");
    }
}
