//! Closed-form IK: round trips on 10,000 seeded configurations of every family (rotcal6, the
//! KUKA KR16, the UR5, a UR10-class and a UR5e-class arm, the Panda with joint 7 fixed and
//! synthetic arms of the other positionings), near-singular cases, and family detection.

mod common;

use common::ik::{check_pose_and_generating, round_trip, standard_dh};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{ClosedFormIk, IkFamily, IkOptions, Positioning};
use rotcal_core::math::{pose_distance, wrap_angle};
use rotcal_core::model::urdf::{load_urdf_str, MissingMeshPolicy, UrdfOptions};
use rotcal_core::{robots, CoreError, Robot};

/// UR10 (CB3) nominal D-H parameters, an independent description of the UR geometry.
fn ur10() -> Robot {
    standard_dh(
        "ur10",
        &[
            (0.0, 90.0, 0.1273),
            (-0.612, 0.0, 0.0),
            (-0.5723, 0.0, 0.0),
            (0.0, 90.0, 0.163941),
            (0.0, -90.0, 0.1157),
            (0.0, 0.0, 0.0922),
        ],
        360.0,
    )
}

/// UR5e nominal D-H parameters.
fn ur5e() -> Robot {
    standard_dh(
        "ur5e",
        &[
            (0.0, 90.0, 0.1625),
            (-0.425, 0.0, 0.0),
            (-0.3922, 0.0, 0.0),
            (0.0, 90.0, 0.1333),
            (0.0, -90.0, 0.0997),
            (0.0, 0.0, 0.0996),
        ],
        180.0,
    )
}

/// The Panda of `../shared` with joint 7 fixed (at zero): a spherical shoulder seen from the
/// flange, so it is solved from the tip.
fn panda_joint7_fixed() -> Option<Robot> {
    let dir = common::shared_dir()?.join("robots/example-robot-data/robots");
    let path = dir.join("panda_description/urdf/panda.urdf");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "<joint name=\"panda_joint7\" type=\"revolute\">",
        "<joint name=\"panda_joint7\" type=\"fixed\">",
    );
    let options = UrdfOptions {
        package_dirs: vec![dir],
        missing_meshes: MissingMeshPolicy::Skip,
        tip: Some("panda_hand".into()),
        ..UrdfOptions::default()
    };
    Some(
        load_urdf_str(&text, "panda.urdf", path.parent(), &options)
            .unwrap()
            .robot,
    )
}

#[test]
fn rotcal6_round_trip() {
    round_trip(&robots::rotcal6(), 10_000);
}

#[test]
fn kr16_round_trip() {
    let Some((robot, _)) = common::reference_robot("kr16_2") else {
        return;
    };
    round_trip(&robot, 10_000);
}

