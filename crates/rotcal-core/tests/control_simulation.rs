//! Closed-loop tracking on rotcal6: computed-torque control against PID on a mismatched model
//! (±10 % link masses, a wrong payload) with sensor noise, the Table-7
//! style summary, determinism and divergence handling.

use rotcal_core::control::ComputedTorque;
use rotcal_core::simulation::{
    simulate, Integrator, JointTrajectory, SensorNoise, SimulationOptions, TrackingExperiment,
};
use rotcal_core::{robots, CoreError};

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

#[test]
fn computed_torque_beats_pid_on_every_joint_with_a_mismatched_model() {
    let result = TrackingExperiment::default().run().unwrap();
    assert_eq!(result.ctc.samples(), 4501);
    let table = &result.comparison;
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
    // The experiment's own mismatched model differs from the plant, as intended.
    let plant = robots::rotcal6();
    let model = TrackingExperiment::mismatched_model(&robots::rotcal6_table(), 0.1).unwrap();
    assert!((model.joints()[0].inertia.mass - 1.1 * plant.joints()[0].inertia.mass).abs() < 1e-12);
}

#[test]
fn same_seed_same_run_and_noise_matters() {
    let run = |seed| {
        TrackingExperiment {
            seed,
            ..TrackingExperiment::default()
        }
        .run()
        .unwrap()
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a.ctc, b.ctc);
    assert_eq!(a.pid, b.pid);
    assert_ne!(a.ctc.q, c.ctc.q);
}

#[test]
fn a_diverging_simulation_stops_with_an_error() {
    let robot = robots::rotcal6();
    let plant = rotcal_core::DynamicsOptions::default();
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
    match simulate(&robot, &plant, &mut ctc, &trajectory(), &options) {
        Err(CoreError::SimulationDiverged { time, .. }) => assert!(time < 4.0),
        other => panic!("expected divergence, got {:?}", other.map(|r| r.samples())),
    }
}

#[test]
fn bad_simulation_input_is_rejected() {
    let robot = robots::rotcal6();
    let plant = rotcal_core::DynamicsOptions::default();
    let mut ctc = ComputedTorque::new(
        robot.clone(),
        vec![100.0; 6],
        vec![20.0; 6],
        vec![f64::INFINITY; 6],
    )
    .unwrap();
    let traj = trajectory();
    let bad_step = SimulationOptions {
        step: -1e-3,
        ..SimulationOptions::default()
    };
    assert!(simulate(&robot, &plant, &mut ctc, &traj, &bad_step).is_err());
    let bad_noise = SimulationOptions {
        noise: Some(SensorNoise {
            q_std: f64::NAN,
            v_std: 0.0,
            seed: 0,
        }),
        ..SimulationOptions::default()
    };
    assert!(simulate(&robot, &plant, &mut ctc, &traj, &bad_noise).is_err());
    let short = JointTrajectory::from_samples(&[0.0, 1.0], &[0.0; 10], 5).unwrap();
    assert!(matches!(
        simulate(
            &robot,
            &plant,
            &mut ctc,
            &short,
            &SimulationOptions::default()
        ),
        Err(CoreError::WrongLength { .. })
    ));
}

#[test]
fn a_step_above_the_stable_bound_of_the_gains_is_refused() {
    use rotcal_core::control::Controller;
    let robot = robots::rotcal6();
    let plant = rotcal_core::DynamicsOptions::default();
    // K_p = 400, K_d = 40 (ω = 20 rad/s, critically damped): the held-acceleration error
    // dynamics are stable up to 2 / K_d = 50 ms.
    let mut ctc = ComputedTorque::new(
        robot.clone(),
        vec![400.0; 6],
        vec![40.0; 6],
        vec![f64::INFINITY; 6],
    )
    .unwrap();
    assert_eq!(ctc.stable_at(0.049), Some(true));
    assert_eq!(ctc.stable_at(0.051), Some(false));
    let at = |step: f64| SimulationOptions {
        step,
        noise: None,
        ..options(1)
    };
    match simulate(&robot, &plant, &mut ctc, &trajectory(), &at(0.055)) {
        Err(CoreError::SimulationDiverged { reason, .. }) => {
            assert!(reason.contains("stable bound"), "{reason}")
        }
        other => panic!(
            "expected a refused step, got {:?}",
            other.map(|r| r.samples())
        ),
    }
    // An integral gain within K_p K_d keeps the loop stable; beyond it (Routh-Hurwitz) the
    // loop is unstable at any step.
    let with_ki = |ki: f64| {
        ComputedTorque::new(
            robot.clone(),
            vec![400.0; 6],
            vec![40.0; 6],
            vec![f64::INFINITY; 6],
        )
        .unwrap()
        .with_integral_gain(vec![ki; 6])
        .unwrap()
    };
    assert_eq!(with_ki(4000.0).stable_at(0.01), Some(true));
    assert_eq!(with_ki(20_000.0).stable_at(1e-3), Some(false));
}

