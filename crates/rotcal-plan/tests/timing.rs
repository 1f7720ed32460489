//! Time-optimal time parameterization: analytic optima of a double integrator, limit re-checks
//! on rotcal6 (torque by the core's RNEA), infeasibility, monotonicity and bad input.

use rotcal_core::robots::rotcal6;
use rotcal_core::{DynamicsData, Robot};
use rotcal_plan::timing::{
    time_optimal, time_optimal_kinematic, JointPath, KinematicLimits, TimedTrajectory, TimingError,
    TimingOptions,
};

fn options(samples: usize) -> TimingOptions {
    TimingOptions {
        samples,
        ..TimingOptions::default()
    }
}

fn line(length: f64) -> JointPath {
    JointPath::through_waypoints(&[0.0, length], 1).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn double_integrator_bang_bang_matches_the_analytic_time() {
    // Rest to rest over L with |q̈| ≤ a only: accelerate to L/2, brake: T = 2 sqrt(L / a).
    for (length, acc, samples) in [(1.5, 2.0, 101), (-0.8, 5.0, 60), (3.0, 0.7, 41)] {
        let limits = KinematicLimits::new(vec![f64::INFINITY], vec![acc]).unwrap();
        let traj = time_optimal_kinematic(&line(length), &limits, &options(samples)).unwrap();
        let expected = 2.0 * (length.abs() / acc).sqrt();
        assert!(
            rel(traj.duration(), expected) < 1e-3,
            "L = {length}: {} s vs {expected} s",
            traj.duration()
        );
        assert_eq!(traj.len(), samples);
    }
}

#[test]
fn double_integrator_with_a_velocity_cap_gives_the_trapezoid_time() {
    // L = 4, a = 2, v = 2: 1 s up to speed over 1 rad, 1 s cruising 2 rad, 1 s braking: 3 s.
    // And a cap that is not reached (v = 10) gives the bang-bang time 2 sqrt(L / a).
    for (v, samples, expected) in [
        (2.0, 201, 3.0),
        (1.0, 150, 4.0 + 0.5),
        (10.0, 80, 2.0 * 2f64.sqrt()),
    ] {
        let limits = KinematicLimits::new(vec![v], vec![2.0]).unwrap();
        let traj = time_optimal_kinematic(&line(4.0), &limits, &options(samples)).unwrap();
        assert!(
            rel(traj.duration(), expected) < 1e-3,
            "v = {v}: {} s vs {expected} s",
            traj.duration()
        );
        let peak = traj
            .velocities()
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        assert!(peak <= v * (1.0 + 1e-6));
    }
}

#[test]
fn double_integrator_from_a_moving_start() {
    // Start at speed v0, stop at rest, |q̈| ≤ a over L: peak speed vp² = a L + v0² / 2,
    // T = (vp − v0) / a + vp / a.
    let (length, acc, v0) = (2.0, 1.5, 1.0);
    let limits = KinematicLimits::new(vec![f64::INFINITY], vec![acc]).unwrap();
    let opts = TimingOptions {
        samples: 200,
        start_speed: v0,
        ..TimingOptions::default()
    };
    let traj = time_optimal_kinematic(&line(length), &limits, &opts).unwrap();
    let vp = (acc * length + 0.5 * v0 * v0).sqrt();
    let expected = (vp - v0) / acc + vp / acc;
    assert!(
        rel(traj.duration(), expected) < 1e-3,
        "{} vs {expected}",
        traj.duration()
    );
    assert!((traj.velocities()[0] - v0).abs() < 1e-9);
}

/// A multi-waypoint rotcal6 path inside the joint limits.
fn rotcal6_path() -> JointPath {
    let waypoints = [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.6, 0.5, -0.3, 1.0, 0.6, -0.5],
        [1.2, -0.2, 0.5, -0.5, 1.2, 0.8],
        [0.3, 0.8, 0.2, 0.4, -0.6, 1.5],
        [-0.5, 0.3, -0.4, -1.0, 0.3, 0.0],
    ];
    JointPath::through_waypoints(waypoints.as_flattened(), 6).unwrap()
}

