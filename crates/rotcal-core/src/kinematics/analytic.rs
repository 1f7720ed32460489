//! Closed-form inverse kinematics of six-axis arms with an ortho-parallel arm and a spherical
//! wrist (rotcal6, KUKA KR, ABB IRB, Fanuc, Stäubli-type arms).
//!
//! The solver works on the screw axes of the zero configuration, read off the model itself, so
//! it needs no hand-entered parameters and is independent of how the description places its
//! frames (modified or standard D-H, URDF). The class it accepts: six revolute joints from the
//! root to the tip, axis 1 not parallel to axis 2, axes 2 and 3 parallel, axes 4, 5 and 6
//! meeting in one point (the wrist centre), axis 4 not parallel to 5 nor 5 to 6. The
//! constructor checks every condition and names the first that fails, then verifies itself on
//! sample configurations.
//!
//! Solving uses Paden–Kahan subproblems: joint 1 from the plane that joints 2 and 3 keep the
//! wrist centre in (two shoulder branches), joint 3 from the distance of the wrist centre to
//! axis 2 (two elbow branches), joint 2 by a single rotation, joints 4 and 5 from the direction
//! of axis 6 (two wrist branches) and joint 6 by a single rotation: up to eight solutions.
//! At a shoulder singularity (wrist centre on axis 1) joint 1 is free and at a wrist
//! singularity (axes 4 and 6 aligned) only the sum of joints 4 and 6 is fixed; the free angle
//! then takes its value from the seed (or zero) and the solution is flagged.

use nalgebra::{Isometry3, IsometryMatrix3, Point3, Vector3};

use super::subproblems::{
    cos_sin_equation, intersect_cones, perp, rotate_to_distance, rotation_angle,
};
use crate::error::{CoreError, Result};
use crate::math::{rotation_about, to_matrix_isometry};
use crate::model::{JointKind, JointLimits, Robot};

/// Which singularities a solution lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Singularity {
    /// The wrist centre lies on axis 1: joint 1 was taken from the seed.
    pub shoulder: bool,
    /// The arm is fully stretched or folded: the two elbow branches coincide.
    pub elbow: bool,
    /// Axes 4 and 6 are aligned: joint 4 was taken from the seed, joint 6 takes the rest.
    pub wrist: bool,
}

impl Singularity {
    /// Whether any singularity applies.
    pub fn any(&self) -> bool {
        self.shoulder || self.elbow || self.wrist
    }
}

/// The branch a solution belongs to: which root each subproblem took (0 or 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Branch {
    /// Shoulder root (front / back).
    pub shoulder: u8,
    /// Elbow root (up / down).
    pub elbow: u8,
    /// Wrist root (flip / no flip).
    pub wrist: u8,
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Values of the six chain joints, in chain order (see [`SphericalWristIk::chain`]).
    pub q: [f64; 6],
    /// The branch the solution came from.
    pub branch: Branch,
    /// Singularities the solution lies on.
    pub singularity: Singularity,
}

/// Options of [`SphericalWristIk::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions<'a> {
    /// A configuration (chain order, six values) to sort solutions by and to pick 2π-equivalent
    /// angles and free angles at singularities from. Without a seed, angles are taken closest to
    /// zero and solutions keep branch order.
    pub seed: Option<&'a [f64; 6]>,
    /// Drop solutions outside the joint limits (default true).
    pub respect_limits: bool,
    /// For joints whose range exceeds a turn, return every 2π-equivalent value within the
    /// limits as a separate solution (default false: only the one nearest the seed).
    pub all_turns: bool,
}

impl Default for IkOptions<'_> {
    fn default() -> Self {
        Self {
            seed: None,
            respect_limits: true,
            all_turns: false,
        }
    }
}

/// Closed-form IK of one robot; see the module docs for the class of robots it accepts.
#[derive(Debug, Clone)]
pub struct SphericalWristIk {
    chain: [usize; 6],
    axis: [Vector3<f64>; 6],
    point: [Vector3<f64>; 6],
    wrist_centre: Vector3<f64>,
    home_inverse: IsometryMatrix3<f64>,
    reference_perp6: Vector3<f64>,
    limits: [JointLimits; 6],
    scale: f64,
}

