//! Closed-loop tracking on rotcal6: computed-torque control against PID on a mismatched model
//! (±10 % link masses, a wrong payload) with sensor noise, the Table-7
//! style summary, determinism and divergence handling.

use nalgebra::Vector3;
use rotcal_core::control::{ComputedTorque, Pid};
use rotcal_core::simulation::{
    simulate, Integrator, JointTrajectory, SensorNoise, SimulationOptions, TrackingComparison,
};
use rotcal_core::{robots, CoreError, DynamicsData, Inertia, Robot};

/// A multi-waypoint trajectory of the kind a planner produces (within rotcal6's limits).
fn trajectory() -> JointTrajectory {
    let waypoints = [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.5, -0.4, 0.3, 0.8, -0.5, 1.0],
        [0.9, 0.2, -0.4, -0.6, 0.7, -0.5],
        [0.2, 0.5, 0.2, 0.4, -0.3, 0.8],
        [-0.4, 0.1, -0.2, 0.0, 0.4, 0.0],
    ];
    let times = [0.0, 1.0, 2.0, 3.0, 4.0];
    let flat: Vec<f64> = waypoints.iter().flatten().copied().collect();
    JointTrajectory::from_samples(&times, &flat, 6).unwrap()
}

/// The real robot: rotcal6 carrying a 3 kg tool, centre of mass 7 cm out on the flange axis.
///
/// (With the tool's centre of mass 2 cm off that axis and the controllers not knowing it, the
/// unmodelled torque on the light wrist joint 6 dominates its error for both controllers,
/// which then track joint 6 equally well; the other joints keep CTC's advantage.)
fn plant() -> (Robot, DynamicsData) {
    let robot = robots::rotcal6();
    let mut data = robot.dynamics_data();
    let tool = Inertia::from_components(
        3.0,
        Vector3::new(0.0, 0.0, 0.07),
        [0.004, 0.004, 0.003, 0.0, 0.0, 0.0],
    )
    .unwrap();
    data.set_payload(Some(tool)).unwrap();
    (robot, data)
}

/// The controllers' belief: link masses (and inertias) off by +10 % / −10 % alternately, and
/// a wrong payload (2.4 kg instead of 3 kg, centre of mass 5 cm instead of 7 cm out, wrong
/// inertia).
fn mismatched_model() -> Robot {
    let mut table = robots::rotcal6_table();
    for (k, row) in table.rows.iter_mut().enumerate() {
        let s = if k % 2 == 0 { 1.1 } else { 0.9 };
        if let Some(i) = &mut row.inertia {
            i.mass *= s;
            i.inertia_com *= s;
        }
    }
    table.to_robot().unwrap()
}

fn believed_payload() -> Inertia {
    Inertia::from_components(
        2.4,
        Vector3::new(0.0, 0.0, 0.05),
        [0.003, 0.003, 0.002, 0.0, 0.0, 0.0],
    )
    .unwrap()
}

fn options(seed: u64) -> SimulationOptions {
    SimulationOptions {
        noise: Some(SensorNoise {
            q_std: 1e-4,
            v_std: 1e-3,
            seed,
        }),
        settle_time: 0.5,
        ..SimulationOptions::default()
    }
}

/// Both controllers get the same closed-loop poles, a triple pole at −ω (ω = 20 rad/s):
/// CTC through `Kp = 3ω², Kd = 3ω, Ki = ω³` on the commanded acceleration (the PID outer loop
/// of the paper's Figure 3); PID through the same gains times the model's mass-matrix diagonal
/// at the start (with the believed payload).
fn controllers(model: &Robot) -> (ComputedTorque, Pid) {
    let omega: f64 = 20.0;
    let (kp, kd, ki) = (3.0 * omega * omega, 3.0 * omega, omega.powi(3));
    let limits: Vec<f64> = model.joints().iter().map(|j| j.limits.effort).collect();
    let mut ctc = ComputedTorque::new(model.clone(), vec![kp; 6], vec![kd; 6], limits.clone())
        .unwrap()
        .with_integral_gain(vec![ki; 6])
        .unwrap();
    ctc.data_mut()
        .set_payload(Some(believed_payload()))
        .unwrap();
    let mut data = model.dynamics_data();
    data.set_payload(Some(believed_payload())).unwrap();
    let m = model.mass_matrix(&[0.0; 6], &mut data).unwrap();
    let diag: Vec<f64> = (0..6).map(|i| m[(i, i)]).collect();
    let scaled = |g: f64| diag.iter().map(|d| d * g).collect::<Vec<f64>>();
    let pid = Pid::new(scaled(kp), scaled(ki), scaled(kd), limits).unwrap();
    (ctc, pid)
}