fn rotcal6_limits(robot: &Robot, scale: f64) -> (KinematicLimits, Vec<f64>) {
    let kin = KinematicLimits::new(
        robot
            .joints()
            .iter()
            .map(|j| scale * j.limits.velocity)
            .collect(),
        [10.0, 10.0, 12.0, 20.0, 20.0, 30.0]
            .iter()
            .map(|a| scale * a)
            .collect(),
    )
    .unwrap();
    // Below the rated efforts, so that the torque limits shape the motion.
    let torque = [120.0, 120.0, 60.0, 20.0, 20.0, 12.0]
        .iter()
        .map(|t| scale * t)
        .collect();
    (kin, torque)
}

/// Largest ratio |value| / limit over every sample and joint.
fn worst(values: &[f64], limits: &[f64]) -> f64 {
    values
        .chunks_exact(limits.len())
        .flat_map(|row| row.iter().zip(limits).map(|(v, l)| v.abs() / l))
        .fold(0.0, f64::max)
}

/// RNEA torques (rigid body, friction off) at `(q, v, a)` rows.
fn rnea_torques(
    robot: &Robot,
    data: &mut DynamicsData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Vec<f64> {
    let n = robot.dof();
    let mut tau = Vec::with_capacity(q.len());
    for k in 0..q.len() / n {
        let r = k * n..(k + 1) * n;
        tau.extend_from_slice(
            robot
                .rnea(
                    &q[r.clone()],
                    &v[r.clone()],
                    &a[r],
                    &rotcal_core::DynamicsOptions::default(),
                    data,
                )
                .unwrap(),
        );
    }
    tau
}

/// The exact motion just before every sample (left-hand accelerations), rows of q, v, a.
fn left_limits(traj: &TimedTrajectory) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = traj.dof();
    let (mut q, mut v, mut a) = (Vec::new(), Vec::new(), Vec::new());
    let (mut qk, mut vk, mut ak) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for &t in &traj.times()[1..] {
        traj.sample(t - 1e-10, &mut qk, &mut vk, &mut ak);
        q.extend_from_slice(&qk);
        v.extend_from_slice(&vk);
        a.extend_from_slice(&ak);
    }
    (q, v, a)
}

