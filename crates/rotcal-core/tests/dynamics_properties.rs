//! Properties of the dynamics on random configurations (seeded): `M` symmetric positive
//! definite, `Ṁ − 2C` skew, `C q̇ = nle − G`, `rnea(q, q̇, fd(q, q̇, τ)) = τ` for both forward
//! dynamics paths, payload and TCP wrench against the Jacobian, friction, energy conservation
//! of free motion, and clear errors on bad input.

mod common;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::simulation::{Integrator, Stepper};
use rotcal_core::{robots, CoreError, Inertia, JacobianFrame, Robot};

/// rotcal6, plus UR5 and Panda when `../shared` is present.
fn robots_under_test() -> Vec<Robot> {
    let mut list = vec![robots::rotcal6()];
    for name in ["ur5", "panda"] {
        if let Some((robot, _)) = common::reference_robot(name) {
            list.push(robot);
        }
    }
    list
}

fn random_vec(rng: &mut ChaCha8Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n)
        .map(|_| scale * (2.0 * rng.random::<f64>() - 1.0))
        .collect()
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a: f64, b| a.max(b.abs()))
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for robot in robots_under_test() {
        let mut data = robot.dynamics_data();
        let opts = rotcal_core::DynamicsOptions::default();
        for _ in 0..50 {
            let q = robot.random_configuration(&mut rng);
            let m = robot.mass_matrix(&q, &opts, &mut data).unwrap().clone();
            assert!(
                max_abs(&(&m - m.transpose())) <= 1e-14 * max_abs(&m),
                "{}: M not symmetric",
                robot.name()
            );
            let min_eig = m.symmetric_eigenvalues().min();
            assert!(min_eig > 0.0, "{}: min eigenvalue {min_eig}", robot.name());
        }
    }
}

#[test]
fn coriolis_matrix_is_consistent_and_m_dot_minus_2c_is_skew() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for robot in robots_under_test() {
        let n = robot.dof();
        let mut data = robot.dynamics_data();
        let opts = rotcal_core::DynamicsOptions::default();
        for _ in 0..30 {
            let q = robot.random_configuration(&mut rng);
            let v = random_vec(&mut rng, n, 2.0);
            let c = robot
                .coriolis_matrix(&q, &v, &opts, &mut data)
                .unwrap()
                .clone();
            let nle = DVector::from_column_slice(
                robot.nonlinear_effects(&q, &v, &opts, &mut data).unwrap(),
            );
            let g = DVector::from_column_slice(robot.gravity_torque(&q, &opts, &mut data).unwrap());
            let cv = &c * DVector::from_column_slice(&v);
            let err = (&cv - (&nle - &g)).amax();
            assert!(
                err <= 1e-10 * (1.0 + cv.amax()),
                "{}: C v error {err:e}",
                robot.name()
            );

            // Ṁ by central differences along v.
            let h = 1e-6;
            let shifted =
                |s: f64| -> Vec<f64> { q.iter().zip(&v).map(|(a, b)| a + s * b).collect() };
            let m_plus = robot
                .mass_matrix(&shifted(h), &opts, &mut data)
                .unwrap()
                .clone();
            let m_minus = robot
                .mass_matrix(&shifted(-h), &opts, &mut data)
                .unwrap()
                .clone();
            let m_dot = (m_plus - m_minus) / (2.0 * h);
            let n_mat = &m_dot - 2.0 * &c;
            let asym = max_abs(&(&n_mat + n_mat.transpose()));
            let scale = max_abs(&m_dot).max(max_abs(&c));
            assert!(
                asym <= 1e-6 * scale,
                "{}: |N + Nᵀ| = {asym:e} (scale {scale:e})",
                robot.name()
            );
        }
    }
}

