//! The batch functions of `rotcal_core::batch` against the single-sample functions, bit for
//! bit, on one thread and on several (chunk boundaries crossed); bad batch input; data made
//! for another model.

mod common;

use nalgebra::{Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::batch::{ForwardMethod, BATCH_CHUNK};
use rotcal_core::{robots, CoreError, DynamicsOptions, Inertia, JacobianFrame, Robot};

fn robots_under_test() -> Vec<Robot> {
    let mut list = vec![robots::rotcal6()];
    for name in ["ur5", "panda"] {
        match common::reference_robot(name) {
            Some((robot, _)) => list.push(robot),
            None => eprintln!("{name}: shared reference data absent, tested on rotcal6 only"),
        }
    }
    list
}

fn random_rows(rng: &mut ChaCha8Rng, len: usize, scale: f64) -> Vec<f64> {
    (0..len)
        .map(|_| scale * (2.0 * rng.random::<f64>() - 1.0))
        .collect()
}

/// Every setting on: payload, friction, a TCP wrench, tilted gravity.
fn loaded() -> DynamicsOptions {
    let mut o = DynamicsOptions::default();
    let payload = Inertia::from_components(
        1.2,
        Vector3::new(0.01, -0.02, 0.06),
        [0.004, 0.005, 0.003, 0.0002, 0.0, -0.0001],
    )
    .unwrap();
    o.set_payload(Some(payload)).unwrap();
    o.set_friction(true);
    o.set_tcp_wrench(Some(Vector6::new(3.0, -2.0, 5.0, 0.4, 0.1, -0.3)))
        .unwrap();
    o.set_gravity(Vector3::new(0.5, -1.0, -9.0)).unwrap();
    o
}

/// Payload, friction and tilted gravity without a TCP wrench.
fn loaded_without_wrench() -> DynamicsOptions {
    let mut o = loaded();
    o.set_tcp_wrench(None).unwrap();
    o
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Every batch function's output at one setting, on the current rayon pool.
fn batch_outputs(
    robot: &Robot,
    o: &DynamicsOptions,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Vec<Vec<f64>> {
    let (rows, n) = (q.len() / robot.dof(), robot.dof());
    let mut outs = Vec::new();
    let mut out = vec![0.0; rows * n];
    robot.rnea_batch(q, v, a, o, &mut out).unwrap();
    outs.push(out.clone());
    robot.gravity_batch(q, o, &mut out).unwrap();
    outs.push(out.clone());
    for method in [ForwardMethod::Cholesky, ForwardMethod::Aba] {
        robot
            .forward_dynamics_batch(q, v, a, method, o, &mut out)
            .unwrap();
        outs.push(out.clone());
    }
    let mut m = vec![0.0; rows * n * n];
    robot.mass_matrix_batch(q, o, &mut m).unwrap();
    outs.push(m);
    let mut j = vec![0.0; rows * 6 * n];
    for reference in [JacobianFrame::World, JacobianFrame::Local] {
        robot.jacobian_batch(q, reference, &mut j).unwrap();
        outs.push(j.clone());
        let frame = robot.frames().len() / 2;
        robot
            .frame_jacobian_batch(q, frame, reference, &mut j)
            .unwrap();
        outs.push(j.clone());
    }
    let mut poses = vec![0.0; rows * 16];
    robot.fk_batch_homogeneous_into(q, &mut poses).unwrap();
    outs.push(poses);
    outs
}

/// The same outputs from the single-sample functions, one sample at a time.
fn single_outputs(
    robot: &Robot,
    o: &DynamicsOptions,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Vec<Vec<f64>> {
    let n = robot.dof();
    let mut data = robot.dynamics_data();
    let mut outs = vec![Vec::new(); 11];
    let frame = robot.frames().len() / 2;
    for ((q, v), a) in q.chunks(n).zip(v.chunks(n)).zip(a.chunks(n)) {
        outs[0].extend_from_slice(robot.rnea(q, v, a, o, &mut data).unwrap());
        outs[1].extend_from_slice(robot.gravity_torque(q, o, &mut data).unwrap());
        outs[2].extend_from_slice(robot.forward_dynamics(q, v, a, o, &mut data).unwrap());
        outs[3].extend_from_slice(robot.aba(q, v, a, o, &mut data).unwrap());
        let m = robot.mass_matrix(q, o, &mut data).unwrap();
        outs[4].extend((0..n * n).map(|k| m[(k / n, k % n)]));
        for (k, reference) in [JacobianFrame::World, JacobianFrame::Local]
            .into_iter()
            .enumerate()
        {
            let j = robot.jacobian(q, reference).unwrap();
            outs[5 + 2 * k].extend((0..6 * n).map(|e| j[(e / n, e % n)]));
            let j = robot.frame_jacobian(q, frame, reference).unwrap();
            outs[6 + 2 * k].extend((0..6 * n).map(|e| j[(e / n, e % n)]));
        }
        let t = robot.fk_matrix(q).unwrap().to_homogeneous();
        outs[9].extend((0..16).map(|e| t[(e / 4, e % 4)]));
    }
    outs.truncate(10);
    outs
}

#[test]
fn batches_equal_single_samples_bit_for_bit_on_any_thread_count() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let names = [
        "rnea",
        "gravity",
        "fd cholesky",
        "fd aba",
        "mass matrix",
        "jacobian world",
        "frame jacobian world",
        "jacobian local",
        "frame jacobian local",
        "fk",
    ];
    for robot in robots_under_test() {
        let n = robot.dof();
        // Several chunks and a partial last one.
        let rows = 4 * BATCH_CHUNK + 7;
        let q: Vec<f64> = (0..rows)
            .flat_map(|_| robot.random_configuration(&mut rng))
            .collect();
        let v = random_rows(&mut rng, rows * n, 1.5);
        let a = random_rows(&mut rng, rows * n, 3.0);
        for o in [
            DynamicsOptions::default(),
            loaded(),
            loaded_without_wrench(),
        ] {
            let single = single_outputs(&robot, &o, &q, &v, &a);
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let batch = pool.install(|| batch_outputs(&robot, &o, &q, &v, &a));
                for ((b, s), name) in batch.iter().zip(&single).zip(names) {
                    assert!(
                        same_bits(b, s),
                        "{}: {name} batch differs from single samples on {threads} threads",
                        robot.name()
                    );
                }
            }
        }
    }
}

/// Batches shorter than a group of four, and one group plus a few rows (the last rows run as
/// a group with the last one repeated), on robots used one after the other on this thread (the
/// four-sample buffers it keeps must not carry over between models).
#[test]
fn short_batches_equal_single_samples_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let names = ["rnea", "gravity", "fd cholesky", "fd aba", "mass matrix"];
    for rows in [1, 2, 3, 5, 7] {
        for robot in robots_under_test() {
            let n = robot.dof();
            let q: Vec<f64> = (0..rows)
                .flat_map(|_| robot.random_configuration(&mut rng))
                .collect();
            let v = random_rows(&mut rng, rows * n, 1.5);
            let a = random_rows(&mut rng, rows * n, 3.0);
            for o in [DynamicsOptions::default(), loaded()] {
                let single = single_outputs(&robot, &o, &q, &v, &a);
                let batch = batch_outputs(&robot, &o, &q, &v, &a);
                for ((b, s), name) in batch.iter().zip(&single).zip(names) {
                    assert!(same_bits(b, s), "{}: {name}, {rows} rows", robot.name());
                }
            }
        }
    }
}

#[test]
fn bad_batch_input_names_the_problem() {
    let robot = robots::rotcal6();
    let o = DynamicsOptions::default();
    let rows = 10;
    let q = vec![0.1; rows * 6];
    let mut out = vec![0.0; rows * 6];
    // Not whole rows.
    let err = robot
        .rnea_batch(&q[..59], &q, &q, &o, &mut out)
        .unwrap_err();
    assert!(err.to_string().contains("whole number of rows"), "{err}");
    // A velocity batch of other length.
    assert!(matches!(
        robot.rnea_batch(&q, &q[..54], &q, &o, &mut out),
        Err(CoreError::WrongLength {
            expected: 60,
            got: 54,
            ..
        })
    ));
    // NaN at sample 7, joint 2.
    let mut nan = q.clone();
    nan[7 * 6 + 2] = f64::NAN;
    let err = robot.forward_dynamics_batch(&q, &nan, &q, ForwardMethod::Aba, &o, &mut out);
    let msg = err.unwrap_err().to_string();
    assert!(msg.contains("sample 7, column 2"), "{msg}");
    // Large batches are scanned in blocks, on the pool: the first bad value is still the one
    // named, on any thread count (an infinity at sample 1500, a NaN after it in another block).
    let big = 2000;
    let mut v = vec![0.1; big * 6];
    v[1500 * 6 + 3] = f64::INFINITY;
    v[1900 * 6] = f64::NAN;
    let (q_big, mut big_out) = (vec![0.1; big * 6], vec![0.0; big * 6]);
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let err = pool.install(|| robot.rnea_batch(&q_big, &v, &q_big, &o, &mut big_out));
        let msg = err.unwrap_err().to_string();
        assert!(
            msg.contains("sample 1500, column 3"),
            "{threads} threads: {msg}"
        );
    }
    // Output of the wrong size.
    let mut small = vec![0.0; rows * 6 - 1];
    assert!(matches!(
        robot.gravity_batch(&q, &o, &mut small),
        Err(CoreError::WrongLength {
            what: "batch output",
            ..
        })
    ));
    let mut m = vec![0.0; rows * 6 * 6 - 6];
    assert!(robot.mass_matrix_batch(&q, &o, &mut m).is_err());
    let mut j = vec![0.0; rows * 36];
    let frames = robot.frames().len();
    let err = robot.frame_jacobian_batch(&q, frames, JacobianFrame::World, &mut j);
    assert!(err.unwrap_err().to_string().contains("out of range"));

    // A massless last link: the first sample fails, and the error says which.
    let mut table = robots::rotcal6_table();
    table.rows.last_mut().unwrap().inertia = None;
    let massless = table.to_robot().unwrap();
    match massless.forward_dynamics_batch(&q, &q, &q, ForwardMethod::Cholesky, &o, &mut out) {
        Err(CoreError::BatchSample { index: 0, source }) => {
            assert!(matches!(*source, CoreError::InvalidModel(_)), "{source}")
        }
        other => panic!("expected a failed sample, got {other:?}"),
    }
}