#[test]
fn rotcal6_torque_limited_motion_meets_every_limit_when_rechecked() {
    let robot = rotcal6();
    let mut data = robot.dynamics_data();
    let opts = rotcal_core::DynamicsOptions::default();
    let path = rotcal6_path();
    let (kin, torque) = rotcal6_limits(&robot, 1.0);
    let traj = time_optimal(&path, &kin, &torque, &robot, &opts, &options(150)).unwrap();
    let tol = 1.0 + 1e-5;

    // Samples as stored (right-hand accelerations) and just before each sample (left-hand).
    let tau = rnea_torques(
        &robot,
        &mut data,
        traj.positions(),
        traj.velocities(),
        traj.accelerations(),
    );
    assert!(worst(traj.velocities(), kin.velocity()) <= tol);
    assert!(worst(traj.accelerations(), kin.acceleration()) <= tol);
    let worst_tau = worst(&tau, &torque);
    assert!(worst_tau <= tol, "torque ratio {worst_tau}");
    let (q, v, a) = left_limits(&traj);
    assert!(worst(&v, kin.velocity()) <= tol);
    assert!(worst(&a, kin.acceleration()) <= tol);
    assert!(worst(&rnea_torques(&robot, &mut data, &q, &v, &a), &torque) <= tol);

    // Time optimal: the torque limits bind somewhere, and they cost time over the kinematic
    // limits alone.
    assert!(
        worst_tau > 0.999,
        "torque never reaches its limit: {worst_tau}"
    );
    let free = time_optimal_kinematic(&path, &kin, &options(150)).unwrap();
    assert!(free.duration() < traj.duration() * (1.0 - 1e-3));

    // The stored velocities agree with the time law: central differences of the exact motion.
    let n = robot.dof();
    let (mut qp, mut qm, mut w, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let h = 1e-6;
    for (k, &t) in traj.times().iter().enumerate().skip(1).step_by(7) {
        if k + 1 == traj.len() {
            break;
        }
        traj.sample(t + h, &mut qp, &mut w, &mut z);
        traj.sample(t - h, &mut qm, &mut w, &mut z);
        for i in 0..n {
            let fd = (qp[i] - qm[i]) / (2.0 * h);
            assert!(
                (fd - traj.velocities()[k * n + i]).abs() < 1e-5,
                "sample {k} joint {i}"
            );
        }
    }

    // Between samples (1 kHz), the limits hold up to the discretisation error.
    let (times, positions) = traj.resample(1000.0).unwrap();
    assert!((times[times.len() - 1] - traj.duration()).abs() < 1e-12);
    let (mut qs, mut vs, mut as_) = (Vec::new(), Vec::new(), Vec::new());
    let (mut qk, mut vk, mut ak) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (i, &t) in times.iter().enumerate() {
        traj.sample(t, &mut qk, &mut vk, &mut ak);
        assert_eq!(&qk[..], &positions[i * n..(i + 1) * n]);
        qs.extend_from_slice(&qk);
        vs.extend_from_slice(&vk);
        as_.extend_from_slice(&ak);
    }
    assert!(worst(&vs, kin.velocity()) <= 1.01);
    assert!(worst(&as_, kin.acceleration()) <= 1.02);
    assert!(worst(&rnea_torques(&robot, &mut data, &qs, &vs, &as_), &torque) <= 1.02);

    // The fixed-rate samples feed the core's spline trajectory (for `simulate`).
    let reference = traj.to_joint_trajectory(1000.0).unwrap();
    assert!((reference.end_time() - traj.duration()).abs() < 1e-12);
    let mid = times[times.len() / 2];
    reference.sample(mid, &mut qk, &mut vk, &mut ak);
    traj.sample(mid, &mut qp, &mut vk, &mut ak);
    assert!(qk.iter().zip(&qp).all(|(a, b)| (a - b).abs() < 1e-6));
}

#[test]
fn tighter_limits_never_give_a_shorter_time() {
    let robot = rotcal6();
    let opts = rotcal_core::DynamicsOptions::default();
    let path = rotcal6_path();
    let mut last = 0.0;
    for scale in [1.5, 1.0, 0.9, 0.8] {
        let (kin, torque) = rotcal6_limits(&robot, scale);
        let t = time_optimal(&path, &kin, &torque, &robot, &opts, &options(80))
            .unwrap()
            .duration();
        assert!(t >= last * (1.0 - 1e-6), "scale {scale}: {t} s < {last} s");
        last = t;
    }
    // Tightening only the torque limits of the rated efforts.
    let (kin, torque) = rotcal6_limits(&robot, 1.0);
    let base = time_optimal(&path, &kin, &torque, &robot, &opts, &options(80))
        .unwrap()
        .duration();
    let tight: Vec<f64> = torque.iter().map(|t| 0.8 * t).collect();
    let slower = time_optimal(&path, &kin, &tight, &robot, &opts, &options(80))
        .unwrap()
        .duration();
    assert!(slower >= base * (1.0 - 1e-6));
    // Tight enough, no motion along the path exists: an error naming a sample.
    let (kin, torque) = rotcal6_limits(&robot, 0.6);
    let err = time_optimal(&path, &kin, &torque, &robot, &opts, &options(80)).unwrap_err();
    assert!(matches!(err, TimingError::InfeasibleSample { .. }), "{err}");
}

#[test]
fn torque_below_gravity_is_reported_at_the_first_infeasible_sample() {
    let robot = rotcal6();
    let mut data = robot.dynamics_data();
    let opts = rotcal_core::DynamicsOptions::default();
    // Joint 2 tilts the upper arm from upright (little gravity torque) to 60 degrees.
    let path = JointPath::through_waypoints(
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.05, 0.0, 0.0, 0.0, 0.0],
        6,
    )
    .unwrap();
    let samples = 60;
    // Slow motion: the dynamic part of the torque stays far below the margin used below.
    let kin = KinematicLimits::new(vec![0.2; 6], vec![0.2; 6]).unwrap();
    let gravity_at = |data: &mut DynamicsData, k: usize| {
        let s = path.length() * k as f64 / (samples - 1) as f64;
        let (mut q, mut dq, mut ddq) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        path.evaluate(s, &mut q, &mut dq, &mut ddq);
        robot
            .gravity_torque(&q, &rotcal_core::DynamicsOptions::default(), data)
            .unwrap()[1]
            .abs()
    };
    let g_max = (0..samples)
        .map(|k| gravity_at(&mut data, k))
        .fold(0.0, f64::max);
    assert!(g_max > 50.0, "the test path should load joint 2: {g_max}");
    let limit = 0.5 * g_max;
    let torque = [250.0, limit, 120.0, 40.0, 40.0, 25.0];
    let err = time_optimal(&path, &kin, &torque, &robot, &opts, &options(samples)).unwrap_err();
    assert!(err.to_string().contains("gravity"), "{err}");
    let TimingError::InfeasibleSample {
        sample,
        samples: count,
        ..
    } = err
    else {
        panic!("expected an infeasible sample, got {err}");
    };
    assert_eq!(count, samples);
    let margin = 5.0;
    assert!(gravity_at(&mut data, sample) > limit - margin);
    for k in 0..sample {
        assert!(
            gravity_at(&mut data, k) <= limit + margin,
            "sample {k} was already infeasible"
        );
    }

    // Limits below gravity from the start: sample 0.
    let torque = [250.0, 1.0, 1.0, 40.0, 40.0, 25.0];
    let err = time_optimal(&path, &kin, &torque, &robot, &opts, &options(samples)).unwrap_err();
    assert!(
        matches!(err, TimingError::InfeasibleSample { sample: 0, .. }),
        "{err}"
    );
}