#[test]
fn computed_torque_beats_pid_on_every_joint_with_a_mismatched_model() {
    let (robot, mut data) = plant();
    let model = mismatched_model();
    let (mut ctc, mut pid) = controllers(&model);
    let traj = trajectory();
    let ctc_run = simulate(&robot, &mut data, &mut ctc, &traj, &options(42)).unwrap();
    let pid_run = simulate(&robot, &mut data, &mut pid, &traj, &options(42)).unwrap();
    assert_eq!(ctc_run.samples(), 4501);
    let table = TrackingComparison {
        candidate: ctc_run.summary(),
        baseline: pid_run.summary(),
    };
    eprintln!("{table}");
    for (i, r) in table.max_reduction_percent().iter().enumerate() {
        assert!(
            table.candidate.max_error[i] < table.baseline.max_error[i],
            "joint {i}: CTC max error {} >= PID {} ({r:.1} %)",
            table.candidate.max_error[i],
            table.baseline.max_error[i]
        );
    }
    // Both actually track: errors well below the motion (about 1 rad).
    assert!(table.baseline.max_error.iter().all(|e| *e < 0.5));
    assert!(table.candidate.max_error.iter().all(|e| *e < 0.05));
}

#[test]
fn same_seed_same_run_and_noise_matters() {
    let (robot, mut data) = plant();
    let (mut ctc, _) = controllers(&mismatched_model());
    let traj = trajectory();
    let a = simulate(&robot, &mut data, &mut ctc, &traj, &options(7)).unwrap();
    let b = simulate(&robot, &mut data, &mut ctc, &traj, &options(7)).unwrap();
    let c = simulate(&robot, &mut data, &mut ctc, &traj, &options(8)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.q, c.q);
}

#[test]
fn a_diverging_simulation_stops_with_an_error() {
    let robot = robots::rotcal6();
    let mut data = robot.dynamics_data();
    // Absurd gains, no torque limit, explicit-ish integration: the loop is unstable.
    let mut ctc = ComputedTorque::new(
        robot.clone(),
        vec![1e12; 6],
        vec![0.0; 6],
        vec![f64::INFINITY; 6],
    )
    .unwrap();
    let options = SimulationOptions {
        integrator: Integrator::SemiImplicitEuler,
        ..options(1)
    };
    match simulate(&robot, &mut data, &mut ctc, &trajectory(), &options) {
        Err(CoreError::SimulationDiverged { time, .. }) => assert!(time < 4.0),
        other => panic!("expected divergence, got {:?}", other.map(|r| r.samples())),
    }
}

#[test]
fn bad_simulation_input_is_rejected() {
    let robot = robots::rotcal6();
    let mut data = robot.dynamics_data();
    let (mut ctc, _) = controllers(&robot);
    let traj = trajectory();
    let bad_step = SimulationOptions {
        step: -1e-3,
        ..SimulationOptions::default()
    };
    assert!(simulate(&robot, &mut data, &mut ctc, &traj, &bad_step).is_err());
    let bad_noise = SimulationOptions {
        noise: Some(SensorNoise {
            q_std: f64::NAN,
            v_std: 0.0,
            seed: 0,
        }),
        ..SimulationOptions::default()
    };
    assert!(simulate(&robot, &mut data, &mut ctc, &traj, &bad_noise).is_err());
    let short = JointTrajectory::from_samples(&[0.0, 1.0], &[0.0; 10], 5).unwrap();
    assert!(matches!(
        simulate(
            &robot,
            &mut data,
            &mut ctc,
            &short,
            &SimulationOptions::default()
        ),
        Err(CoreError::WrongLength { .. })
    ));
}