#[test]
fn inverse_of_forward_dynamics_is_identity_with_every_option() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for robot in robots_under_test() {
        let n = robot.dof();
        let mut data = robot.dynamics_data();
        let mut opts = rotcal_core::DynamicsOptions::default();
        for trial in 0..40 {
            // Every fourth trial with payload, friction, a TCP wrench and odd gravity.
            if trial % 4 == 3 {
                let payload = Inertia::from_components(
                    1.5,
                    Vector3::new(0.02, -0.01, 0.05),
                    [0.004, 0.005, 0.003, 0.0002, 0.0, -0.0001],
                )
                .unwrap();
                opts.set_payload(Some(payload)).unwrap();
                opts.set_friction(true);
                opts.set_tcp_wrench(Some(Vector6::new(3.0, -2.0, 5.0, 0.4, 0.1, -0.3)))
                    .unwrap();
                opts.set_gravity(Vector3::new(0.5, -1.0, -9.0)).unwrap();
            } else {
                data = robot.dynamics_data();
            }
            let q = robot.random_configuration(&mut rng);
            let v = random_vec(&mut rng, n, 1.5);
            let tau = random_vec(&mut rng, n, 20.0);
            let qdd_chol = robot
                .forward_dynamics(&q, &v, &tau, &opts, &mut data)
                .unwrap()
                .to_vec();
            let qdd_aba = robot.aba(&q, &v, &tau, &opts, &mut data).unwrap().to_vec();
            for qdd in [&qdd_chol, &qdd_aba] {
                let back = robot.rnea(&q, &v, qdd, &opts, &mut data).unwrap();
                for (a, b) in back.iter().zip(&tau) {
                    assert!(
                        (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                        "{}: rnea(fd(tau)) = {a} != {b}",
                        robot.name()
                    );
                }
            }
        }
    }
}

#[test]
fn payload_and_tcp_wrench_agree_with_the_jacobian() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for robot in robots_under_test() {
        let n = robot.dof();
        let mut plain = robot.dynamics_data();
        let mut plain_opts = rotcal_core::DynamicsOptions::default();
        let mut loaded = robot.dynamics_data();
        let mut loaded_opts = rotcal_core::DynamicsOptions::default();
        let mass = 4.0;
        let i_com = Matrix3::new(0.03, 0.001, 0.0, 0.001, 0.02, 0.0, 0.0, 0.0, 0.025);
        loaded_opts
            .set_payload(Some(Inertia::new(mass, Vector3::zeros(), i_com).unwrap()))
            .unwrap();
        for _ in 0..20 {
            let q = robot.random_configuration(&mut rng);
            let j = robot.jacobian(&q, JacobianFrame::World).unwrap();
            let r = robot.fk(&q).unwrap().rotation.to_rotation_matrix();
            // A payload with its centre of mass at the TCP adds m g at the TCP ...
            let g0 = DVector::from_column_slice(
                robot.gravity_torque(&q, &plain_opts, &mut plain).unwrap(),
            );
            let g1 = DVector::from_column_slice(
                robot.gravity_torque(&q, &loaded_opts, &mut loaded).unwrap(),
            );
            let weight = Vector6::new(0.0, 0.0, -9.81 * mass, 0.0, 0.0, 0.0);
            let expected = -j.transpose() * weight;
            assert!(
                (&g1 - &g0 - &expected).amax() < 1e-10,
                "{}: payload G",
                robot.name()
            );
            // ... and Jᵀ diag(m 1, R I Rᵀ) J to the mass matrix.
            let m0 = robot
                .mass_matrix(&q, &plain_opts, &mut plain)
                .unwrap()
                .clone();
            let m1 = robot
                .mass_matrix(&q, &loaded_opts, &mut loaded)
                .unwrap()
                .clone();
            let mut spatial = nalgebra::Matrix6::zeros();
            spatial
                .fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * mass));
            spatial
                .fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(r.matrix() * i_com * r.matrix().transpose()));
            let dm = j.transpose() * spatial * &j;
            assert!(
                max_abs(&(m1 - m0 - dm)) < 1e-10,
                "{}: payload M",
                robot.name()
            );

            // A TCP wrench w takes -Jᵀ w.
            let w = Vector6::from_column_slice(&random_vec(&mut rng, 6, 10.0));
            let v = random_vec(&mut rng, n, 1.0);
            let a = random_vec(&mut rng, n, 1.0);
            let t0 = DVector::from_column_slice(
                robot.rnea(&q, &v, &a, &plain_opts, &mut plain).unwrap(),
            );
            plain_opts.set_tcp_wrench(Some(w)).unwrap();
            let t1 = DVector::from_column_slice(
                robot.rnea(&q, &v, &a, &plain_opts, &mut plain).unwrap(),
            );
            plain_opts.set_tcp_wrench(None).unwrap();
            let expected = -j.transpose() * w;
            assert!(
                (&t1 - &t0 - &expected).amax() < 1e-10,
                "{}: TCP wrench",
                robot.name()
            );
        }
        loaded_opts.set_payload(None).unwrap();
        let q = robot.neutral();
        let g0 = robot
            .gravity_torque(&q, &plain_opts, &mut plain)
            .unwrap()
            .to_vec();
        assert_eq!(
            robot.gravity_torque(&q, &loaded_opts, &mut loaded).unwrap(),
            &g0[..]
        );
    }
}