#[test]
fn unreachable_boundary_speed_is_an_error() {
    // Start at 3 rad/s under a 2 rad/s cap.
    let limits = KinematicLimits::new(vec![2.0], vec![1.0]).unwrap();
    let opts = TimingOptions {
        start_speed: 3.0,
        ..options(50)
    };
    let err = time_optimal_kinematic(&line(1.0), &limits, &opts).unwrap_err();
    assert!(
        matches!(err, TimingError::InfeasibleSample { sample: 0, .. }),
        "{err}"
    );
    // Too fast to stop within the path (v0² / 2a = 4.5 > 1): every sample is fine on its own.
    let limits = KinematicLimits::new(vec![5.0], vec![1.0]).unwrap();
    let err = time_optimal_kinematic(&line(1.0), &limits, &opts).unwrap_err();
    assert!(matches!(err, TimingError::Infeasible(_)), "{err}");
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    assert!(JointPath::through_waypoints(&[0.0, f64::NAN], 1).is_err());
    assert!(JointPath::through_waypoints(&[0.0, 1.0, 2.0], 2).is_err());
    assert!(JointPath::through_waypoints(&[0.0], 1).is_err());
    assert!(JointPath::through_waypoints(&[0.0, 1.0], 0).is_err());
    assert!(JointPath::through_waypoints(&[0.0, 1.0, 1.0], 1).is_err());
    assert!(KinematicLimits::new(vec![0.0], vec![1.0]).is_err());
    assert!(KinematicLimits::new(vec![1.0], vec![-1.0]).is_err());
    assert!(KinematicLimits::new(vec![1.0], vec![f64::NAN]).is_err());
    assert!(KinematicLimits::new(vec![1.0], vec![1.0, 1.0]).is_err());

    let limits = KinematicLimits::new(vec![1.0], vec![1.0]).unwrap();
    assert!(time_optimal_kinematic(&line(1.0), &limits, &options(2)).is_err());
    let neg = TimingOptions {
        end_speed: -1.0,
        ..options(10)
    };
    assert!(time_optimal_kinematic(&line(1.0), &limits, &neg).is_err());
    let two = JointPath::through_waypoints(&[0.0, 0.0, 1.0, 1.0], 2).unwrap();
    assert!(matches!(
        time_optimal_kinematic(&two, &limits, &options(10)),
        Err(TimingError::WrongLength { .. })
    ));

    let robot = rotcal6();
    let opts = rotcal_core::DynamicsOptions::default();
    let path = rotcal6_path();
    let (kin, torque) = rotcal6_limits(&robot, 1.0);
    let mut bad = torque.clone();
    bad[3] = 0.0;
    assert!(matches!(
        time_optimal(&path, &kin, &bad, &robot, &opts, &options(10)),
        Err(TimingError::InvalidLimit {
            what: "torque",
            joint: 3,
            ..
        })
    ));
    assert!(time_optimal(&path, &kin, &torque[..5], &robot, &opts, &options(10)).is_err());
    assert!(time_optimal(&line(1.0), &limits, &[1.0], &robot, &opts, &options(10)).is_err());
    let traj = time_optimal_kinematic(&line(1.0), &limits, &options(10)).unwrap();
    assert!(traj.resample(0.0).is_err());
    assert!(traj.resample(f64::NAN).is_err());
}

