//! Complete-model (local product-of-exponentials) identification on a URDF-loaded KR16-like
//! arm: every joint placement perturbed in all six degrees of freedom, recovered from
//! positions, full poses and ball-bar distances; gravity compliance on a heavy arm with known
//! stiffness; degenerate data reported by name; O1-optimal poses against random ones.

use nalgebra::{
    Isometry3, IsometryMatrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::identification::compliance::gravity_torques;
use rotcal_calib::identification::{
    identify_robot, observability_index, select_poses, IdentificationWarning, MeasurementNoise,
    ModelParameter, Observation, PoseSelectionOptions, RobotIdentification,
    RobotIdentificationOptions, StopReason,
};
use rotcal_calib::CalibError;
use rotcal_core::model::urdf::{load_urdf_str, UrdfOptions};
use rotcal_core::simulation::Gaussian;
use rotcal_core::Robot;

/// The KUKA KR 16-2 kinematics (joint origins and axes of the ROS-Industrial URDF) with
/// plausible link masses, a tool offset off the flange axis and a tracker-frame base.
fn kr16() -> Robot {
    let link = |name: &str, mass: f64, com: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{com}" rpy="0 0 0"/><mass value="{mass}"/>
            <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>"#
        )
    };
    let joint = |name: &str, parent: &str, child: &str, xyz: &str, axis: &str, lo: f64, hi: f64| {
        format!(
            r#"<joint name="{name}" type="revolute"><origin xyz="{xyz}" rpy="0 0 0"/>
            <parent link="{parent}"/><child link="{child}"/><axis xyz="{axis}"/>
            <limit lower="{lo}" upper="{hi}" effort="1000" velocity="2"/></joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="kr16_like">
        <link name="base_link"/>
        {}{}{}{}{}{}
        <link name="tool0"/>
        {}{}{}{}{}{}
        <joint name="joint_a6-tool0" type="fixed"><origin xyz="0.158 0 0" rpy="0 1.5707963267948966 0"/>
          <parent link="link_6"/><child link="tool0"/></joint>
        </robot>"#,
        link("link_1", 80.0, "0.1 0 0.1"),
        link("link_2", 50.0, "0.35 0 0.05"),
        link("link_3", 40.0, "0.3 0 0"),
        link("link_4", 12.0, "0.05 0 0"),
        link("link_5", 5.0, "0.05 0 0"),
        link("link_6", 1.0, "0.02 0 0"),
        joint(
            "joint_a1",
            "base_link",
            "link_1",
            "0 0 0.675",
            "0 0 -1",
            -3.2,
            3.2
        ),
        joint("joint_a2", "link_1", "link_2", "0.26 0 0", "0 1 0", -2.7, 0.6),
        joint("joint_a3", "link_2", "link_3", "0.68 0 0", "0 1 0", -2.2, 2.6),
        joint(
            "joint_a4",
            "link_3",
            "link_4",
            "0.67 0 -0.035",
            "-1 0 0",
            -3.0,
            3.0
        ),
        joint("joint_a5", "link_4", "link_5", "0 0 0", "0 1 0", -2.2, 2.2),
        joint("joint_a6", "link_5", "link_6", "0 0 0", "-1 0 0", -3.0, 3.0),
    );
    let robot = load_urdf_str(&urdf, "kr16_like", None, &UrdfOptions::default())
        .unwrap()
        .robot;
    robot
        .with_tool(Isometry3::from_parts(
            Translation3::new(0.04, -0.03, 0.12),
            UnitQuaternion::identity(),
        ))
        .unwrap()
        .with_base(Isometry3::from_parts(
            Translation3::new(2.1, -0.8, 0.3),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.6),
        ))
        .unwrap()
}

/// An increment of up to `t` metres and `r` radians per component.
fn random_increment(rng: &mut ChaCha8Rng, t: f64, r: f64) -> IsometryMatrix3<f64> {
    let mut v = || rng.random_range(-1.0..1.0);
    IsometryMatrix3::from_parts(
        Translation3::new(t * v(), t * v(), t * v()),
        Rotation3::from_scaled_axis(Vector3::new(r * v(), r * v(), r * v())),
    )
}