#[test]
fn rotcal6_has_poses_with_eight_distinct_solutions() {
    let robot = robots::rotcal6();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let options = IkOptions {
        respect_limits: false,
        ..IkOptions::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut eight = 0;
    for _ in 0..200 {
        let q = robot.random_configuration(&mut rng);
        let target = robot.fk(&q).unwrap();
        let sols = ik.solve(&target, &options).unwrap();
        assert!(sols.len() <= 8);
        if sols.len() == 8 {
            eight += 1;
            for (i, a) in sols.iter().enumerate() {
                let (dp, dr) = pose_distance(&robot.fk(&a.q).unwrap(), &target);
                assert!(dp < 1e-9 && dr < 1e-9);
                for b in &sols[i + 1..] {
                    let d: f64 =
                        a.q.iter()
                            .zip(b.q.iter())
                            .map(|(x, y)| wrap_angle(x - y).abs())
                            .sum();
                    assert!(d > 1e-6, "duplicate solutions {:?} {:?}", a.q, b.q);
                }
            }
        }
    }
    assert!(eight > 0, "no pose with eight solutions among 200");
}

#[test]
fn solutions_sorted_by_seed_distance() {
    let robot = robots::rotcal6();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let q = [0.1, 0.3, 0.2, -0.6, 0.8, 1.0];
    let target = robot.fk(&q).unwrap();
    let seed = [0.12, 0.28, 0.21, -0.55, 0.82, 0.97];
    let options = IkOptions {
        seed: Some(&seed),
        respect_limits: false,
        ..IkOptions::default()
    };
    let sols = ik.solve(&target, &options).unwrap();
    for (a, b) in q.iter().zip(sols[0].q.iter()) {
        assert!((a - b).abs() < 1e-9);
    }
    let nearest = ik.solve_nearest(&target, &seed).unwrap();
    assert_eq!(nearest.q, sols[0].q);
}

#[test]
fn wrist_singularity_is_flagged_and_solved() {
    let robot = robots::rotcal6();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let q = [0.2, 0.1, -0.3, 0.4, 0.0, 0.3];
    let target = robot.fk(&q).unwrap();
    let seed = [0.2, 0.1, -0.3, 0.9, 0.0, 0.0];
    let options = IkOptions {
        seed: Some(&seed),
        ..IkOptions::default()
    };
    let sols = ik.solve(&target, &options).unwrap();
    assert!(!sols.is_empty());
    assert!(sols[0].singularity.wrist);
    // Joint 4 comes from the seed; joint 6 takes up the difference.
    assert!((sols[0].q[3] - 0.9).abs() < 1e-12);
    let (dp, dr) = pose_distance(&robot.fk(&sols[0].q).unwrap(), &target);
    assert!(dp < 1e-9 && dr < 1e-9, "{dp:e} {dr:e}");
}

#[test]
fn shoulder_singularity_is_flagged_and_solved() {
    // Put the wrist centre on axis 1: choose q2, q3 such that the wrist centre's horizontal
    // distance from axis 1 vanishes. Search q3 for a fixed q2 by bisection on that distance.
    let robot = robots::rotcal6()
        .with_position_limits(&[-3.0; 6], &[3.0; 6])
        .unwrap();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let wc = |q: &[f64]| {
        let t = robot.fk(q).unwrap();
        // wrist centre = TCP - d6 along the tool z axis.
        t.translation.vector - t.rotation * nalgebra::Vector3::z() * 0.080
    };
    let radial = |q3: f64| {
        let q = [0.0, -1.2, q3, 0.0, 0.5, 0.0];
        wc(&q).x
    };
    let (mut lo, mut hi) = (-3.0, 3.0);
    let mut found = None;
    for k in 0..60 {
        let a = -3.0 + 0.1 * k as f64;
        if radial(a).signum() != radial(a + 0.1).signum() {
            lo = a;
            hi = a + 0.1;
            found = Some(());
            break;
        }
    }
    assert!(found.is_some(), "no shoulder-singular configuration found");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if radial(lo).signum() == radial(mid).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let q = [0.4, -1.2, 0.5 * (lo + hi), 0.3, 0.5, 0.2];
    let target = robot.fk(&q).unwrap();
    let seed = [0.7, -1.2, q[2], 0.3, 0.5, 0.2];
    let sols = ik
        .solve(
            &target,
            &IkOptions {
                seed: Some(&seed),
                ..IkOptions::default()
            },
        )
        .unwrap();
    assert!(!sols.is_empty());
    assert!(sols[0].singularity.shoulder);
    assert!(
        (sols[0].q[0] - 0.7).abs() < 1e-12,
        "joint 1 should come from the seed"
    );
    let (dp, dr) = pose_distance(&robot.fk(&sols[0].q).unwrap(), &target);
    assert!(dp < 1e-8 && dr < 1e-8, "{dp:e} {dr:e}");
}

#[test]
fn unreachable_pose_has_no_solution() {
    let robot = robots::rotcal6();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let far = nalgebra::Isometry3::translation(3.0, 0.0, 0.5);
    assert!(ik.solve(&far, &IkOptions::default()).unwrap().is_empty());
    let err = ik.solve_nearest(&far, &[0.0; 6]).unwrap_err();
    assert!(err.to_string().contains("out of reach"), "{err}");
    let mut bad = far;
    bad.translation.vector.x = f64::NAN;
    assert!(ik.solve(&bad, &IkOptions::default()).is_err());
}

#[test]
fn all_turns_enumerates_equivalent_angles() {
    let Some((robot, _)) = common::reference_robot("kr16_2") else {
        return;
    };
    let ik = ClosedFormIk::new(&robot).unwrap();
    // KR16 joints 4 and 6 have ±350°: most angles have two equivalents within limits.
    let q = [0.3, -1.0, 0.8, 0.5, 0.7, -0.2];
    let target = robot.fk(&q).unwrap();
    let one = ik.solve(&target, &IkOptions::default()).unwrap();
    let all = ik
        .solve(
            &target,
            &IkOptions {
                all_turns: true,
                ..IkOptions::default()
            },
        )
        .unwrap();
    assert!(all.len() > one.len(), "{} vs {}", all.len(), one.len());
    for (i, a) in all.iter().enumerate() {
        assert!(robot.within_limits(&a.q));
        let (dp, dr) = pose_distance(&robot.fk(&a.q).unwrap(), &target);
        assert!(dp < 1e-9 && dr < 1e-9);
        assert!(all[i + 1..].iter().all(|b| b.q != a.q), "duplicate");
    }
}

#[test]
fn ur5_round_trip() {
    let Some((robot, _)) = common::reference_robot("ur5") else {
        return;
    };
    let ik = round_trip(&robot, 10_000);
    assert_eq!(ik.family(), IkFamily::ThreeParallel);
    assert!(!ik.reversed());
    assert_eq!(
        ik.family_name(),
        "axes 2 ∥ 3 ∥ 4 parallel; axes 5 and 6 meet"
    );
}

#[test]
fn ur10_class_round_trip() {
    let ik = round_trip(&ur10(), 10_000);
    assert_eq!(ik.family(), IkFamily::ThreeParallel);
}

#[test]
fn ur5e_round_trip() {
    round_trip(&ur5e(), 10_000);
}

#[test]
fn panda_with_joint_7_fixed_round_trip() {
    let Some(robot) = panda_joint7_fixed() else {
        eprintln!("skipping: ../shared/robots is absent");
        return;
    };
    let ik = round_trip(&robot, 10_000);
    assert_eq!(
        ik.family(),
        IkFamily::SphericalWrist(Positioning::Intersecting12)
    );
    assert!(ik.reversed());
    assert_eq!(
        ik.family_name(),
        "axes 1, 2, 3 meet (spherical shoulder); axes 5 and 6 meet"
    );
}

#[test]
fn kr16_and_rotcal6_are_ortho_parallel() {
    let ik = ClosedFormIk::new(&robots::rotcal6()).unwrap();
    assert_eq!(
        ik.family(),
        IkFamily::SphericalWrist(Positioning::Parallel23)
    );
    assert_eq!(
        ik.family_name(),
        "axes 4, 5, 6 meet (spherical wrist); axes 2 ∥ 3 parallel"
    );
}

/// Synthetic arms for the positionings no shipped robot has, each with a spherical wrist.
#[test]
fn other_positionings_round_trip() {
    let wrist = [(0.0, -90.0, 0.35), (0.0, 90.0, 0.0), (0.0, 0.0, 0.08)];
    type Row = (f64, f64, f64);
    let cases: [(&str, [Row; 3], Positioning); 3] = [
        (
            "meeting_12",
            [(0.0, 90.0, 0.3), (0.4, 60.0, 0.0), (0.05, 90.0, 0.02)],
            Positioning::Intersecting12,
        ),
        (
            "parallel_12",
            [(0.3, 0.0, 0.4), (0.25, 90.0, 0.0), (0.1, 90.0, 0.05)],
            Positioning::Parallel12,
        ),
        (
            "meeting_23",
            [(0.15, 90.0, 0.4), (0.0, 60.0, 0.1), (0.3, 90.0, 0.0)],
            Positioning::Intersecting23,
        ),
    ];
    for (name, arm, positioning) in cases {
        let rows: Vec<_> = arm.iter().chain(wrist.iter()).copied().collect();
        let robot = standard_dh(name, &rows, 170.0);
        let ik = round_trip(&robot, 10_000);
        assert_eq!(ik.family(), IkFamily::SphericalWrist(positioning), "{name}");
        assert!(!ik.reversed(), "{name}");
    }
}

/// A spherical shoulder with a UR-like forearm, solved from the tip (three parallel axes seen
/// from the flange would need axes 3, 4, 5 parallel: also covered by reversal).
#[test]
fn reversed_chains_round_trip() {
    let shoulder = standard_dh(
        "spherical_shoulder",
        &[
            (0.0, -90.0, 0.35),
            (0.0, 90.0, 0.0),
            (0.4, 0.0, 0.3),
            (0.3, 90.0, 0.0),
            (0.0, -90.0, 0.1),
            (0.0, 0.0, 0.1),
        ],
        170.0,
    );
    let ik = round_trip(&shoulder, 10_000);
    assert!(ik.reversed());
    // Axes 3 ∥ 4 ∥ 5 with axes 1 and 2 meeting: the UR structure mirrored.
    let mirrored = standard_dh(
        "mirrored_ur",
        &[
            (0.0, 90.0, 0.1),
            (0.0, -90.0, 0.12),
            (0.4, 0.0, 0.0),
            (0.35, 0.0, 0.0),
            (0.0, 90.0, 0.11),
            (0.0, 0.0, 0.09),
        ],
        180.0,
    );
    let ik = round_trip(&mirrored, 10_000);
    assert_eq!(ik.family(), IkFamily::ThreeParallel);
    assert!(ik.reversed());
}

/// Twists off by 1e-11 to 5e-8 rad (the rounding of real descriptions, and worse) are still
/// detected, and the solutions polished on the exact chain (one Newton step up to 1e-9, two
/// above) keep the 1e-9 pose error.
#[test]
fn noisy_description_is_detected_and_polished() {
    for noise_rad in [1e-11_f64, 1e-9, 5e-8] {
        let noise = noise_rad.to_degrees();
        let robot = standard_dh(
            "noisy_ur5e",
            &[
                (0.0, 90.0 + noise, 0.1625),
                (-0.425, noise, 0.0),
                (-0.3922, -noise, 0.0),
                (0.0, 90.0 - noise, 0.1333),
                (0.0, -90.0 + noise, 0.0997),
                (0.0, 0.0, 0.0996),
            ],
            180.0,
        );
        let ik = round_trip(&robot, 10_000);
        assert_eq!(ik.family(), IkFamily::ThreeParallel, "noise {noise_rad:e}");
    }
}

#[test]
fn ur_wrist_flip_near_and_at_the_singularity() {
    for robot in [ur10(), ur5e()] {
        for q5 in [1e-3, 1e-5, 1e-6, -1e-6] {
            check_pose_and_generating(&robot, &[0.3, -1.1, 1.2, -0.4, q5, 0.7], Some(1e-6));
        }
        // At q5 = 0 axes 2, 3, 4 and 6 are parallel: a one-parameter family of solutions.
        let q = [0.3, -1.1, 1.2, -0.4, 0.0, 0.7];
        check_pose_and_generating(&robot, &q, Some(1e-9));
        let ik = ClosedFormIk::new(&robot).unwrap();
        let sols = ik
            .solve(&robot.fk(&q).unwrap(), &IkOptions::default())
            .unwrap();
        assert!(sols.iter().any(|s| s.singularity.wrist));
    }
}

/// UR shoulder singularity: the point where axes 5 and 6 meet passes over axis 1 (its radial
/// distance in the arm plane is zero), so the two shoulder branches coincide.
#[test]
fn ur_shoulder_over_the_base() {
    let robot = ur10();
    // Radial coordinate of the wrist point in the arm plane at q1 = 0, from plain FK: the
    // link-5 frame origin lies on axes 5 and 6 in the standard D-H description.
    let frame = robot.frame_index("link_5").unwrap();
    let radial = |q3: f64| {
        let q = [0.0, -1.0, q3, 0.2, 0.6, 0.1];
        robot.fk_frame(&q, frame).unwrap().translation.vector.x
    };
    let (mut lo, mut hi) = (0.0, 3.0);
    assert!(radial(lo).signum() != radial(hi).signum(), "no sign change");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if radial(lo).signum() == radial(mid).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let q3 = 0.5 * (lo + hi);
    let q = [0.4, -1.0, q3, 0.2, 0.6, 0.1];
    check_pose_and_generating(&robot, &q, Some(1e-6));
    let ik = ClosedFormIk::new(&robot).unwrap();
    let sols = ik
        .solve(&robot.fk(&q).unwrap(), &IkOptions::default())
        .unwrap();
    assert!(sols.iter().all(|s| s.singularity.shoulder), "{sols:?}");
    check_pose_and_generating(&robot, &[0.4, -1.0, q3 + 1e-4, 0.2, 0.6, 0.1], Some(1e-9));
}

/// UR elbow singularity: upper arm and forearm stretched (q3 = 0) or folded back (q3 = π, off
/// the joint's reach in a real cell but not for the solver), so the two elbow branches
/// coincide; just beside it they are two distinct, exact solutions.
#[test]
fn ur_elbow_stretched_and_folded() {
    let robot = ur10();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let unlimited = IkOptions {
        respect_limits: false,
        ..IkOptions::default()
    };
    for q3 in [0.0, std::f64::consts::PI] {
        let q = [0.4, -1.0, q3, 0.2, 0.6, 0.1];
        let sols = ik.solve(&robot.fk(&q).unwrap(), &unlimited).unwrap();
        let generating: Vec<_> = sols
            .iter()
            .filter(|s| {
                s.q.iter()
                    .zip(&q)
                    .all(|(a, b)| wrap_angle(a - b).abs() < 1e-6)
            })
            .collect();
        assert!(!generating.is_empty(), "q3 = {q3}: {sols:?}");
        assert!(generating.iter().all(|s| s.singularity.elbow), "{sols:?}");
        check_pose_and_generating(&robot, &[0.4, -1.0, q3 + 1e-4, 0.2, 0.6, 0.1], Some(1e-9));
    }
}

/// A target with non-finite entries (rotation or translation) is an error through both entry
/// points, and the row-major reader refuses malformed matrices.
#[test]
fn non_finite_and_malformed_targets_are_errors() {
    let robot = robots::rotcal6();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let good = robot.fk_matrix(&robot.neutral()).unwrap();
    let mut sols = Vec::new();
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut t = good;
        t.translation.vector.y = v;
        assert!(ik
            .solve_matrix_into(&t, &IkOptions::default(), &mut sols)
            .is_err());
        let mut m = *good.rotation.matrix();
        m[(1, 2)] = v;
        let mut t = good;
        t.rotation = nalgebra::Rotation3::from_matrix_unchecked(m);
        assert!(ik
            .solve_matrix_into(&t, &IkOptions::default(), &mut sols)
            .is_err());
    }
    let row_major = |t: &nalgebra::IsometryMatrix3<f64>| {
        let h = t.to_homogeneous().transpose();
        h.as_slice().to_vec()
    };
    let read = |v: &[f64]| rotcal_core::math::matrix_pose_from_row_major(v, 1e-6, "target");
    let ok = row_major(&good);
    assert!(read(&ok).is_ok());
    for (k, v) in [
        (1, f64::NAN),
        (3, f64::INFINITY),
        (5, 1e300),
        (12, 0.5),
        (0, -1.0),
    ] {
        let mut bad = ok.clone();
        bad[k] = v;
        assert!(read(&bad).is_err(), "entry {k} = {v}");
    }
    assert!(read(&ok[..15]).is_err());
}