#[test]
fn spline_path_passes_through_the_waypoints_with_consistent_derivatives() {
    let path = rotcal6_path();
    let knots = path.knots().to_vec();
    let (mut q, mut dq, mut ddq) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    path.evaluate(knots[2], &mut q, &mut dq, &mut ddq);
    assert!(q
        .iter()
        .zip([1.2, -0.2, 0.5, -0.5, 1.2, 0.8])
        .all(|(a, b)| (a - b).abs() < 1e-12));
    // Natural ends: no curvature at s = 0 and s = length.
    path.evaluate(0.0, &mut q, &mut dq, &mut ddq);
    assert!(ddq.iter().all(|v| v.abs() < 1e-12));
    let h = 1e-6;
    for s in [0.3, 1.7, 2.9, path.length() - 0.1] {
        let (mut qp, mut qm, mut dp, mut dm) = ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6]);
        path.evaluate(s + h, &mut qp, &mut dp, &mut ddq);
        path.evaluate(s - h, &mut qm, &mut dm, &mut ddq);
        path.evaluate(s, &mut q, &mut dq, &mut ddq);
        for i in 0..6 {
            assert!(((qp[i] - qm[i]) / (2.0 * h) - dq[i]).abs() < 1e-6);
            assert!(((dp[i] - dm[i]) / (2.0 * h) - ddq[i]).abs() < 1e-5);
        }
    }
}

#[test]
fn computed_torque_tracks_the_time_optimal_reference_within_the_torque_limits() {
    use rotcal_core::control::ComputedTorque;
    use rotcal_core::simulation::{simulate, SimulationOptions};
    let robot = rotcal6();
    let opts = rotcal_core::DynamicsOptions::default();
    let (kin, torque) = rotcal6_limits(&robot, 1.0);
    let traj = time_optimal(&rotcal6_path(), &kin, &torque, &robot, &opts, &options(150)).unwrap();
    let reference = traj.to_joint_trajectory(1000.0).unwrap();
    let rated: Vec<f64> = robot.joints().iter().map(|j| j.limits.effort).collect();
    let mut ctc = ComputedTorque::new(robot.clone(), vec![400.0; 6], vec![40.0; 6], rated).unwrap();
    let run = simulate(
        &robot,
        &opts,
        &mut ctc,
        &reference,
        &SimulationOptions::default(),
    )
    .unwrap();
    let summary = run.summary();
    assert!(
        summary.max_error.iter().all(|e| *e < 1e-3),
        "{:?}",
        summary.max_error
    );
    // With an exact model the controller applies the reference's inverse dynamics: the
    // time-optimal torques, up to the core's cubic spline through the 1 kHz samples, which
    // rings for a few milliseconds where the path acceleration jumps (bang-bang switches):
    // a few per cent of overshoot.
    let worst_tau = worst(&run.tau, &torque);
    assert!(
        worst_tau <= 1.06 && worst_tau > 0.95,
        "torque ratio {worst_tau}"
    );
}

#[test]
fn grids_beyond_the_sample_limit_are_refused() {
    use rotcal_plan::timing::MAX_TIMING_SAMPLES;
    let limits = KinematicLimits::new(vec![1.0], vec![2.0]).unwrap();
    for samples in [MAX_TIMING_SAMPLES + 1, 100_000, usize::MAX] {
        let e = time_optimal_kinematic(&line(1.0), &limits, &options(samples)).unwrap_err();
        assert!(e.to_string().contains("limit of `samples`"), "{e}");
    }
    // Tiny limits are met like large ones (the program is scale-free).
    for scale in [1e-6, 1e-4, 1.0, 1e3] {
        let limits = KinematicLimits::new(vec![scale], vec![2.0 * scale]).unwrap();
        let traj = time_optimal_kinematic(&line(1.0), &limits, &options(50)).unwrap();
        let peak = traj
            .velocities()
            .iter()
            .map(|v| v.abs())
            .fold(0.0, f64::max);
        assert!(peak <= scale * (1.0 + 1e-3), "{scale}: {peak}");
    }
}