#[test]
fn friction_adds_viscous_and_coulomb_torque() {
    let mut table = robots::rotcal6_table();
    for (k, row) in table.rows.iter_mut().enumerate() {
        row.damping = 0.5 + k as f64;
        row.friction = 2.0 - 0.2 * k as f64;
    }
    let robot = table.to_robot().unwrap();
    let mut data = robot.dynamics_data();
    let mut opts = rotcal_core::DynamicsOptions::default();
    let q = robot.neutral();
    let v = [0.3, -0.2, 0.0, 1.0, -1.5, 0.7];
    let a = [0.1; 6];
    let without = robot.rnea(&q, &v, &a, &opts, &mut data).unwrap().to_vec();
    opts.set_friction(true);
    let with = robot.rnea(&q, &v, &a, &opts, &mut data).unwrap().to_vec();
    for (k, j) in robot.joints().iter().enumerate() {
        let sign = if v[k] > 0.0 {
            1.0
        } else if v[k] < 0.0 {
            -1.0
        } else {
            0.0
        };
        let expected = j.damping * v[k] + j.friction * sign;
        assert!((with[k] - without[k] - expected).abs() < 1e-12, "joint {k}");
    }
    // Friction on, no torque: the arm is held by gravity only, friction opposes motion.
    let qdd = robot
        .aba(&q, &v, &without, &opts, &mut data)
        .unwrap()
        .to_vec();
    let qdd_ref = robot
        .forward_dynamics(&q, &v, &without, &opts, &mut data)
        .unwrap();
    for (x, y) in qdd.iter().zip(qdd_ref) {
        assert!((x - y).abs() < 1e-9 * y.abs().max(1.0));
    }
}

/// Potential energy from the kinematics alone: `-Σ mᵢ g · cᵢ` with the centres of mass placed
/// by forward kinematics.
fn potential_energy(robot: &Robot, q: &[f64], gravity: &Vector3<f64>) -> f64 {
    let mut kin = robot.kinematics_data();
    robot.forward_kinematics(q, &mut kin).unwrap();
    robot
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let c = kin.joint_pose(i) * nalgebra::Point3::from(j.inertia.com);
            -j.inertia.mass * gravity.dot(&c.coords)
        })
        .sum()
}

#[test]
fn mechanical_energy_is_half_v_m_v_and_the_potential_of_the_centres_of_mass() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for robot in robots_under_test() {
        let n = robot.dof();
        let mut data = robot.dynamics_data();
        let mut opts = rotcal_core::DynamicsOptions::default();
        for tilted in [false, true] {
            if tilted {
                opts.set_gravity(Vector3::new(1.5, -2.0, -9.3)).unwrap();
            }
            for _ in 0..20 {
                let q = robot.random_configuration(&mut rng);
                let v = random_vec(&mut rng, n, 2.0);
                let e = robot.mechanical_energy(&q, &v, &opts, &mut data).unwrap();
                let m = robot.mass_matrix(&q, &opts, &mut data).unwrap();
                let vv = DVector::from_column_slice(&v);
                let kinetic = 0.5 * vv.dot(&(m * &vv));
                let potential = potential_energy(&robot, &q, &opts.gravity());
                assert!(
                    (e.kinetic - kinetic).abs() <= 1e-10 * kinetic.max(1.0),
                    "{}",
                    robot.name()
                );
                assert!((e.potential - potential).abs() <= 1e-10 * potential.abs().max(1.0));
                assert_eq!(e.total(), e.kinetic + e.potential);
            }
        }
        // A payload adds its own energy: at rest, exactly its mass times its height against g.
        let q = robot.random_configuration(&mut rng);
        let zero = vec![0.0; n];
        let bare = robot
            .mechanical_energy(&q, &zero, &opts, &mut data)
            .unwrap();
        let mut loaded = opts.clone();
        let part = Inertia::new(
            2.0,
            Vector3::new(0.0, 0.0, 0.05),
            Matrix3::identity() * 1e-3,
        );
        loaded.set_payload(Some(part.unwrap())).unwrap();
        let with = robot
            .mechanical_energy(&q, &zero, &loaded, &mut data)
            .unwrap();
        let tcp = robot.fk(&q).unwrap() * nalgebra::Point3::new(0.0, 0.0, 0.05);
        let expected = -2.0 * opts.gravity().dot(&tcp.coords);
        assert!((with.potential - bare.potential - expected).abs() < 1e-10);
        assert_eq!(with.kinetic, 0.0);
        assert!(robot
            .mechanical_energy(&q, &zero[..n - 1], &opts, &mut data)
            .is_err());
    }
}