#[test]
fn robots_outside_every_family_are_named() {
    // Offsets everywhere: no two axes meet and none are parallel.
    let generic = standard_dh(
        "generic",
        &[
            (0.1, 80.0, 0.3),
            (0.4, 20.0, 0.05),
            (0.05, 70.0, 0.02),
            (0.02, -60.0, 0.3),
            (0.03, 50.0, 0.01),
            (0.0, 0.0, 0.08),
        ],
        170.0,
    );
    match ClosedFormIk::new(&generic) {
        Err(CoreError::NotAnalyticClass(m)) => {
            for part in [
                "spherical wrist, axes 2 ∥ 3 from the root: spherical wrist: axes 4 and 5 do not meet",
                "three parallel axes from the root: three parallel axes: axes 2 and 3 are not parallel",
                "spherical wrist, axes 2 and 3 skew from the root: spherical wrist: axes 4 and 5 do not meet",
                "three parallel axes with an offset wrist from the root: axes 2 ∥ 3 ∥ 4, offset wrist: axes 2 and 3 are not parallel",
                "axes 1 ∥ 2 ∥ 3 with axes 5 and 6 meeting from the root: axes 1 ∥ 2 ∥ 3: axes 1 and 2 are not parallel",
                "from the tip",
                "use the numeric solver",
            ] {
                assert!(m.contains(part), "{part} missing in: {m}");
            }
        }
        other => panic!("generic arm accepted: {other:?}"),
    }
    if let Some((panda, _)) = common::reference_robot("panda") {
        match ClosedFormIk::new(&panda) {
            Err(CoreError::NotAnalyticClass(m)) => assert!(m.contains("7 movable joints"), "{m}"),
            other => panic!("Panda accepted: {other:?}"),
        }
    }
}