/// The nominal arm with every joint placement moved by up to 1 mm / 1 mrad per component, the
/// base by 5 mm / 5 mrad and the tool by 1 mm / 2 mrad.
fn perturbed(nominal: &Robot, seed: u64) -> Robot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let placements: Vec<_> = (0..nominal.dof())
        .map(|j| {
            (
                j,
                nominal.joints()[j].placement * random_increment(&mut rng, 1e-3, 1e-3),
            )
        })
        .collect();
    let base =
        nominal.base() * rotcal_core::math::to_isometry(&random_increment(&mut rng, 5e-3, 5e-3));
    let tool =
        nominal.tool() * rotcal_core::math::to_isometry(&random_increment(&mut rng, 1e-3, 2e-3));
    nominal
        .with_joint_placements(&placements)
        .unwrap()
        .with_base(base)
        .unwrap()
        .with_tool(tool)
        .unwrap()
}

/// Random configurations within 90 % of the limits.
fn configurations(robot: &Robot, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let (lo, hi) = robot.position_limits();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            (0..robot.dof())
                .map(|j| {
                    let mid = 0.5 * (lo[j] + hi[j]);
                    let half = 0.45 * (hi[j] - lo[j]);
                    mid + half * rng.random_range(-1.0..1.0)
                })
                .collect()
        })
        .collect()
}

fn noisy_positions(truth: &Robot, qs: &[Vec<f64>], sigma: f64, seed: u64) -> Vec<Observation> {
    let mut g = Gaussian::new(seed);
    qs.iter()
        .map(|q| {
            let p = truth.fk(q).unwrap().translation.vector;
            let n = Vector3::new(g.sample(), g.sample(), g.sample()) * sigma;
            Observation::position(q.clone(), Point3::from(p + n))
        })
        .collect()
}

/// An identification that must converge without warnings.
fn clean_fit(
    nominal: &Robot,
    obs: &[Observation],
    options: &RobotIdentificationOptions,
) -> RobotIdentification {
    let r = identify_robot(nominal, obs, options).unwrap();
    assert!(r.converged, "{:?} after {}", r.stop_reason, r.iterations);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    r
}

/// RMS position error (m, per point) and RMS angle error (rad) between two models.
fn validation(a: &Robot, b: &Robot, qs: &[Vec<f64>]) -> (f64, f64) {
    let (mut sp, mut sr) = (0.0, 0.0);
    for q in qs {
        let (dp, dr) = rotcal_core::math::pose_distance(&a.fk(q).unwrap(), &b.fk(q).unwrap());
        sp += dp * dp;
        sr += dr * dr;
    }
    let n = qs.len() as f64;
    ((sp / n).sqrt(), (sr / n).sqrt())
}

#[test]
fn all_six_dof_placement_errors_are_recovered_from_positions() {
    let nominal = kr16();
    let truth = perturbed(&nominal, 1);
    let sigma = 10e-6;
    let qs = configurations(&nominal, 100, 2);
    let obs = noisy_positions(&truth, &qs, sigma, 3);
    let options = RobotIdentificationOptions {
        noise: Some(MeasurementNoise {
            position: sigma,
            orientation: 1e-5,
        }),
        ..Default::default()
    };
    let r = clean_fit(&nominal, &obs, &options);
    // 4·6 + 6 independent parameters, minus the three tool rotations positions cannot see.
    assert_eq!(r.identifiability.rank, 27, "{:?}", r.identifiability.fixed);
    let before = r.before.position.unwrap().rms;
    assert!(before > 5e-3, "the errors must matter: {before}");
    // The whitened residual matches the stated noise.
    let ratio = r.noise_ratio.unwrap();
    assert!((ratio - 1.0).abs() < 0.15, "noise ratio {ratio}");
    // Fresh configurations: the identified model predicts the true arm within 3x the noise
    // RMS of a measured point (σ√3).
    let fresh = configurations(&nominal, 200, 4);
    let (val, _) = validation(&r.robot, &truth, &fresh);
    let (nominal_err, _) = validation(&nominal, &truth, &fresh);
    let noise_rms = sigma * 3f64.sqrt();
    eprintln!(
        "positions: before {before:e}, nominal validation {nominal_err:e}, identified {val:e}, \
         noise RMS {noise_rms:e}, ratio {ratio:.3}, cond {:.1}, iterations {}",
        r.identifiability.condition_number, r.iterations
    );
    assert!(
        val < 3.0 * noise_rms,
        "validation {val:e} vs noise {noise_rms:e}"
    );
    assert!(nominal_err > 100.0 * val, "{nominal_err} vs {val}");
    // Joint offsets are estimated: joint a3's rz (the tilt-free offset between parallel
    // axes 2 and 3) and the a2/a3 axis tilts.
    let est = &r.identifiability.estimated;
    for c in [5, 3] {
        assert!(
            est.contains(&ModelParameter::Joint {
                joint: 2,
                component: c
            }),
            "{est:?}"
        );
    }
    assert_eq!(r.values.len(), est.len());
    assert!(r.std.iter().all(|s| s.is_finite() && *s > 0.0));
    // The result is a real robot: its FK reproduces the fitted residuals.
    let after = r.after.position.unwrap().rms;
    let direct = (obs
        .iter()
        .map(|o| match &o.measured {
            rotcal_calib::identification::Measured::Position(p) => {
                (r.robot.fk(&o.q).unwrap().translation.vector - p.coords).norm_squared()
            }
            _ => unreachable!(),
        })
        .sum::<f64>()
        / obs.len() as f64)
        .sqrt();
    assert!((direct - after).abs() < 1e-12, "{direct} vs {after}");
}

