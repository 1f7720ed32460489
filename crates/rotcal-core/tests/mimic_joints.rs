//! Mimic joints that follow their leader: a generated palletizer (a parallelogram keeps the
//! flange level through two mimic joints on the chain, a gripper's second finger mimics the
//! first off the chain) and a chain with a mimic of a mimic. Every algorithm in reduced
//! coordinates is checked against the same URDF loaded with independent mimic joints, at the
//! expanded configuration (`q_full = G q + c`, `J G`, `Gᵀ τ`, `Gᵀ M G`); bad mimic
//! declarations are errors naming the joints.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{ClosedFormIk, NumericIkOptions};
use rotcal_core::model::urdf::{load_urdf_str, MimicPolicy, UrdfOptions};
use rotcal_core::{DynamicsOptions, JacobianFrame, Robot};

fn inertial(mass: f64, com: &str) -> String {
    format!(
        r#"<inertial><origin xyz="{com}" rpy="0.1 -0.2 0.3"/><mass value="{mass}"/>
        <inertia ixx="{a}" iyy="{b}" izz="{c}" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial>"#,
        a = 0.05 * mass,
        b = 0.06 * mass,
        c = 0.04 * mass
    )
}

fn link(name: &str, mass: f64, com: &str) -> String {
    format!(r#"<link name="{name}">{}</link>"#, inertial(mass, com))
}

/// One joint: name, type, parent, child, origin, axis, position limits, extra XML (a mimic).
type Row<'a> = (
    &'a str,
    &'a str,
    &'a str,
    &'a str,
    &'a str,
    &'a str,
    (f64, f64),
    &'a str,
);

fn joint((name, kind, parent, child, xyz, axis, limits, mimic): Row<'_>) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
        <origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>
        <limit lower="{}" upper="{}" effort="100" velocity="3"/>{mimic}
        <dynamics damping="0.3" friction="0.1"/></joint>"#,
        limits.0, limits.1
    )
}