const PARALLEL_TOL: f64 = 1e-9;

impl SphericalWristIk {
    /// Reads the zero-configuration geometry of `robot`'s TCP chain and checks that it belongs
    /// to the solver's class; [`CoreError::NotAnalyticClass`] says which condition fails.
    pub fn new(robot: &Robot) -> Result<Self> {
        let not = |m: String| Err(CoreError::NotAnalyticClass(m));
        let chain = robot.chain();
        if chain.len() != 6 {
            return not(format!(
                "the chain to the tip has {} movable joints, not 6",
                chain.len()
            ));
        }
        let joints = robot.joints();
        if let Some(&j) = chain
            .iter()
            .find(|&&j| joints[j].kind != JointKind::Revolute)
        {
            return not(format!("joint '{}' is prismatic", joints[j].name));
        }
        let mut data = robot.kinematics_data();
        let zero = vec![0.0; robot.dof()];
        let home = robot.fk_chain_unchecked(&zero, &mut data);
        let mut axis = [Vector3::zeros(); 6];
        let mut point = [Vector3::zeros(); 6];
        for (k, &j) in chain.iter().enumerate() {
            axis[k] = data.joints[j].rotation.matrix().column(2).into_owned();
            point[k] = data.joints[j].translation.vector;
        }
        let scale = point
            .iter()
            .chain(std::iter::once(&home.translation.vector))
            .map(|p| (p - point[0]).norm())
            .fold(0.0, f64::max)
            .max(1e-3);
        let angle = |a: &Vector3<f64>, b: &Vector3<f64>| a.cross(b).norm().asin().to_degrees();
        if axis[0].cross(&axis[1]).norm() < 1e-6 {
            return not("axes 1 and 2 are parallel".into());
        }
        if axis[1].cross(&axis[2]).norm() > PARALLEL_TOL {
            return not(format!(
                "axes 2 and 3 are not parallel (angle {:.4}°)",
                angle(&axis[1], &axis[2])
            ));
        }
        if axis[3].cross(&axis[4]).norm() < 1e-6 || axis[4].cross(&axis[5]).norm() < 1e-6 {
            return not("wrist axes 4 and 5, or 5 and 6, are parallel".into());
        }
        let w45 = closest_point(&point[3], &axis[3], &point[4], &axis[4]);
        let w56 = closest_point(&point[4], &axis[4], &point[5], &axis[5]);
        let wrist_centre = 0.5 * (w45 + w56);
        for k in 3..6 {
            let d = perp(&axis[k], &(wrist_centre - point[k])).norm();
            if d > 1e-9 * scale {
                return not(format!(
                    "axes 4, 5 and 6 do not meet in one point (axis {} misses the wrist centre by {:.3e} m)",
                    k + 1,
                    d
                ));
            }
        }
        if perp(&axis[2], &(wrist_centre - point[2])).norm() < 1e-9 * scale {
            return not("the wrist centre lies on axis 3".into());
        }
        if perp(&axis[2], &(point[1] - point[2])).norm() < 1e-9 * scale {
            return not("axes 2 and 3 coincide".into());
        }
        let any = if axis[5].x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let mut limits = [JointLimits::unbounded(); 6];
        for (k, &j) in chain.iter().enumerate() {
            limits[k] = joints[j].limits;
        }
        let solver = Self {
            chain: [chain[0], chain[1], chain[2], chain[3], chain[4], chain[5]],
            axis,
            point,
            wrist_centre,
            home_inverse: home.inverse(),
            reference_perp6: perp(&axis[5], &any).normalize(),
            limits,
            scale,
        };
        solver.self_check(robot)?;
        Ok(solver)
    }

    /// The robot's joint indices of the six chain joints, in chain order.
    pub fn chain(&self) -> &[usize; 6] {
        &self.chain
    }

    /// The wrist centre at the zero configuration, in world coordinates.
    pub fn wrist_centre(&self) -> Point3<f64> {
        Point3::from(self.wrist_centre)
    }