#[test]
fn full_pose_measurements_recover_orientation_too() {
    let nominal = kr16();
    let truth = perturbed(&nominal, 11);
    let (sp, sr) = (10e-6, 20e-6);
    let qs = configurations(&nominal, 60, 12);
    let mut g = Gaussian::new(13);
    let obs: Vec<Observation> = qs
        .iter()
        .map(|q| {
            let t = truth.fk(q).unwrap();
            let dp = Vector3::new(g.sample(), g.sample(), g.sample()) * sp;
            let dr = Vector3::new(g.sample(), g.sample(), g.sample()) * sr;
            let m = Isometry3::from_parts(
                Translation3::from(t.translation.vector + dp),
                UnitQuaternion::from_scaled_axis(dr) * t.rotation,
            );
            Observation::pose(q.clone(), m)
        })
        .collect();
    let options = RobotIdentificationOptions {
        noise: Some(MeasurementNoise {
            position: sp,
            orientation: sr,
        }),
        ..Default::default()
    };
    let r = clean_fit(&nominal, &obs, &options);
    assert_eq!(r.identifiability.rank, 30, "{:?}", r.identifiability.fixed);
    let fresh = configurations(&nominal, 200, 14);
    let (vp, vr) = validation(&r.robot, &truth, &fresh);
    eprintln!("poses: validation {vp:e} m, {vr:e} rad");
    assert!(vp < 3.0 * sp * 3f64.sqrt(), "position {vp:e}");
    assert!(vr < 3.0 * sr * 3f64.sqrt(), "orientation {vr:e}");
    // Without a stated noise the orientation rows are re-weighted from the residuals: the
    // same accuracy.
    let auto = identify_robot(&nominal, &obs, &RobotIdentificationOptions::default()).unwrap();
    let (ap, ar) = validation(&auto.robot, &truth, &fresh);
    assert!(
        ap < 3.0 * sp * 3f64.sqrt() && ar < 3.0 * sr * 3f64.sqrt(),
        "{ap:e} {ar:e}"
    );
}

#[test]
fn ball_bar_distances_identify_the_shape_but_not_the_base() {
    let nominal = kr16();
    let truth = perturbed(&nominal, 21);
    let sigma = 5e-6;
    let a = configurations(&nominal, 150, 22);
    let b = configurations(&nominal, 150, 23);
    let mut g = Gaussian::new(24);
    let obs: Vec<Observation> = a
        .iter()
        .zip(&b)
        .map(|(qa, qb)| {
            let d = (truth.fk(qa).unwrap().translation.vector
                - truth.fk(qb).unwrap().translation.vector)
                .norm();
            Observation::distance(qa.clone(), qb.clone(), d + sigma * g.sample())
        })
        .collect();
    let r = identify_robot(&nominal, &obs, &RobotIdentificationOptions::default()).unwrap();
    assert!(r.converged, "{:?}", r.stop_reason);
    // A rigid motion of everything changes no distance: the base is fixed, with no partner.
    for c in 0..6 {
        let f = r
            .identifiability
            .fixed
            .iter()
            .find(|f| f.parameter == ModelParameter::Base(c))
            .unwrap();
        assert!(f.merges_with.is_empty(), "{f:?}");
    }
    // Fresh distances are predicted within 3x the noise.
    let fa = configurations(&nominal, 100, 25);
    let fb = configurations(&nominal, 100, 26);
    let dist = |r: &Robot, p: &[f64], q: &[f64]| {
        (r.fk(p).unwrap().translation.vector - r.fk(q).unwrap().translation.vector).norm()
    };
    let err = (fa
        .iter()
        .zip(&fb)
        .map(|(p, q)| (dist(&r.robot, p, q) - dist(&truth, p, q)).powi(2))
        .sum::<f64>()
        / fa.len() as f64)
        .sqrt();
    let nominal_err = (fa
        .iter()
        .zip(&fb)
        .map(|(p, q)| (dist(&nominal, p, q) - dist(&truth, p, q)).powi(2))
        .sum::<f64>()
        / fa.len() as f64)
        .sqrt();
    eprintln!("distances: validation {err:e} (nominal {nominal_err:e})");
    assert!(
        err < 3.0 * sigma,
        "distance error {err:e} (nominal {nominal_err:e})"
    );
    assert!(nominal_err > 30.0 * err);
}