/// The batch form equals single solves bit for bit, on one thread and on several.
#[test]
fn batch_equals_single_solves_for_any_thread_count() {
    use rotcal_core::kinematics::{BatchStart, MAX_SOLUTIONS};
    let robot = ur5e();
    let ik = ClosedFormIk::new(&robot).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let rows = 500;
    let mut targets = Vec::with_capacity(rows * 16);
    for _ in 0..rows {
        let q = robot.random_configuration(&mut rng);
        let m = robot.fk(&q).unwrap().to_homogeneous();
        for r in 0..4 {
            for c in 0..4 {
                targets.push(m[(r, c)]);
            }
        }
    }
    let neutral = robot.neutral();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = vec![0.0; rows * MAX_SOLUTIONS * 6];
        let mut counts = vec![0u32; rows];
        let start = BatchStart {
            values: &neutral,
            per_target: false,
            seeded: false,
        };
        pool.install(|| {
            ik.solve_batch_into(
                &targets,
                start,
                &IkOptions::default(),
                &mut out,
                &mut counts,
            )
        })
        .unwrap();
        (out, counts)
    };
    let (one, counts) = run(1);
    let (three, counts3) = run(3);
    assert_eq!(counts, counts3);
    assert!(one
        .iter()
        .zip(&three)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    for (i, m) in targets.chunks_exact(16).enumerate() {
        let pose = rotcal_core::math::matrix_pose_from_row_major(m, 1e-6, "t").unwrap();
        let mut sols = Vec::new();
        ik.solve_matrix_into(&pose, &IkOptions::default(), &mut sols)
            .unwrap();
        assert_eq!(sols.len(), counts[i] as usize);
        for (s, sol) in sols.iter().enumerate() {
            let row = &one[(i * MAX_SOLUTIONS + s) * 6..(i * MAX_SOLUTIONS + s + 1) * 6];
            assert_eq!(row, &sol.q[..]);
        }
        let pad = &one[(i * MAX_SOLUTIONS + sols.len()) * 6..(i + 1) * MAX_SOLUTIONS * 6];
        assert!(pad.iter().all(|v| v.is_nan()));
    }
    let mut bad = targets.clone();
    bad[16 * 7 + 5] = f64::NAN;
    let mut out = vec![0.0; rows * MAX_SOLUTIONS * 6];
    let mut counts = vec![0u32; rows];
    let start = BatchStart {
        values: &neutral,
        per_target: false,
        seeded: false,
    };
    let err = ik
        .solve_batch_into(&bad, start, &IkOptions::default(), &mut out, &mut counts)
        .unwrap_err();
    assert!(err.to_string().contains("target 7"), "{err}");
}
