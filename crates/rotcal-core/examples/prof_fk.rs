use rand::SeedableRng;
use std::hint::black_box;
fn main() {
    let robot = rotcal_core::robots::rotcal6();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let qs: Vec<Vec<f64>> = (0..64)
        .map(|_| robot.random_configuration(&mut rng))
        .collect();
    let what = std::env::args().nth(1).unwrap_or("fk".into());
    let mut data = robot.kinematics_data();
    let mut jac = nalgebra::Matrix6xX::zeros(6);
    let mut dd = robot.dynamics_data();
    if what == "sim" {
        use rotcal_core::simulation::*;
        let times: Vec<f64> = (0..11).map(f64::from).collect();
        let positions: Vec<f64> = (0..66).map(|k| 0.3 * (0.7 * f64::from(k)).sin()).collect();
        let reference = JointTrajectory::from_samples(&times, &positions, 6).unwrap();
        let limits: Vec<f64> = robot.joints().iter().map(|j| j.limits.effort).collect();
        let mut ctc = rotcal_core::control::ComputedTorque::new(
            robot.clone(),
            vec![400.0; 6],
            vec![40.0; 6],
            limits,
        )
        .unwrap();
        let options = SimulationOptions::default();
        let reps = if std::env::args().nth(2).is_some() {
            5
        } else {
            1
        };
        let mut best = f64::INFINITY;
        for _ in 0..reps {
            let t0 = std::time::Instant::now();
            let run = simulate(&robot, &mut dd, &mut ctc, &reference, &options).unwrap();
            black_box(run.samples());
            best = best.min(t0.elapsed().as_secs_f64());
        }
        println!("sim: {:.2} ms", best * 1e3);
        return;
    }
    let timed = std::env::args().nth(2).is_some();
    let flat: Vec<f64> = qs.concat();
    let rots: Vec<nalgebra::Rotation3<f64>> = qs
        .iter()
        .map(|q| robot.fk(q).unwrap().rotation.to_rotation_matrix())
        .collect();
    let mut out16 = vec![0.0; 16];
    let mut out_all = vec![0.0; 16 * 64];
    let n = if timed { 2000 } else { 100_000 };
    let mut best = f64::INFINITY;
    for _rep in 0..(if timed { 400 } else { 1 }) {
        let t0 = std::time::Instant::now();
        for k in 0..n {
            let q = &qs[k % 64];
            match what.as_str() {
                "fk" => {
                    black_box(robot.fk(black_box(q)).unwrap());
                }
                "jac" => {
                    robot
                        .jacobian_into(
                            black_box(q),
                            rotcal_core::JacobianFrame::World,
                            &mut data,
                            &mut jac,
                        )
                        .unwrap();
                    black_box(jac[(0, 0)]);
                }
                "rnea" => {
                    black_box(robot.rnea(black_box(q), q, q, &mut dd).unwrap());
                }
                "aba" => {
                    black_box(robot.aba(black_box(q), q, q, &mut dd).unwrap());
                }
                "hom" => {
                    let k2 = k % 64;
                    robot
                        .fk_batch_homogeneous_into(black_box(&flat[k2 * 6..k2 * 6 + 6]), &mut out16)
                        .unwrap();
                    black_box(out16[0]);
                }
                "batch" => {
                    if k % 64 == 0 {
                        robot
                            .fk_batch_homogeneous_into(black_box(&flat), &mut out_all)
                            .unwrap();
                        black_box(out_all[0]);
                    }
                }
                "sc" => {
                    let q = black_box(q);
                    let mut acc = 0.0;
                    for j in 0..6 {
                        let (a, b) = rotcal_core::math::sin_cos(q[j]);
                        acc += a * b;
                    }
                    black_box(acc);
                }
                "sc2" => {
                    let q = black_box(q);
                    let mut acc = 0.0;
                    for j in 0..3 {
                        let (a, b) = {
                            let (a, b) = (
                                rotcal_core::math::sin_cos(q[2 * j]),
                                rotcal_core::math::sin_cos(q[2 * j + 1]),
                            );
                            ([a.0, b.0], [a.1, b.1])
                        };
                        acc += a[0] * b[0] + a[1] * b[1];
                    }
                    black_box(acc);
                }
                "std" => {
                    let q = black_box(q);
                    let mut acc = 0.0;
                    for j in 0..6 {
                        let (a, b) = q[j].sin_cos();
                        acc += a * b;
                    }
                    black_box(acc);
                }
                "quat" => {
                    black_box(rotcal_core::math::quaternion_from_rotation(black_box(
                        &rots[k % 64],
                    )));
                }
                _ => {}
            }
        }
        best = best.min(t0.elapsed().as_secs_f64() / n as f64);
    }
    if timed {
        println!("{what}: {:.1} ns", best * 1e9);
    }
}