#[test]
fn a_pid_step_above_the_bound_of_its_gains_over_the_joint_inertias_is_refused() {
    use rotcal_core::control::{Controller, Pid};
    let robot = robots::rotcal6();
    let plant = rotcal_core::DynamicsOptions::default();
    let reference = trajectory();
    let (mut start, mut v, mut a) = (vec![0.0; 6], vec![0.0; 6], vec![0.0; 6]);
    reference.sample(reference.start_time(), &mut start, &mut v, &mut a);
    let mut data = robot.dynamics_data();
    let m = robot.mass_matrix(&start, &plant, &mut data).unwrap();
    let inertia: Vec<f64> = (0..6).map(|i| m[(i, i)]).collect();
    // K_p = 400 m, K_d = 40 m per joint: over the inertias m the error dynamics are those of
    // computed torque with K_p = 400, K_d = 40, stable up to 2 / 40 = 50 ms.
    let scaled = |g: f64| inertia.iter().map(|m| g * m).collect::<Vec<f64>>();
    let mut pid = Pid::new(
        scaled(400.0),
        vec![0.0; 6],
        scaled(40.0),
        vec![f64::INFINITY; 6],
    )
    .unwrap();
    assert_eq!(pid.stable_at(0.049), None, "gains alone do not tell");
    assert_eq!(pid.stable_on(0.049, &inertia), Some(true));
    assert_eq!(pid.stable_on(0.051, &inertia), Some(false));
    assert_eq!(pid.stable_on(0.051, &inertia[..5]), None);
    let at = |step: f64| SimulationOptions {
        step,
        noise: None,
        ..options(1)
    };
    match simulate(&robot, &plant, &mut pid, &trajectory(), &at(0.055)) {
        Err(CoreError::SimulationDiverged { reason, .. }) => {
            assert!(
                reason.contains("stable bound") && reason.contains("PID"),
                "{reason}"
            )
        }
        other => panic!(
            "expected a refused step, got {:?}",
            other.map(|r| r.samples())
        ),
    }
    // Well inside the bound the run goes ahead.
    assert!(simulate(&robot, &plant, &mut pid, &trajectory(), &at(0.01)).is_ok());
}

/// rotcal6 with a viscous damping on the last joint that makes semi-implicit Euler at 1 ms
/// unstable for that joint alone (`h b / m ≈ 2.5`, above the bound of 2), while the
/// controller's gains are stable at that step. No joint has a velocity limit, so only the
/// energy balance sees the speeds grow (their sign flips every step, so the angles barely
/// move and the tracking error stays small).
fn stiffly_damped_wrist(step: f64) -> (rotcal_core::Robot, rotcal_core::DynamicsOptions) {
    let mut table = robots::rotcal6_table();
    let robot = table.to_robot().unwrap();
    let mut plant = rotcal_core::DynamicsOptions::default();
    let mut data = robot.dynamics_data();
    let m = robot.mass_matrix(&[0.0; 6], &plant, &mut data).unwrap();
    let wrist_inertia = m[(5, 5)];
    table.rows[5].damping = 2.5 * wrist_inertia / step;
    for row in &mut table.rows {
        row.limits.velocity = f64::INFINITY;
    }
    plant.set_friction(true);
    (table.to_robot().unwrap(), plant)
}

#[test]
fn energy_created_by_an_unstable_integration_stops_the_run() {
    use rotcal_core::control::Pid;
    let step = 1e-3;
    let (robot, plant) = stiffly_damped_wrist(step);
    // Gains over the joint inertias, well inside the controller's stable bound at 1 ms.
    let mut data = robot.dynamics_data();
    let m = robot.mass_matrix(&[0.0; 6], &plant, &mut data).unwrap();
    let scaled = |g: f64| (0..6).map(|i| g * m[(i, i)]).collect::<Vec<f64>>();
    let mut pid = Pid::new(
        scaled(100.0),
        vec![0.0; 6],
        scaled(20.0),
        vec![f64::INFINITY; 6],
    )
    .unwrap();
    let at = |integrator| SimulationOptions {
        step,
        integrator,
        noise: None,
        ..options(1)
    };
    match simulate(
        &robot,
        &plant,
        &mut pid,
        &trajectory(),
        &at(Integrator::SemiImplicitEuler),
    ) {
        Err(CoreError::SimulationDiverged { time, reason }) => {
            assert!(
                reason.contains("created") && reason.contains("J"),
                "{reason}"
            );
            // Caught within a few dozen steps of the start.
            assert!(time < 0.1, "caught only at {time} s: {reason}");
        }
        other => panic!("expected divergence, got {:?}", other.map(|r| r.samples())),
    }
    // The same plant at a step where h b / m ≈ 0.25 runs through.
    let stable = SimulationOptions {
        step: step / 10.0,
        ..at(Integrator::SemiImplicitEuler)
    };
    assert!(simulate(&robot, &plant, &mut pid, &trajectory(), &stable).is_ok());
}

#[test]
fn the_energy_balance_holds_for_a_free_fall_and_for_a_friction_dissipating_arm() {
    use rotcal_core::control::Pid;
    // Zero gains: the arm falls freely under gravity (conservative; RK4 keeps the energy), and
    // with friction on it only loses energy. Neither may be flagged.
    let robot = robots::rotcal6();
    let mut free = Pid::new(
        vec![0.0; 6],
        vec![0.0; 6],
        vec![0.0; 6],
        vec![f64::INFINITY; 6],
    )
    .unwrap();
    let options = SimulationOptions {
        noise: None,
        ..options(1)
    };
    let mut plant = rotcal_core::DynamicsOptions::default();
    for friction in [false, true] {
        plant.set_friction(friction);
        match simulate(&robot, &plant, &mut free, &trajectory(), &options) {
            Ok(r) => assert_eq!(r.samples(), 4501),
            // A free fall may swing faster than the joints' limits allow; that, not the
            // energy balance, is what may stop it.
            Err(CoreError::SimulationDiverged { reason, .. }) => {
                assert!(!reason.contains("created"), "friction {friction}: {reason}")
            }
            Err(e) => panic!("{e}"),
        }
    }
}