    /// All solutions for the TCP pose `target` (world frame).
    pub fn solve(&self, target: &Isometry3<f64>, options: &IkOptions) -> Result<Vec<IkSolution>> {
        let mut out = Vec::with_capacity(8);
        self.solve_into(target, options, &mut out)?;
        Ok(out)
    }

    /// [`SphericalWristIk::solve`] into a reused vector (cleared first). Allocates only if
    /// `out` has too little capacity.
    pub fn solve_into(
        &self,
        target: &Isometry3<f64>,
        options: &IkOptions,
        out: &mut Vec<IkSolution>,
    ) -> Result<()> {
        crate::math::check_pose("IK target pose", target)?;
        if let Some(seed) = options.seed {
            crate::error::check_finite("IK seed value", seed)?;
        }
        out.clear();
        let g = to_matrix_isometry(target) * self.home_inverse;
        let mut raw = [IkSolution {
            q: [0.0; 6],
            branch: Branch::default(),
            singularity: Singularity::default(),
        }; 8];
        let n = self.solve_raw(&g, options.seed, options.respect_limits, &mut raw);
        for sol in &raw[..n] {
            self.push_within_limits(sol, options, out);
        }
        if let Some(seed) = options.seed {
            out.sort_by(|a, b| distance2(&a.q, seed).total_cmp(&distance2(&b.q, seed)));
        }
        Ok(())
    }

    /// The solution nearest to `seed` (chain order), or an error saying why there is none.
    pub fn solve_nearest(&self, target: &Isometry3<f64>, seed: &[f64; 6]) -> Result<IkSolution> {
        let options = IkOptions {
            seed: Some(seed),
            ..IkOptions::default()
        };
        let sols = self.solve(target, &options)?;
        if let Some(best) = sols.first() {
            return Ok(*best);
        }
        let unlimited = IkOptions {
            respect_limits: false,
            ..options
        };
        let reason = if self.solve(target, &unlimited)?.is_empty() {
            "the pose is out of reach"
        } else {
            "every solution violates the joint limits"
        };
        Err(CoreError::InvalidArgument(format!(
            "no IK solution: {reason}"
        )))
    }

