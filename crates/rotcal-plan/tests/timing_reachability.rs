//! The reachability solver (TOPP-RA) against the cone program on the same grid, scale
//! invariance, the dense check of the exact motion (velocity, acceleration, torque by RNEA at
//! 1 kHz) and the errors of limits that bound nothing.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::robots::rotcal6;
use rotcal_core::{DynamicsData, DynamicsOptions, Robot};
use rotcal_plan::timing::{
    time_optimal, time_optimal_kinematic, JointPath, KinematicLimits, TimedTrajectory, TimingError,
    TimingMethod, TimingOptions, VERIFY_TOLERANCE,
};

fn options(samples: usize, method: TimingMethod, refine: bool) -> TimingOptions {
    TimingOptions {
        samples,
        method,
        refine,
        ..TimingOptions::default()
    }
}

/// A seeded random rotcal6 path of `waypoints` waypoints within ±1.2 rad.
fn random_path(seed: u64, waypoints: usize) -> JointPath {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let w: Vec<f64> = (0..waypoints * 6)
        .map(|_| rng.random_range(-1.2..1.2))
        .collect();
    JointPath::through_waypoints(&w, 6).unwrap()
}

fn rotcal6_limits(robot: &Robot) -> (KinematicLimits, Vec<f64>) {
    let kin = KinematicLimits::from_robot(robot, vec![10.0, 10.0, 12.0, 20.0, 20.0, 30.0]).unwrap();
    (kin, vec![120.0, 120.0, 60.0, 20.0, 20.0, 12.0])
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn reachability_gives_the_cone_programs_optimum_on_the_same_grid() {
    let robot = rotcal6();
    let opts = DynamicsOptions::default();
    let (kin, torque) = rotcal6_limits(&robot);
    for (seed, samples) in [(1, 50), (2, 100), (3, 100), (4, 200), (5, 400)] {
        let path = random_path(seed, 4);
        let ra = options(samples, TimingMethod::Reachability, false);
        let socp = options(samples, TimingMethod::Socp, false);
        let a = time_optimal(&path, &kin, &torque, &robot, &opts, &ra).unwrap();
        let b = time_optimal(&path, &kin, &torque, &robot, &opts, &socp).unwrap();
        assert_eq!(a.len(), samples);
        assert!(
            rel(a.duration(), b.duration()) < 1e-6,
            "seed {seed}, {samples} samples: {} s vs {} s",
            a.duration(),
            b.duration()
        );
        let a = time_optimal_kinematic(&path, &kin, &ra).unwrap();
        let b = time_optimal_kinematic(&path, &kin, &socp).unwrap();
        assert!(
            rel(a.duration(), b.duration()) < 1e-6,
            "kinematic, seed {seed}: {} s vs {} s",
            a.duration(),
            b.duration()
        );
    }
}

#[test]
fn moving_boundary_speeds_agree_with_the_cone_program() {
    let path = random_path(9, 3);
    let kin = KinematicLimits::new(vec![2.0; 6], vec![5.0; 6]).unwrap();
    for (start, end) in [(0.5, 0.0), (0.0, 0.8), (0.7, 0.4)] {
        let mut ra = options(120, TimingMethod::Reachability, false);
        (ra.start_speed, ra.end_speed) = (start, end);
        let socp = TimingOptions {
            method: TimingMethod::Socp,
            ..ra.clone()
        };
        let a = time_optimal_kinematic(&path, &kin, &ra).unwrap();
        let b = time_optimal_kinematic(&path, &kin, &socp).unwrap();
        assert!(rel(a.duration(), b.duration()) < 1e-6, "{start} {end}");
        assert!((a.path_speeds()[0] - start).abs() < 1e-12);
        assert!((a.path_speeds()[119] - end).abs() < 1e-12);
    }
}

/// Largest ratio |value| / limit at the stored samples.
fn worst_at_samples(values: &[f64], limits: &[f64]) -> f64 {
    values
        .chunks_exact(limits.len())
        .flat_map(|row| row.iter().zip(limits).map(|(v, l)| v.abs() / l))
        .fold(0.0, f64::max)
}

#[test]
fn scaled_limits_give_the_scaled_motion_down_to_tiny_limits() {
    // Velocity limits × λ and acceleration limits × λ² scale every path speed by λ, so the
    // duration by 1 / λ, whatever λ.
    let path = random_path(11, 4);
    let (v, a) = (
        vec![1.5, 1.2, 2.0, 3.0, 3.0, 4.0],
        vec![8.0, 6.0, 9.0, 15.0, 15.0, 20.0],
    );
    let opts = options(100, TimingMethod::Reachability, false);
    let base = time_optimal_kinematic(
        &path,
        &KinematicLimits::new(v.clone(), a.clone()).unwrap(),
        &opts,
    )
    .unwrap()
    .duration();
    for lambda in [1e3, 1e-4, 1e-6] {
        let kin = KinematicLimits::new(
            v.iter().map(|x| lambda * x).collect(),
            a.iter().map(|x| lambda * lambda * x).collect(),
        )
        .unwrap();
        let traj = time_optimal_kinematic(&path, &kin, &opts).unwrap();
        assert!(rel(traj.duration() * lambda, base) < 1e-9, "λ = {lambda}");
        assert!(worst_at_samples(traj.velocities(), kin.velocity()) <= 1.0 + 1e-9);
        assert!(worst_at_samples(traj.accelerations(), kin.acceleration()) <= 1.0 + 1e-9);
        // With the dense check as well (slow motions are checked per interval).
        let refined =
            time_optimal_kinematic(&path, &kin, &options(100, TimingMethod::Reachability, true))
                .unwrap();
        let ratio = dense_worst(&refined, &kin, None);
        assert!(ratio <= 1.0 + VERIFY_TOLERANCE, "λ = {lambda}: {ratio}");
    }
}

#[test]
fn limits_that_bound_nothing_are_errors() {
    let path = random_path(12, 3);
    let none = KinematicLimits::new(vec![f64::INFINITY; 6], vec![f64::INFINITY; 6]).unwrap();
    let err = time_optimal_kinematic(&path, &none, &TimingOptions::default()).unwrap_err();
    assert!(matches!(err, TimingError::InvalidArgument(_)), "{err}");
    assert!(err.to_string().contains("infinite"), "{err}");
    // A limit only on a joint that does not move bounds nothing either.
    let still = JointPath::through_waypoints(&[0.0, 0.0, 1.0, 0.0], 2).unwrap();
    let kin = KinematicLimits::new(vec![f64::INFINITY, 1.0], vec![f64::INFINITY, 1.0]).unwrap();
    let err = time_optimal_kinematic(&still, &kin, &TimingOptions::default()).unwrap_err();
    assert!(err.to_string().contains("bounds the path speed"), "{err}");
}

/// The worst ratio of a joint velocity, acceleration or RNEA torque to its limit over the
/// exact motion at 1 kHz, both sides of every grid sample included.
fn dense_worst(
    traj: &TimedTrajectory,
    kin: &KinematicLimits,
    mut torque: Option<(&Robot, &mut DynamicsData, &[f64])>,
) -> f64 {
    let n = traj.dof();
    let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // 1 kHz, but at most 200 points per grid interval for very slow motions; and just before
    // every sample (the acceleration of the interval before it).
    let grid = traj.times();
    let mut times: Vec<f64> = grid
        .windows(2)
        .flat_map(|w| {
            let points = ((w[1] - w[0]) * 1000.0).ceil().clamp(1.0, 200.0) as usize;
            (0..points).map(move |j| w[0] + (w[1] - w[0]) * j as f64 / points as f64)
        })
        .collect();
    times.extend(grid.iter().map(|t| t * (1.0 - 1e-12)));
    let mut worst: f64 = 0.0;
    for t in times {
        traj.sample(t, &mut q, &mut v, &mut a);
        worst = worst
            .max(worst_at_samples(&v, kin.velocity()))
            .max(worst_at_samples(&a, kin.acceleration()));
        if let Some((robot, data, limits)) = torque.as_mut() {
            let tau = robot
                .rnea(&q, &v, &a, &DynamicsOptions::default(), data)
                .unwrap();
            worst = worst.max(worst_at_samples(tau, limits));
        }
    }
    worst
}

#[test]
fn dense_check_keeps_every_limit_between_the_grid_samples() {
    let robot = rotcal6();
    let mut data = robot.dynamics_data();
    let opts = DynamicsOptions::default();
    let (kin, torque) = rotcal6_limits(&robot);
    let mut overshoot: f64 = 0.0;
    for (seed, samples) in [(21, 50), (22, 100), (23, 100)] {
        let path = random_path(seed, 4);
        let coarse = time_optimal(
            &path,
            &kin,
            &torque,
            &robot,
            &opts,
            &options(samples, TimingMethod::Reachability, false),
        )
        .unwrap();
        overshoot = overshoot.max(dense_worst(
            &coarse,
            &kin,
            Some((&robot, &mut data, &torque)),
        ));
        let refined = time_optimal(
            &path,
            &kin,
            &torque,
            &robot,
            &opts,
            &options(samples, TimingMethod::Reachability, true),
        )
        .unwrap();
        let after = dense_worst(&refined, &kin, Some((&robot, &mut data, &torque)));
        assert!(after <= 1.0 + VERIFY_TOLERANCE, "seed {seed}: {after}");
        // Refinement only adds constraints between samples: never faster.
        assert!(refined.duration() >= coarse.duration() * (1.0 - 1e-9));
        // Kinematic limits only.
        let refined = time_optimal_kinematic(
            &path,
            &kin,
            &options(samples, TimingMethod::Reachability, true),
        )
        .unwrap();
        assert!(dense_worst(&refined, &kin, None) <= 1.0 + VERIFY_TOLERANCE);
    }
    // Without the check the motion overshoots between samples (what the check is for).
    assert!(overshoot > 1.0 + VERIFY_TOLERANCE, "{overshoot}");
}