/// A TCP position from joint readings and gravity torques.
type Predictor<'a> = dyn Fn(&[f64], &[f64]) -> Vector3<f64> + 'a;

#[test]
fn gravity_compliance_of_a_heavy_arm_is_identified() {
    let nominal = kr16();
    let truth = perturbed(&nominal, 31);
    // Joint stiffness 5e5 N·m/rad on the main axes, 1e5 on the wrist.
    let compliance = [0.0, 2e-6, 2e-6, 1e-5, 1e-5, 1e-5];
    let sigma = 10e-6;
    let qs = configurations(&nominal, 120, 32);
    let refs: Vec<&[f64]> = qs.iter().map(|q| q.as_slice()).collect();
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let taus = gravity_torques(&nominal, gravity, &refs).unwrap();
    let deflect = |q: &[f64], t: &[f64]| -> Vec<f64> {
        q.iter()
            .zip(t)
            .zip(&compliance)
            .map(|((q, t), c)| q + c * t)
            .collect()
    };
    let mut g = Gaussian::new(33);
    let obs: Vec<Observation> = qs
        .iter()
        .zip(&taus)
        .map(|(q, t)| {
            let p = truth.fk(&deflect(q, t)).unwrap().translation.vector;
            let n = Vector3::new(g.sample(), g.sample(), g.sample()) * sigma;
            Observation::position(q.clone(), Point3::from(p + n))
        })
        .collect();
    let noise = Some(MeasurementNoise {
        position: sigma,
        orientation: 1e-5,
    });
    let options = RobotIdentificationOptions {
        noise,
        compliance: true,
        ..Default::default()
    };
    let r = clean_fit(&nominal, &obs, &options);
    // Joint 1 turns about the vertical: gravity never loads it, its compliance is fixed.
    assert!(r
        .identifiability
        .fixed
        .iter()
        .any(|f| f.parameter == ModelParameter::Compliance(0) && f.merges_with.is_empty()));
    for j in [1, 2] {
        let k = r
            .identifiability
            .estimated
            .iter()
            .position(|p| *p == ModelParameter::Compliance(j))
            .unwrap();
        let (est, sd) = (r.values[k], r.std[k]);
        eprintln!(
            "compliance joint {j}: {est:e} ± {sd:e} (true {:e})",
            compliance[j]
        );
        assert!(
            (est - compliance[j]).abs() < 4.0 * sd,
            "joint {j}: {est:e} ± {sd:e}"
        );
        assert!(
            (est - compliance[j]).abs() < 0.05 * compliance[j],
            "joint {j}: {est:e}"
        );
    }
    // Prediction under load on fresh configurations, deflection included.
    let fresh = configurations(&nominal, 100, 34);
    let err = |predict: &Predictor| {
        let fr: Vec<&[f64]> = fresh.iter().map(|q| q.as_slice()).collect();
        let taus = gravity_torques(&nominal, gravity, &fr).unwrap();
        (fresh
            .iter()
            .zip(&taus)
            .map(|(q, t)| {
                let truth_p = truth.fk(&deflect(q, t)).unwrap().translation.vector;
                (predict(q, t) - truth_p).norm_squared()
            })
            .sum::<f64>()
            / fresh.len() as f64)
            .sqrt()
    };
    let with = err(&|q, t| r.predict(q, t).unwrap().translation.vector);
    assert!(with < 3.0 * sigma * 3f64.sqrt(), "with compliance {with:e}");
    // A rigid model fitted to the same data is several times worse.
    let rigid = identify_robot(
        &nominal,
        &obs,
        &RobotIdentificationOptions {
            noise,
            ..Default::default()
        },
    )
    .unwrap();
    let without = err(&|q, _| rigid.robot.fk(q).unwrap().translation.vector);
    eprintln!("compliance: validation {with:e} (rigid model {without:e})");
    assert!(
        without > 3.0 * with,
        "rigid {without:e} vs compliant {with:e}"
    );
    assert!(rigid
        .warnings
        .iter()
        .any(|w| matches!(w, IdentificationWarning::ResidualAboveNoise { .. })));
}