/// The sample a batch names is the first failing one, whether it falls in a group of four
/// samples computed together (and in which lane) or in the last rows.
#[test]
fn the_failing_sample_is_named_in_and_after_the_groups() {
    let robot = robots::rotcal6();
    let o = DynamicsOptions::default();
    let rows = 10; // two groups of four, then two rows alone
    let q = vec![0.1; rows * 6];
    let mut out = vec![0.0; rows * 6];
    for (bad, second) in [(6, Some(9)), (9, None), (1, Some(4))] {
        let mut v = vec![0.2; rows * 6];
        for sample in std::iter::once(bad).chain(second) {
            v[sample * 6 + 2] = 1e200; // products overflow
        }
        match robot.rnea_batch(&q, &v, &q, &o, &mut out) {
            Err(CoreError::BatchSample { index, .. }) => assert_eq!(index, bad),
            other => panic!("expected sample {bad} to fail, got {other:?}"),
        }
        for method in [ForwardMethod::Aba, ForwardMethod::Cholesky] {
            match robot.forward_dynamics_batch(&q, &v, &q, method, &o, &mut out) {
                Err(CoreError::BatchSample { index, .. }) => assert_eq!(index, bad),
                other => panic!("expected sample {bad} to fail ({method:?}), got {other:?}"),
            }
        }
    }
}

#[test]
fn data_is_checked_against_the_model_it_was_made_for() {
    let robot = robots::rotcal6();
    let o = DynamicsOptions::default();
    // Same joint count, different masses and tool: the data is refused.
    let mut table = robots::rotcal6_table();
    let heavier = table.rows[2].inertia.as_mut().unwrap();
    heavier.mass *= 2.0;
    let other = table.to_robot().unwrap();
    assert_eq!(other.dof(), robot.dof());
    let q = robot.neutral();
    let mut theirs = other.dynamics_data();
    let err = robot.mass_matrix(&q, &o, &mut theirs).unwrap_err();
    assert!(err.to_string().contains("made for another robot"), "{err}");
    let tooled = robot
        .with_tool(nalgebra::Isometry3::translation(0.0, 0.0, 0.1))
        .unwrap();
    assert!(tooled
        .gravity_torque(&q, &o, &mut robot.dynamics_data())
        .is_err());
    // A clone is the same model.
    let twin = robot.clone();
    assert!(twin
        .gravity_torque(&q, &o, &mut robot.dynamics_data())
        .is_ok());
}