/// A palletizer: yaw j1, shoulder j2, elbow j3, then j4 = -q3 and j5 = -q2 (mimic joints on
/// the chain) keep the flange level, j6 turns it; a gripper on the flange has finger_r
/// mimicking finger_l. j5's own limits are narrower than what j2 allows.
fn palletizer() -> String {
    let mut s =
        String::from(r#"<?xml version="1.0"?><robot name="palletizer"><link name="base"/>"#);
    for (name, mass, com) in [
        ("turret", 8.0, "0 0 0.1"),
        ("upper", 6.0, "0.2 0 0.05"),
        ("fore", 4.0, "0.3 0 0"),
        ("wrist_a", 1.0, "0.02 0 -0.03"),
        ("wrist_b", 0.8, "0 0.01 -0.05"),
        ("flange", 0.5, "0 0 -0.02"),
        ("finger_l", 0.1, "0 0.01 -0.03"),
        ("finger_r", 0.1, "0 -0.01 -0.03"),
    ] {
        s += &link(name, mass, com);
    }
    s += r#"<link name="tool0"/>"#;
    let m = |leader: &str, mult: f64, off: f64| {
        format!(r#"<mimic joint="{leader}" multiplier="{mult}" offset="{off}"/>"#)
    };
    let off = "";
    let j4 = m("j3", -1.0, 0.0);
    let j5 = m("j2", -1.0, 0.0);
    let finger = m("finger_l", -1.0, 0.0);
    #[rustfmt::skip]
    let joints: [Row<'_>; 8] = [
        ("j1", "revolute", "base", "turret", "0 0 0.4", "0 0 1", (-3.0, 3.0), off),
        ("j2", "revolute", "turret", "upper", "0.1 0 0.3", "0 1 0", (-1.5, 1.5), off),
        ("j3", "revolute", "upper", "fore", "0 0 0.9", "0 1 0", (-2.0, 2.0), off),
        ("j4", "revolute", "fore", "wrist_a", "1.0 0 0", "0 1 0", (-2.5, 2.5), &j4),
        ("j5", "revolute", "wrist_a", "wrist_b", "0.1 0 0", "0 1 0", (-1.0, 1.2), &j5),
        ("j6", "revolute", "wrist_b", "flange", "0 0 -0.2", "0 0 1", (-3.0, 3.0), off),
        ("finger_l", "prismatic", "flange", "finger_l", "0 0.02 -0.05", "0 1 0", (0.0, 0.04), off),
        ("finger_r", "prismatic", "flange", "finger_r", "0 -0.02 -0.05", "0 1 0", (-0.04, 0.0), &finger),
    ];
    for (k, row) in joints.into_iter().enumerate() {
        s += &joint(row);
        if k == 5 {
            s += r#"<joint name="tool0_fixed" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0 0 -0.05"/></joint>"#;
        }
    }
    s += "</robot>";
    s
}

/// A 4R chain with j3 = 0.5 q2 + 0.2 and j4 = -2 q3 + 0.1 (a mimic of a mimic).
fn mimic_of_mimic() -> String {
    let mut s = String::from(r#"<?xml version="1.0"?><robot name="mm"><link name="base"/>"#);
    for (name, mass, com) in [
        ("a", 3.0, "0 0 0.1"),
        ("b", 2.0, "0.2 0 0"),
        ("c", 1.5, "0.1 0.05 0"),
        ("d", 1.0, "0 0 0.05"),
    ] {
        s += &link(name, mass, com);
    }
    let (j3, j4) = (
        r#"<mimic joint="j2" multiplier="0.5" offset="0.2"/>"#,
        r#"<mimic joint="j3" multiplier="-2" offset="0.1"/>"#,
    );
    #[rustfmt::skip]
    let joints: [Row<'_>; 4] = [
        ("j1", "revolute", "base", "a", "0 0 0.3", "0 0 1", (-3.0, 3.0), ""),
        ("j2", "revolute", "a", "b", "0 0.1 0.2", "0 1 0", (-2.0, 2.0), ""),
        ("j3", "revolute", "b", "c", "0.4 0 0", "1 0 1", (-3.0, 3.0), j3),
        ("j4", "revolute", "c", "d", "0.3 0 0.1", "0 1 0", (-3.0, 3.0), j4),
    ];
    for row in joints {
        s += &joint(row);
    }
    s += "</robot>";
    s
}

fn load(text: &str, mimic: MimicPolicy) -> rotcal_core::Result<Robot> {
    let options = UrdfOptions {
        mimic,
        tip: text.contains("tool0").then(|| "tool0".to_string()),
        ..UrdfOptions::default()
    };
    Ok(load_urdf_str(text, "generated.urdf", None, &options)?.robot)
}

/// The robot with mimic joints following and the same file with them independent.
fn pair(text: &str) -> (Robot, Robot) {
    (
        load(text, MimicPolicy::Follow).unwrap(),
        load(text, MimicPolicy::Independent).unwrap(),
    )
}

/// Joint positions (`rates = false`) or rates of coordinates `x`, through the coupling.
fn expand_with(r: &Robot, x: &[f64], rates: bool) -> Vec<f64> {
    let c = r.coupling().unwrap();
    let mut out = vec![0.0; r.joints().len()];
    if rates {
        c.expand_rates(x, &mut out);
    } else {
        c.expand_positions(x, &mut out);
    }
    out
}

fn expand(r: &Robot, q: &[f64]) -> Vec<f64> {
    expand_with(r, q, false)
}

fn expand_rates(r: &Robot, v: &[f64]) -> Vec<f64> {
    expand_with(r, v, true)
}

fn g_matrix(r: &Robot) -> DMatrix<f64> {
    r.coupling().unwrap().matrix()
}

fn random(r: &Robot, rng: &mut ChaCha8Rng, scale: f64) -> Vec<f64> {
    (0..r.dof())
        .map(|_| rng.random_range(-scale..scale))
        .collect()
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}[{k}]: {x} vs {y}"
        );
    }
}

fn pose_close(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64, what: &str) {
    let (dp, dr) = rotcal_core::math::pose_distance(a, b);
    assert!(dp < tol && dr < tol, "{what}: {dp:e} m, {dr:e} rad");
}