    /// Geometric solutions of `g = T · M⁻¹` (product of the six joint exponentials).
    /// With `prune`, arm branches whose joint 1, 2 or 3 has no 2π-equivalent within its
    /// limits are dropped before the wrist is solved.
    fn solve_raw(
        &self,
        g: &IsometryMatrix3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        out: &mut [IkSolution; 8],
    ) -> usize {
        let admissible = |k: usize, angle: f64| !prune || self.admissible(k, angle);
        let [u1, u2, u3, u4, u5, u6] = &self.axis;
        let [p1, p2, p3, ..] = &self.point;
        let tol = 1e-10;
        let eps = 1e-12 * self.scale;
        let w = g * Point3::from(self.wrist_centre);
        let v = w.coords - p1;
        // Joint 1: u2 · Rot(u1, -θ1) v = u2 · (W - p1).
        let v_par = u1 * u1.dot(&v);
        let v_perp = v - v_par;
        let a = u2.dot(&v_perp);
        let b = -u2.dot(&u1.cross(&v_perp));
        let c = u2.dot(&(self.wrist_centre - p1)) - u2.dot(&v_par);
        let mut shoulder_singular = false;
        let q1s: [f64; 2] = if a.hypot(b) < 1e-9 * self.scale {
            if c.abs() > 1e-9 * self.scale {
                return 0;
            }
            shoulder_singular = true;
            let s = seed.map_or(0.0, |s| s[0]);
            [s, s]
        } else {
            match cos_sin_equation(a, b, c, tol) {
                Some(r) => r,
                None => return 0,
            }
        };
        let shoulder_count = if shoulder_singular { 1 } else { 2 };
        let mut n = 0;
        for (si, &q1) in q1s.iter().take(shoulder_count).enumerate() {
            if !admissible(0, q1) {
                continue;
            }
            let r1 = rotation_about(u1, q1);
            let w1 = r1.inverse() * v + p1;
            let delta = (w1 - p2).norm();
            let Some(q3s) = rotate_to_distance(u3, p3, &self.wrist_centre, p2, delta, tol) else {
                continue;
            };
            let elbow_singular = (crate::math::wrap_angle(q3s[0] - q3s[1])).abs() < 1e-7;
            for (ei, &q3) in q3s.iter().enumerate() {
                if elbow_singular && ei == 1 {
                    break;
                }
                if !admissible(2, q3) {
                    continue;
                }
                let r3 = rotation_about(u3, q3);
                let x2 = r3 * (self.wrist_centre - p3) + p3;
                let Some(q2) = rotation_angle(u2, &(x2 - p2), &(w1 - p2), eps) else {
                    continue;
                };
                if !admissible(1, q2) {
                    continue;
                }
                let r2 = rotation_about(u2, q2);
                let rw = (r1 * r2 * r3).inverse() * g.rotation;
                let t = rw * u6;
                let Some(zs) = intersect_cones(u4, u5, u6, &t, 1e-9) else {
                    continue;
                };
                // Singular when axis 6 is aligned with axis 4 (t = R4 R5 u6 parallel to u4); tested on t
                // itself, which is exact, rather than on the square-root-sensitive cone solution.
                let wrist_singular = t.cross(u4).norm() < 1e-10;
                let wrist_count = if wrist_singular || (zs[0] - zs[1]).norm() < 1e-12 {
                    1
                } else {
                    2
                };
                for (wi, z) in zs.iter().take(wrist_count).enumerate() {
                    let (q4, q5) = if wrist_singular {
                        let q4 = seed.map_or(0.0, |s| s[3]);
                        let r4 = rotation_about(u4, q4);
                        (
                            q4,
                            rotation_angle(u5, u6, &(r4.inverse() * t), 1e-12).unwrap_or(0.0),
                        )
                    } else {
                        (
                            rotation_angle(u4, z, &t, 1e-12).unwrap_or(0.0),
                            rotation_angle(u5, u6, z, 1e-12).unwrap_or(0.0),
                        )
                    };
                    let r4 = rotation_about(u4, q4);
                    let r5 = rotation_about(u5, q5);
                    let r6 = (r4 * r5).inverse() * rw;
                    let e = self.reference_perp6;
                    let q6 = rotation_angle(u6, &e, &(r6 * e), 1e-12).unwrap_or(0.0);
                    out[n] = IkSolution {
                        q: [q1, q2, q3, q4, q5, q6],
                        branch: Branch {
                            shoulder: si as u8,
                            elbow: ei as u8,
                            wrist: wi as u8,
                        },
                        singularity: Singularity {
                            shoulder: shoulder_singular,
                            elbow: elbow_singular,
                            wrist: wrist_singular,
                        },
                    };
                    n += 1;
                }
            }
        }
        n
    }

    /// Whether some 2π-equivalent of `angle` lies within chain joint `k`'s limits.
    #[inline]
    fn admissible(&self, k: usize, angle: f64) -> bool {
        use std::f64::consts::TAU;
        let lim = &self.limits[k];
        if !lim.is_bounded() || lim.upper - lim.lower >= TAU {
            return true;
        }
        let lifted = angle + TAU * ((lim.lower - 1e-12 - angle) / TAU).ceil();
        lifted <= lim.upper + 1e-12
    }