#[test]
fn free_motion_conserves_energy_with_rk4_at_1khz() {
    let robot = robots::rotcal6();
    let n = robot.dof();
    let mut data = robot.dynamics_data();
    let opts = rotcal_core::DynamicsOptions::default();
    let gravity = opts.gravity();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut q = robot.random_configuration(&mut rng);
    let mut v = random_vec(&mut rng, n, 1.0);
    let tau = vec![0.0; n];
    let energy = |q: &[f64], v: &[f64], data: &mut rotcal_core::DynamicsData| {
        let m = robot.mass_matrix(q, &opts, data).unwrap();
        let vv = DVector::from_column_slice(v);
        let kinetic = 0.5 * vv.dot(&(m * &vv));
        (kinetic, kinetic + potential_energy(&robot, q, &gravity))
    };
    let (k0, e0) = energy(&q, &v, &mut data);
    let mut stepper = Stepper::new(Integrator::Rk4, n, 1e-3).unwrap();
    let (mut worst, mut k_max) = (0.0f64, k0);
    for _ in 0..1000 {
        stepper
            .step(&mut q, &mut v, |q, v, out| {
                out.copy_from_slice(robot.aba(q, v, &tau, &opts, &mut data)?);
                Ok(())
            })
            .unwrap();
        let (k, e) = energy(&q, &v, &mut data);
        worst = worst.max((e - e0).abs());
        k_max = k_max.max(k);
    }
    // Relative to the total energy (potential datum at the world origin) and, stricter, to
    // the largest kinetic energy reached.
    assert!(
        k_max > 1.0,
        "the arm should actually move (max kinetic energy {k_max})"
    );
    eprintln!("energy drift {worst:.3e} J, E0 = {e0:.3} J, max kinetic {k_max:.3} J");
    assert!(worst <= 1e-6 * e0.abs(), "drift {worst:e} J vs E0 {e0} J");
    assert!(
        worst <= 1e-6 * k_max,
        "drift {worst:e} J vs max kinetic {k_max} J"
    );
}

#[test]
fn bad_input_gives_clear_errors() {
    let robot = robots::rotcal6();
    let mut data = robot.dynamics_data();
    let mut opts = rotcal_core::DynamicsOptions::default();
    let q = robot.neutral();
    let z = vec![0.0; 6];
    let mut nan_v = z.clone();
    nan_v[3] = f64::NAN;
    assert!(matches!(
        robot.rnea(&q, &nan_v, &z, &opts, &mut data),
        Err(CoreError::NonFinite { index: 3, .. })
    ));
    assert!(matches!(
        robot.aba(&q, &z, &z[..5], &opts, &mut data),
        Err(CoreError::WrongLength {
            expected: 6,
            got: 5,
            ..
        })
    ));
    assert!(robot
        .forward_dynamics(&q[..4], &z, &z, &opts, &mut data)
        .is_err());
    assert!(robot.coriolis_matrix(&q, &nan_v, &opts, &mut data).is_err());
    assert!(opts.set_gravity(Vector3::new(0.0, f64::NAN, 0.0)).is_err());
    assert!(opts
        .set_payload(Some(Inertia {
            mass: -1.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::identity(),
        }))
        .is_err());
    assert!(opts
        .set_tcp_wrench(Some(Vector6::new(0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0)))
        .is_err());
    // Data made for another robot.
    let mut table = robots::rotcal6_table();
    table.rows.pop();
    let five = table.to_robot().unwrap();
    let mut other = five.dynamics_data();
    let other_opts = rotcal_core::DynamicsOptions::default();
    assert!(robot.mass_matrix(&q, &other_opts, &mut other).is_err());

    // A last link without mass or inertia: M is singular, both forward paths say so.
    let mut table = robots::rotcal6_table();
    table.rows.last_mut().unwrap().inertia = None;
    let massless = table.to_robot().unwrap();
    let mut data = massless.dynamics_data();
    let opts = rotcal_core::DynamicsOptions::default();
    for result in [
        massless
            .forward_dynamics(&q, &z, &z, &opts, &mut data)
            .map(|_| ()),
        massless.aba(&q, &z, &z, &opts, &mut data).map(|_| ()),
    ] {
        match result {
            Err(CoreError::InvalidModel(msg)) => assert!(msg.contains("joint_6"), "{msg}"),
            other => panic!("expected a singular-model error, got {other:?}"),
        }
    }
}