#[test]
fn the_palletizer_has_reduced_coordinates_and_a_level_flange() {
    let (r, ind) = pair(&palletizer());
    assert_eq!(ind.dof(), 8);
    assert_eq!(r.dof(), 5, "{:?}", r.joint_names());
    assert_eq!(r.joint_names(), ["j1", "j2", "j3", "j6", "finger_l"]);
    assert_eq!(r.chain_coordinates(), [0, 1, 2, 3]);
    assert!(r
        .joint_index("j5")
        .unwrap_err()
        .to_string()
        .contains("mimic joint of 'j2'"));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..50 {
        let q = r.random_configuration(&mut rng);
        let tcp = r.fk(&q).unwrap();
        // The parallelogram keeps the flange's axis vertical whatever j2 and j3 do.
        let z = tcp.rotation * Vector3::z();
        assert!((z - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-12, "{z}");
        let full = expand(&r, &q);
        pose_close(&tcp, &ind.fk(&full).unwrap(), 1e-13, "TCP");
        let (ours, theirs) = (r.link_poses(&q).unwrap(), ind.link_poses(&full).unwrap());
        for (f, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            pose_close(a, b, 1e-13, &r.frames()[f].name);
            pose_close(a, &r.fk_frame(&q, f).unwrap(), 1e-13, "fk_frame");
        }
        // The finger pair moves symmetrically.
        let (l, rr) = (
            r.frame_index("finger_l").unwrap(),
            r.frame_index("finger_r").unwrap(),
        );
        let (pl, pr) = (ours[l].translation.vector, ours[rr].translation.vector);
        let flange = ours[r.frame_index("flange").unwrap()];
        let (ll, lr) = (
            flange.inverse_transform_vector(&(pl - flange.translation.vector)),
            flange.inverse_transform_vector(&(pr - flange.translation.vector)),
        );
        assert!((ll.y + lr.y).abs() < 1e-12 && (ll.x - lr.x).abs() < 1e-12);
    }
}

#[test]
fn jacobians_sum_mimic_columns_onto_the_leader() {
    for text in [palletizer(), mimic_of_mimic()] {
        let (r, ind) = pair(&text);
        let g = g_matrix(&r);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..10 {
            let q = random(&r, &mut rng, 1.0);
            let full = expand(&r, &q);
            for frame in [JacobianFrame::World, JacobianFrame::Local] {
                let j = r.jacobian(&q, frame).unwrap();
                let reference = ind.jacobian(&full, frame).unwrap() * &g;
                assert!((&j - &reference).amax() < 1e-13, "{}", r.name());
                for f in 0..r.frames().len() {
                    let jf = r.frame_jacobian(&q, f, frame).unwrap();
                    let rf = ind.frame_jacobian(&full, f, frame).unwrap() * &g;
                    assert!((&jf - &rf).amax() < 1e-13);
                }
            }
            // Finite differences of the TCP position in the coordinates.
            let j = r.jacobian(&q, JacobianFrame::World).unwrap();
            for k in 0..r.dof() {
                let h = 1e-6;
                let (mut a, mut b) = (q.clone(), q.clone());
                a[k] += h;
                b[k] -= h;
                let d = (r.fk(&a).unwrap().translation.vector
                    - r.fk(&b).unwrap().translation.vector)
                    / (2.0 * h);
                assert!((d - j.fixed_view::<3, 1>(0, k)).norm() < 1e-8, "column {k}");
            }
        }
    }
}

#[test]
fn dynamics_are_the_tree_dynamics_reduced() {
    let mut options = DynamicsOptions::default();
    options.set_friction(true);
    let plain = DynamicsOptions::default();
    for text in [palletizer(), mimic_of_mimic()] {
        let (r, ind) = pair(&text);
        let g = g_matrix(&r);
        let (mut d, mut di) = (r.dynamics_data(), ind.dynamics_data());
        assert!(ind.dynamics_data().is_for(&ind) && !d.is_for(&ind));
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..10 {
            let (q, v, a) = (
                random(&r, &mut rng, 1.0),
                random(&r, &mut rng, 2.0),
                random(&r, &mut rng, 3.0),
            );
            let (qf, vf, af) = (expand(&r, &q), expand_rates(&r, &v), expand_rates(&r, &a));
            let reduce = |t: &[f64]| {
                (g.transpose() * DVector::from_column_slice(t))
                    .as_slice()
                    .to_vec()
            };
            let tau = r.rnea(&q, &v, &a, &options, &mut d).unwrap().to_vec();
            assert_close(
                &tau,
                &reduce(ind.rnea(&qf, &vf, &af, &options, &mut di).unwrap()),
                1e-12,
                "rnea",
            );
            let grav = r.gravity_torque(&q, &plain, &mut d).unwrap().to_vec();
            assert_close(
                &grav,
                &reduce(ind.gravity_torque(&qf, &plain, &mut di).unwrap()),
                1e-12,
                "gravity",
            );
            let nle = r
                .nonlinear_effects(&q, &v, &plain, &mut d)
                .unwrap()
                .to_vec();
            let m = r.mass_matrix(&q, &plain, &mut d).unwrap().clone();
            let mi = ind.mass_matrix(&qf, &plain, &mut di).unwrap().clone();
            assert!((&m - g.transpose() * &mi * &g).amax() < 1e-12);
            let c = r.coriolis_matrix(&q, &v, &plain, &mut d).unwrap().clone();
            let cv = &c * DVector::from_column_slice(&v);
            for k in 0..r.dof() {
                assert!((cv[k] - (nle[k] - grav[k])).abs() < 1e-10, "C v");
            }
            // Forward dynamics inverts RNEA, with friction.
            let qdd = r
                .forward_dynamics(&q, &v, &tau, &options, &mut d)
                .unwrap()
                .to_vec();
            assert_close(&qdd, &a, 1e-9, "forward dynamics");
            let e = r.mechanical_energy(&q, &v, &plain, &mut d).unwrap();
            let ei = ind.mechanical_energy(&qf, &vf, &plain, &mut di).unwrap();
            let vv = DVector::from_column_slice(&v);
            assert!((e.kinetic - 0.5 * vv.dot(&(&m * &vv))).abs() < 1e-10);
            assert!(
                (e.kinetic - ei.kinetic).abs() < 1e-10
                    && (e.potential - ei.potential).abs() < 1e-10
            );
            let err = r.aba(&q, &v, &tau, &plain, &mut d).unwrap_err().to_string();
            assert!(
                err.contains("mimic") && err.contains("forward_dynamics"),
                "{err}"
            );
        }
    }
}

/// The options of a loaded cell: payload, friction, a TCP wrench and tilted gravity.
fn loaded_options() -> DynamicsOptions {
    let mut o = DynamicsOptions::default();
    let payload = rotcal_core::Inertia::from_components(
        0.8,
        nalgebra::Vector3::new(0.01, 0.0, 0.05),
        [0.003, 0.002, 0.004, 0.0, 0.0001, 0.0],
    )
    .unwrap();
    o.set_payload(Some(payload)).unwrap();
    o.set_friction(true);
    o.set_tcp_wrench(Some(nalgebra::Vector6::new(2.0, -1.0, 4.0, 0.3, 0.1, -0.2)))
        .unwrap();
    o.set_gravity(nalgebra::Vector3::new(0.4, -0.8, -9.6))
        .unwrap();
    o
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn batches_match_single_calls() {
    let (r, _) = pair(&palletizer());
    let n = r.dof();
    let rows = 70; // more than one chunk of the batch kernels, and a partial group of four
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let q: Vec<f64> = (0..rows).flat_map(|_| random(&r, &mut rng, 1.0)).collect();
    let v: Vec<f64> = (0..rows * n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let a: Vec<f64> = (0..rows * n).map(|_| rng.random_range(-1.0..1.0)).collect();
    for o in [DynamicsOptions::default(), loaded_options()] {
        let mut d = r.dynamics_data();
        let (mut tau, mut grav, mut mass, mut qdd, mut jac) = (
            vec![0.0; rows * n],
            vec![0.0; rows * n],
            vec![0.0; rows * n * n],
            vec![0.0; rows * n],
            vec![0.0; rows * 6 * n],
        );
        r.rnea_batch(&q, &v, &a, &o, &mut tau).unwrap();
        r.gravity_batch(&q, &o, &mut grav).unwrap();
        r.mass_matrix_batch(&q, &o, &mut mass).unwrap();
        let cholesky = rotcal_core::batch::ForwardMethod::Cholesky;
        r.forward_dynamics_batch(&q, &v, &tau, cholesky, &o, &mut qdd)
            .unwrap();
        r.jacobian_batch(&q, JacobianFrame::World, &mut jac)
            .unwrap();
        let err = r
            .forward_dynamics_batch(
                &q,
                &v,
                &tau,
                rotcal_core::batch::ForwardMethod::Aba,
                &o,
                &mut qdd.clone(),
            )
            .unwrap_err()
            .to_string();
        assert!(err.contains("mimic") && err.contains("Cholesky"), "{err}");
        let mut homogeneous = vec![0.0; rows * 16];
        r.fk_batch_homogeneous_into(&q, &mut homogeneous).unwrap();
        for i in 0..rows {
            let row = i * n..(i + 1) * n;
            let (qi, vi, ai) = (&q[row.clone()], &v[row.clone()], &a[row.clone()]);
            let single = r.rnea(qi, vi, ai, &o, &mut d).unwrap();
            assert!(same_bits(&tau[row.clone()], single), "rnea, sample {i}");
            let single = r.gravity_torque(qi, &o, &mut d).unwrap();
            assert!(same_bits(&grav[row.clone()], single), "gravity, sample {i}");
            let single = r.mass_matrix(qi, &o, &mut d).unwrap();
            let m = &mass[i * n * n..(i + 1) * n * n];
            assert!(same_bits(m, single.as_slice()), "mass matrix, sample {i}");
            let single = r.forward_dynamics(qi, vi, &tau[row.clone()], &o, &mut d);
            assert!(
                same_bits(&qdd[row.clone()], single.unwrap()),
                "forward dynamics, {i}"
            );
            assert_close(&qdd[row], ai, 1e-9, "batch forward dynamics");
            let j: Matrix6xX<f64> = r.jacobian(qi, JacobianFrame::World).unwrap();
            for row in 0..6 {
                for c in 0..n {
                    assert_eq!(jac[i * 6 * n + row * n + c], j[(row, c)]);
                }
            }
            let t = r.fk_matrix(qi).unwrap().to_homogeneous();
            for k in 0..16 {
                assert_eq!(homogeneous[i * 16 + k], t[(k / 4, k % 4)]);
            }
        }
    }
}

#[test]
fn limits_of_mimic_joints_constrain_their_leader() {
    let (r, ind) = pair(&palletizer());
    let (lo, hi) = r.position_limits();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..200 {
        let q = r.random_configuration(&mut rng);
        assert!(r.within_limits(&q));
        assert!(ind.within_limits(&expand(&r, &q)), "{q:?}");
    }
    // Just outside a coordinate's range, some joint leaves its own.
    for k in 0..r.dof() {
        for (bound, step) in [(lo[k], -1e-6), (hi[k], 1e-6)] {
            let mut q = r.neutral();
            q[k] = bound;
            assert!(
                ind.within_limits(&expand(&r, &q)),
                "coordinate {k} at {bound}"
            );
            q[k] = bound + step;
            assert!(!r.within_limits(&q));
            assert!(
                !ind.within_limits(&expand(&r, &q)),
                "coordinate {k} past {bound}"
            );
        }
    }
    // j5 = -q2 within [-1, 1.2] is tighter than j2's own [-1.5, 1.5].
    let j2 = r.joint_index("j2").unwrap();
    assert!(hi[j2] < 1.5 && lo[j2] > -1.5);
    // Replacing the limits keeps mimic joints consistent.
    let narrowed = r
        .with_position_limits(&vec![-0.5; r.dof()], &vec![0.02; r.dof()])
        .unwrap();
    assert_eq!(
        narrowed.position_limits(),
        (vec![-0.5; r.dof()], vec![0.02; r.dof()])
    );
}

#[test]
fn ik_is_numeric_on_the_reduced_chain() {
    let (r, _) = pair(&palletizer());
    let err = ClosedFormIk::new(&r).unwrap_err().to_string();
    assert!(
        err.contains("mimic") && err.contains("'j4' follows 'j3'") && err.contains("ik_numeric"),
        "{err}"
    );
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let options = NumericIkOptions::default();
    for _ in 0..20 {
        let goal = r.random_configuration(&mut rng);
        let target = r.fk(&goal).unwrap();
        let sol = r.ik_numeric(&target, &r.neutral(), &options).unwrap();
        assert!(sol.solved(), "{:?}", sol.status);
        assert!(r.within_limits(&sol.q));
        pose_close(&r.fk(&sol.q).unwrap(), &target, 1e-9, "IK");
        // The finger, off the chain, keeps its start value.
        assert_eq!(sol.q[4], r.neutral()[4]);
    }
}

#[test]
fn a_mimic_arm_serializes_and_exports_exactly() {
    for text in [palletizer(), mimic_of_mimic()] {
        let (r, _) = pair(&text);
        let back = Robot::from_state_toml(&r.to_state_toml()).unwrap();
        assert_eq!(back, r);
        assert_eq!(back.mimics(), r.mimics());
        let options = UrdfOptions {
            tip: Some(r.frames()[r.tip()].name.clone()),
            ..UrdfOptions::default()
        };
        let again = load_urdf_str(&r.to_urdf_string(), "export.urdf", None, &options)
            .unwrap()
            .robot;
        assert_eq!(again.dof(), r.dof());
        assert_eq!(again.mimics(), r.mimics());
        assert_eq!(again.position_limits(), r.position_limits());
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..10 {
            let q = random(&r, &mut rng, 1.0);
            pose_close(
                &again.fk(&q).unwrap(),
                &r.fk(&q).unwrap(),
                1e-12,
                "exported FK",
            );
        }
    }
}

#[test]
fn a_mimic_of_a_mimic_follows_the_root_leader() {
    let (r, _) = pair(&mimic_of_mimic());
    assert_eq!(r.dof(), 2);
    let c = r.coupling().unwrap();
    let q = [0.3, -0.7];
    let full = expand(&r, &q);
    // j3 = 0.5 q2 + 0.2, j4 = -2 j3 + 0.1, from the declarations.
    assert!((full[2] - (0.5 * q[1] + 0.2)).abs() < 1e-15);
    assert!((full[3] - (-2.0 * full[2] + 0.1)).abs() < 1e-15);
    assert_eq!((c.coordinate(3), c.multiplier(3)), (1, -1.0));
    assert_eq!(r.tree_positions(&q).unwrap(), full);
    assert_eq!(r.coupling_matrix(), c.matrix());
    assert!(r.tree_positions(&[0.3]).is_err());
    // Without mimic joints: the joint vector itself, and the identity.
    let plain = rotcal_core::robots::rotcal6();
    let q6 = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6];
    assert_eq!(plain.tree_positions(&q6).unwrap(), q6);
    assert_eq!(plain.coupling_matrix(), DMatrix::identity(6, 6));
}

fn error_of(text: &str) -> String {
    match load(text, MimicPolicy::Follow) {
        Ok(r) => panic!("loaded with {} coordinates", r.dof()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_mimic_declarations_are_errors_naming_the_joints() {
    let base = mimic_of_mimic();
    let cases = [
        (
            r#"<mimic joint="j2" multiplier="0.5""#,
            r#"<mimic joint="nope" multiplier="0.5""#,
            &["'j3'", "'nope'", "not a movable joint"][..],
        ),
        (
            r#"<mimic joint="j2" multiplier="0.5""#,
            r#"<mimic joint="j4" multiplier="0.5""#,
            &["loop", "j3", "j4"][..],
        ),
        (
            r#"multiplier="0.5""#,
            r#"multiplier="NaN""#,
            &["'j3'", "finite"][..],
        ),
        (
            r#"multiplier="-2""#,
            r#"multiplier="inf""#,
            &["'j4'", "finite"][..],
        ),
        (
            r#"offset="0.2""#,
            r#"offset="-inf""#,
            &["'j3'", "finite"][..],
        ),
    ];
    for (from, to, needles) in cases {
        assert!(base.contains(from), "{from}");
        let e = error_of(&base.replacen(from, to, 1));
        for n in needles {
            assert!(e.contains(n), "{n} not in: {e}");
        }
    }
    // A leader later in the chain: j2 follows j3.
    let later = base
        .replace(r#"<mimic joint="j2" multiplier="0.5" offset="0.2"/>"#, "")
        .replace(
            r#"<limit lower="-2" upper="2" effort="100" velocity="3"/>"#,
            r#"<limit lower="-2" upper="2" effort="100" velocity="3"/><mimic joint="j3"/>"#,
        );
    let e = error_of(&later);
    assert!(
        e.contains("'j2' follows 'j3'") && e.contains("after it"),
        "{e}"
    );
    // A mimic joint of the chain following a joint off the chain: with the tip on the
    // second finger, finger_r is on the chain and its leader finger_l is not.
    let options = UrdfOptions {
        tip: Some("finger_r".into()),
        ..UrdfOptions::default()
    };
    let e = load_urdf_str(&palletizer(), "p.urdf", None, &options)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'finger_r'") && e.contains("'finger_l'") && e.contains("chain"),
        "{e}"
    );
    let (r, _) = pair(&palletizer());
    let e = r.with_tip("finger_r").unwrap_err().to_string();
    assert!(e.contains("'finger_r'") && e.contains("chain"), "{e}");
    // Limits that leave the leader nothing: j5 = -q2 + 5 within [-1, 1.2].
    let e = error_of(&palletizer().replace(
        r#"<mimic joint="j2" multiplier="-1" offset="0""#,
        r#"<mimic joint="j2" multiplier="-1" offset="5""#,
    ));
    assert!(e.contains("'j5'") && e.contains("'j2'"), "{e}");
}