#[test]
fn degenerate_data_are_named() {
    let nominal = kr16();
    let truth = perturbed(&nominal, 41);
    let sigma = 10e-6;
    let centre = nominal.neutral();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    // Configurations within 1e-3 rad of one another.
    let tiny: Vec<Vec<f64>> = (0..60)
        .map(|_| {
            centre
                .iter()
                .map(|c| c + rng.random_range(-5e-4..5e-4))
                .collect()
        })
        .collect();
    let obs = noisy_positions(&truth, &tiny, sigma, 43);
    let r = identify_robot(&nominal, &obs, &RobotIdentificationOptions::default()).unwrap();
    let low: Vec<&str> = r
        .warnings
        .iter()
        .filter_map(|w| match w {
            IdentificationWarning::LowJointCoverage { joint, .. } => Some(joint.as_str()),
            _ => None,
        })
        .collect();
    eprintln!("tiny spread: {:?}", r.warnings);
    assert_eq!(low.len(), 6, "{:?}", r.warnings);
    assert!(
        r.warnings.iter().any(|w| w.name() == "condition_number"),
        "{:?}",
        r.warnings
    );
    let strict = RobotIdentificationOptions {
        strict: true,
        ..Default::default()
    };
    let e = identify_robot(&nominal, &obs, &strict)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joint_coverage") && e.contains("joint_a1"),
        "{e}"
    );

    // Only joint 2 moves.
    let one: Vec<Vec<f64>> = configurations(&nominal, 60, 44)
        .into_iter()
        .map(|q| {
            let mut c = centre.clone();
            c[1] = q[1];
            c
        })
        .collect();
    let obs = noisy_positions(&truth, &one, sigma, 45);
    let r = identify_robot(&nominal, &obs, &RobotIdentificationOptions::default()).unwrap();
    let names: Vec<String> = r
        .warnings
        .iter()
        .filter_map(|w| match w {
            IdentificationWarning::LowJointCoverage { joint, .. } => Some(joint.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(
        names,
        ["joint_a1", "joint_a3", "joint_a4", "joint_a5", "joint_a6"]
    );

    // Millimetres for a robot in metres.
    let good = noisy_positions(&truth, &configurations(&nominal, 40, 46), sigma, 47);
    let mm: Vec<Observation> = good
        .iter()
        .map(|o| match &o.measured {
            rotcal_calib::identification::Measured::Position(p) => {
                Observation::position(o.q.clone(), p * 1000.0)
            }
            _ => unreachable!(),
        })
        .collect();
    let e = identify_robot(&nominal, &mm, &RobotIdentificationOptions::default()).unwrap_err();
    assert!(
        matches!(&e, CalibError::Degenerate { reason, .. } if reason.contains("millimetres")),
        "{e}"
    );

    // Settings out of range are errors, not panics or NaN.
    for t in [0.0, 1.0, -1.0, f64::NAN] {
        let o = RobotIdentificationOptions {
            rank_tolerance: t,
            ..Default::default()
        };
        assert!(matches!(
            identify_robot(&nominal, &good, &o),
            Err(CalibError::InvalidArgument(_))
        ));
    }
    let o = RobotIdentificationOptions {
        noise: Some(MeasurementNoise {
            position: -1.0,
            orientation: 1e-5,
        }),
        ..Default::default()
    };
    assert!(identify_robot(&nominal, &good, &o).is_err());
    let mut bad = good.clone();
    bad[3].weight = 0.0;
    assert!(identify_robot(&nominal, &bad, &Default::default()).is_err());

    // No iterations: the nominal model, and not converged.
    let o = RobotIdentificationOptions {
        max_iterations: 0,
        ..Default::default()
    };
    let r = identify_robot(&nominal, &good, &o).unwrap();
    assert!(!r.converged);
    assert_eq!(r.stop_reason, StopReason::NotRun);
    assert_eq!(r.after, r.before);
}

#[test]
fn o1_optimal_poses_beat_random_poses() {
    let nominal = kr16();
    let sigma = 20e-6;
    let candidates = configurations(&nominal, 400, 51);
    let fresh = configurations(&nominal, 150, 52);
    let (mut opt_err, mut rnd_err) = (0.0, 0.0);
    let (mut opt_o1, mut rnd_o1) = (0.0, 0.0);
    let seeds = 0..8u64;
    let n_seeds = seeds.clone().count() as f64;
    for seed in seeds {
        let truth = perturbed(&nominal, 100 + seed);
        let options = PoseSelectionOptions {
            count: 20,
            seed,
            ..Default::default()
        };
        let sel = select_poses(&nominal, &candidates, &options, |_| true).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(200 + seed);
        let mut idx: Vec<usize> = (0..candidates.len()).collect();
        rand::seq::SliceRandom::shuffle(idx.as_mut_slice(), &mut rng);
        idx.truncate(20);
        for (set, err, o1) in [
            (&sel.indices, &mut opt_err, &mut opt_o1),
            (&idx, &mut rnd_err, &mut rnd_o1),
        ] {
            let qs: Vec<Vec<f64>> = set.iter().map(|&i| candidates[i].clone()).collect();
            let refs: Vec<&[f64]> = qs.iter().map(|q| q.as_slice()).collect();
            *o1 += observability_index(&nominal, &refs, &options).unwrap() / n_seeds;
            let obs = noisy_positions(&truth, &qs, sigma, 300 + seed);
            let r = identify_robot(&nominal, &obs, &RobotIdentificationOptions::default()).unwrap();
            let v = validation(&r.robot, &truth, &fresh).0;
            eprintln!("seed {seed}: {} poses, validation {v:e}", set.len());
            *err += v / n_seeds;
        }
    }
    eprintln!("O1 {opt_o1:e} vs {rnd_o1:e}; validation {opt_err:e} (O1) vs {rnd_err:e} (random)");
    assert!(opt_o1 > rnd_o1, "O1 {opt_o1} vs {rnd_o1}");
    assert!(
        opt_err < rnd_err,
        "validation {opt_err:e} (O1) vs {rnd_err:e} (random)"
    );
    // The limits and the caller's test are honoured.
    let options = PoseSelectionOptions {
        count: 5,
        ..Default::default()
    };
    let sel = select_poses(&nominal, &candidates, &options, |q| q[0] > 0.0).unwrap();
    assert!(sel.indices.iter().all(|&i| candidates[i][0] > 0.0));
    assert!(sel.rejected > 0);
    let mut outside = candidates[..10].to_vec();
    outside[0][1] = 5.0;
    let sel = select_poses(&nominal, &outside, &options, |_| true).unwrap();
    assert!(!sel.indices.contains(&0) && sel.rejected == 1);
    assert!(select_poses(&nominal, &candidates[..3], &options, |_| true).is_err());
}

/// A SCARA-like arm with a prismatic joint: its placements are recovered too (a prismatic
/// joint's axis has a direction but no position: 4R + 2P + 6 independent parameters).
#[test]
fn a_prismatic_joint_is_handled() {
    let urdf = r#"<robot name="scara">
      <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
      <joint name="j1" type="revolute"><origin xyz="0 0 0.4"/><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
      <joint name="j2" type="revolute"><origin xyz="0.35 0 0"/><parent link="l1"/><child link="l2"/>
        <axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
      <joint name="j3" type="prismatic"><origin xyz="0.3 0 0"/><parent link="l2"/><child link="l3"/>
        <axis xyz="0 0 -1"/><limit lower="0" upper="0.2" effort="10" velocity="1"/></joint>
      <joint name="j4" type="revolute"><origin xyz="0 0 -0.05"/><parent link="l3"/><child link="l4"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
    </robot>"#;
    let nominal = load_urdf_str(urdf, "scara", None, &UrdfOptions::default())
        .unwrap()
        .robot
        .with_tool(Isometry3::from_parts(
            Translation3::new(0.05, 0.02, -0.03),
            UnitQuaternion::identity(),
        ))
        .unwrap();
    let truth = perturbed(&nominal, 61);
    let qs = configurations(&nominal, 80, 62);
    let obs: Vec<Observation> = qs
        .iter()
        .map(|q| Observation::pose(q.clone(), truth.fk(q).unwrap()))
        .collect();
    let r = identify_robot(&nominal, &obs, &RobotIdentificationOptions::default()).unwrap();
    assert!(r.converged, "{:?}", r.stop_reason);
    // 4·3 + 2·1 + 6 = 20 independent parameters for poses.
    assert_eq!(r.identifiability.rank, 20, "{:?}", r.identifiability.fixed);
    let (val, rot) = validation(&r.robot, &truth, &configurations(&nominal, 100, 63));
    assert!(val < 1e-9 && rot < 1e-9, "{val:e} {rot:e}");
}