    /// Maps each angle to a 2π-equivalent within the limits (nearest the seed, or zero) and
    /// pushes the solution(s), or drops it if a joint cannot be brought within its limits.
    fn push_within_limits(&self, sol: &IkSolution, options: &IkOptions, out: &mut Vec<IkSolution>) {
        if !options.all_turns {
            let mut q = [0.0; 6];
            for (k, slot) in q.iter_mut().enumerate() {
                match self.equivalent_within(k, sol.q[k], options) {
                    Some(v) => *slot = v,
                    None => return,
                }
            }
            out.push(IkSolution { q, ..*sol });
            return;
        }
        let mut choices: [[f64; 8]; 6] = [[0.0; 8]; 6];
        let mut counts = [0usize; 6];
        for k in 0..6 {
            let Some(first) = self.equivalent_within(k, sol.q[k], options) else {
                return;
            };
            // Every further turn within the limits, nearest first: first ± 2π, ± 4π, ...
            let lim = &self.limits[k];
            choices[k][0] = first;
            counts[k] = 1;
            for step in 1..8i32 {
                let offset = if step % 2 == 1 {
                    step / 2 + 1
                } else {
                    -(step / 2)
                };
                let cand = first + f64::from(offset) * std::f64::consts::TAU;
                if options.respect_limits && lim.contains(cand) && counts[k] < 8 {
                    choices[k][counts[k]] = cand.clamp(lim.lower, lim.upper);
                    counts[k] += 1;
                }
            }
        }
        let mut idx = [0usize; 6];
        loop {
            let q: [f64; 6] = std::array::from_fn(|k| choices[k][idx[k]]);
            out.push(IkSolution { q, ..*sol });
            // Odometer over the per-joint choices.
            let mut k = 0;
            while k < 6 {
                idx[k] += 1;
                if idx[k] < counts[k] {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
            if k == 6 {
                break;
            }
        }
    }

    /// The 2π-equivalent of `angle` nearest the seed's value (or zero) for chain joint `k`;
    /// with `respect_limits`, the nearest one within the limits, or `None` if there is none.
    #[inline]
    fn equivalent_within(&self, k: usize, angle: f64, options: &IkOptions) -> Option<f64> {
        use std::f64::consts::TAU;
        let reference = options.seed.map_or(0.0, |s| s[k]);
        let nearest = reference + crate::math::wrap_angle(angle - reference);
        if !options.respect_limits {
            return Some(nearest);
        }
        let lim = &self.limits[k];
        if lim.contains(nearest) {
            return Some(nearest.clamp(lim.lower, lim.upper));
        }
        // The nearest turn below or above that lies within the limits.
        let up = nearest + TAU * ((lim.lower - 1e-12 - nearest) / TAU).ceil();
        let down = nearest - TAU * ((nearest - lim.upper - 1e-12) / TAU).ceil();
        let ok = |v: f64| lim.contains(v).then_some(v.clamp(lim.lower, lim.upper));
        match (ok(up), ok(down)) {
            (Some(a), Some(b)) => Some(if (a - nearest).abs() <= (b - nearest).abs() {
                a
            } else {
                b
            }),
            (a, b) => a.or(b),
        }
    }

    /// Solves a few deterministic configurations and checks that the generating one comes back.
    fn self_check(&self, robot: &Robot) -> Result<()> {
        let mut q = robot.neutral();
        let options = IkOptions {
            respect_limits: false,
            ..IkOptions::default()
        };
        for s in 0..8 {
            for (k, &j) in self.chain.iter().enumerate() {
                let (lo, hi) = robot.joints()[j].limits.sampling_range(JointKind::Revolute);
                let frac = (0.37 + 0.123 * s as f64 + 0.211 * k as f64).fract();
                q[j] = lo + (hi - lo) * (0.1 + 0.8 * frac);
            }
            let target = crate::math::to_isometry(&robot.tcp_unchecked(&q));
            let sols = self.solve(&target, &options)?;
            let found = sols.iter().any(|sol| {
                let mut full = q.clone();
                for (k, &j) in self.chain.iter().enumerate() {
                    full[j] = sol.q[k];
                }
                let (dp, dr) = crate::math::pose_distance(
                    &crate::math::to_isometry(&robot.tcp_unchecked(&full)),
                    &target,
                );
                dp < 1e-7 * self.scale && dr < 1e-7
            });
            if !found {
                return Err(CoreError::NotAnalyticClass(
                    "the closed-form solution does not reproduce sample poses (self-check failed)"
                        .into(),
                ));
            }
        }
        Ok(())
    }
}

/// Squared distance between two chain configurations.
fn distance2(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The point of line (p1, u1) closest to line (p2, u2) (lines not parallel).
fn closest_point(
    p1: &Vector3<f64>,
    u1: &Vector3<f64>,
    p2: &Vector3<f64>,
    u2: &Vector3<f64>,
) -> Vector3<f64> {
    let r = p1 - p2;
    let b = u1.dot(u2);
    let d = u1.dot(&r);
    let e = u2.dot(&r);
    let denom = 1.0 - b * b;
    let s = (b * e - d) / denom;
    p1 + u1 * s
}
