//! Closed-form IK of the families EAIK solves beyond the special spherical-wrist positionings
//! and the UR family: a spherical wrist with skew axes 2 and 3 (subproblem 5), three parallel
//! axes 2 ∥ 3 ∥ 4 with an offset wrist (subproblem 6), and three parallel axes 1 ∥ 2 ∥ 3 with
//! meeting axes 5 and 6. Each family is tested on a synthetic D-H arm that fits it and none of
//! the others (the families without a quartic are tried first, in both directions, so
//! detecting a new family means every older one failed): 10,000 seeded round trips with the
//! generating configuration always among the solutions, singular configurations found by
//! bisection on the Jacobian determinant, detection under 1e-9 noise, and the mirrored arms
//! solved from the tip.

mod common;

use common::ik::{check_pose_and_generating, round_trip_strict, standard_dh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{ClosedFormIk, IkFamily, IkOptions, JacobianFrame, Positioning};
use rotcal_core::math::pose_distance;
use rotcal_core::Robot;

type Row = (f64, f64, f64);

/// A D-H arm with every twist off by ±`noise` rad and every common normal of zero length
/// replaced by `noise` m (alternating signs): the rounding of a real description.
fn noisy_dh(name: &str, rows: &[Row], noise: f64) -> Robot {
    let rows: Vec<Row> = rows
        .iter()
        .enumerate()
        .map(|(i, &(a, alpha, d))| {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let a = if a == 0.0 { sign * noise } else { a };
            (a, alpha + sign * noise.to_degrees(), d)
        })
        .collect();
    standard_dh(name, &rows, 170.0)
}

/// Spherical wrist (axes 4, 5, 6 meet) with skew axes 1, 2 and 2, 3: no special positioning.
const SKEW_POSITIONING: [Row; 6] = [
    (0.1, 80.0, 0.3),
    (0.4, 60.0, 0.05),
    (0.08, 90.0, 0.02),
    (0.0, -90.0, 0.35),
    (0.0, 90.0, 0.0),
    (0.0, 0.0, 0.08),
];

/// UR-like axes 2 ∥ 3 ∥ 4 whose axes 5 and 6 miss each other by 5 cm.
const OFFSET_WRIST: [Row; 6] = [
    (0.0, 90.0, 0.16),
    (-0.425, 0.0, 0.0),
    (-0.39, 0.0, 0.0),
    (0.0, 90.0, 0.13),
    (0.05, -90.0, 0.1),
    (0.0, 0.0, 0.1),
];

/// Axes 1 ∥ 2 ∥ 3 (a planar shoulder), axis 4 across them, axes 5 and 6 meeting off axis 4.
const PLANAR_SHOULDER: [Row; 6] = [
    (0.3, 0.0, 0.4),
    (0.25, 0.0, 0.0),
    (0.1, 90.0, 0.05),
    (0.05, -90.0, 0.3),
    (0.0, 90.0, 0.1),
    (0.0, 0.0, 0.08),
];

/// The three arms with their families, joint numbers as in the chain.
fn arms(noise: f64) -> [(Robot, IkFamily, &'static str); 3] {
    [
        (
            noisy_dh("skew_positioning", &SKEW_POSITIONING, noise),
            IkFamily::SphericalWrist(Positioning::General),
            "axes 4, 5, 6 meet (spherical wrist); axes 2 and 3 skew",
        ),
        (
            noisy_dh("offset_wrist", &OFFSET_WRIST, noise),
            IkFamily::ThreeParallelOffset,
            "axes 2 ∥ 3 ∥ 4 parallel; axes 5 and 6 skew",
        ),
        (
            noisy_dh("planar_shoulder", &PLANAR_SHOULDER, noise),
            IkFamily::ThreeParallelFirst,
            "axes 1 ∥ 2 ∥ 3 parallel; axes 5 and 6 meet",
        ),
    ]
}

#[test]
fn spherical_wrist_with_skew_positioning_round_trip() {
    let [(robot, family, name), ..] = arms(0.0);
    let ik = round_trip_strict(&robot, 10_000);
    assert_eq!(ik.family(), family);
    assert!(!ik.reversed());
    assert_eq!(ik.family_name(), name);
}

#[test]
fn three_parallel_with_offset_wrist_round_trip() {
    let [_, (robot, family, name), _] = arms(0.0);
    let ik = round_trip_strict(&robot, 10_000);
    assert_eq!(ik.family(), family);
    assert!(!ik.reversed());
    assert_eq!(ik.family_name(), name);
}

#[test]
fn first_three_parallel_round_trip() {
    let [.., (robot, family, name)] = arms(0.0);
    let ik = round_trip_strict(&robot, 10_000);
    assert_eq!(ik.family(), family);
    assert!(!ik.reversed());
    assert_eq!(ik.family_name(), name);
}

/// The quartic families reach more than four (and up to eight) distinct solutions.
#[test]
fn quartic_families_have_poses_with_more_than_four_solutions() {
    for (robot, _, _) in arms(0.0).into_iter().take(2) {
        let robot = robot
            .with_position_limits(&[-std::f64::consts::PI; 6], &[std::f64::consts::PI; 6])
            .unwrap();
        let ik = ClosedFormIk::new(&robot).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut most = 0;
        for _ in 0..500 {
            let q = robot.random_configuration(&mut rng);
            let sols = ik
                .solve(&robot.fk(&q).unwrap(), &IkOptions::default())
                .unwrap();
            assert!(sols.len() <= 8);
            most = most.max(sols.len());
        }
        assert!(most > 4, "{}: at most {most} solutions", robot.name());
    }
}

/// Detection tolerates 1e-9 of rounding on every twist and zero-length normal, and the
/// polished solutions keep the 1e-9 pose error.
#[test]
fn new_families_survive_description_noise() {
    for noise in [1e-11, 1e-9] {
        for (robot, family, name) in arms(noise) {
            let ik = round_trip_strict(&robot, 2_000);
            assert_eq!(ik.family(), family, "{} noise {noise:e}", robot.name());
            assert_eq!(ik.family_name(), name);
        }
    }
}

/// The mirrored arms (base and flange swapped) are solved from the tip.
#[test]
fn mirrored_new_families_are_solved_from_the_tip() {
    let cases: [(&str, [Row; 6], IkFamily, &str); 3] = [
        (
            "skew_shoulder",
            [
                (0.0, -90.0, 0.35),
                (0.0, 90.0, 0.0),
                (0.1, 60.0, 0.3),
                (0.3, 80.0, 0.05),
                (0.2, 50.0, 0.1),
                (0.0, 0.0, 0.1),
            ],
            IkFamily::SphericalWrist(Positioning::General),
            "axes 1, 2, 3 meet (spherical shoulder); axes 4 and 5 skew",
        ),
        (
            "mirrored_offset_wrist",
            [
                (0.05, 90.0, 0.1),
                (0.0, -90.0, 0.12),
                (0.4, 0.0, 0.0),
                (0.35, 0.0, 0.0),
                (0.0, 90.0, 0.11),
                (0.0, 0.0, 0.09),
            ],
            IkFamily::ThreeParallelOffset,
            "axes 3 ∥ 4 ∥ 5 parallel; axes 1 and 2 skew",
        ),
        (
            "planar_wrist",
            [
                (0.0, 90.0, 0.3),
                (0.3, 70.0, 0.05),
                (0.1, 90.0, 0.02),
                (0.35, 0.0, 0.0),
                (0.3, 0.0, 0.1),
                (0.0, 0.0, 0.08),
            ],
            IkFamily::ThreeParallelFirst,
            "axes 4 ∥ 5 ∥ 6 parallel; axes 1 and 2 meet",
        ),
    ];
    for (name, rows, family, family_name) in cases {
        let robot = standard_dh(name, &rows, 170.0);
        let ik = round_trip_strict(&robot, 2_000);
        assert_eq!(ik.family(), family, "{name}");
        assert!(ik.reversed(), "{name}");
        assert_eq!(ik.family_name(), family_name, "{name}");
    }
}

/// The 6 x 6 Jacobian of the chain.
fn jacobian(robot: &Robot, q: &[f64]) -> nalgebra::Matrix6<f64> {
    let j = robot.jacobian(q, JacobianFrame::World).unwrap();
    nalgebra::Matrix6::from_iterator(j.iter().copied())
}

/// Singular configurations of every kind the arms meet along random joint lines (sign changes
/// of the Jacobian determinant, bisected to rounding): where branches merge, and just beside.
/// Every solution meets the pose to 1e-9. Beside the singularity the generating
/// configuration is among them to 1e-6 rad wherever the pose determines the joints that well
/// (smallest singular value of the Jacobian ≥ 1e-5, so that a pose off by 1e-11 moves them by
/// 1e-6); on it, where branches merge into a double root that rounding determines only to
/// about √ε, the pose alone is checked.
#[test]
fn new_families_at_and_near_singular_configurations() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for (robot, _, _) in arms(0.0) {
        let mut found = 0;
        for _ in 0..50 {
            let q0: Vec<f64> = (0..6).map(|_| rng.random_range(-2.5..2.5)).collect();
            for k in 0..6 {
                let at = |t: f64| {
                    let mut q = q0.clone();
                    q[k] = t;
                    q
                };
                let det = |t: f64| jacobian(&robot, &at(t)).determinant();
                let (mut lo, mut hi) = (-2.8, -2.8 + 0.05);
                while hi < 2.8 && det(lo).signum() == det(hi).signum() {
                    lo = hi;
                    hi += 0.05;
                }
                if hi >= 2.8 {
                    continue;
                }
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if det(lo).signum() == det(mid).signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let t = 0.5 * (lo + hi);
                found += 1;
                // On the singularity two branches merge into a double root, which rounding
                // determines only to about the square root of its relative precision.
                check_pose_and_generating(&robot, &at(t), None);
                for offset in [-1e-5, -1e-7, 1e-7, 1e-5] {
                    let q = at(t + offset);
                    let conditioned = jacobian(&robot, &q).singular_values().min() >= 1e-5;
                    check_pose_and_generating(&robot, &q, conditioned.then_some(1e-6));
                }
            }
        }
        assert!(
            found >= 6,
            "{}: only {found} singular configurations",
            robot.name()
        );
    }
}

/// Wrist singularities of the two arms that have them in closed form: the free angle comes
/// from the seed and the pose is still met.
#[test]
fn wrist_singularity_of_the_skew_positioning_arm() {
    let [(robot, ..), ..] = arms(0.0);
    let ik = ClosedFormIk::new(&robot).unwrap();
    // q5 = 0 aligns axes 4 and 6.
    let q = [0.3, -0.4, 0.7, 0.5, 0.0, -0.2];
    let target = robot.fk(&q).unwrap();
    let seed = [0.3, -0.4, 0.7, 0.9, 0.0, 0.0];
    let sols = ik
        .solve(
            &target,
            &IkOptions {
                seed: Some(&seed),
                ..IkOptions::default()
            },
        )
        .unwrap();
    assert!(sols[0].singularity.wrist);
    assert!((sols[0].q[3] - 0.9).abs() < 1e-12);
    for s in &sols {
        let (dp, dr) = pose_distance(&robot.fk(&s.q).unwrap(), &target);
        assert!(dp < 1e-9 && dr < 1e-9, "{dp:e} {dr:e}");
    }
}
