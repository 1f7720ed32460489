//! Closed-form inverse kinematics of six-joint arms by subproblem decomposition (Paden–Kahan
//! subproblems, organised as in IK-Geo, Elias & Wen 2022).
//!
//! The solver works on the screw axes of the zero configuration, read off the model itself, so
//! it needs no hand-entered parameters and is independent of how the description places its
//! frames (modified or standard D-H, URDF). [`ClosedFormIk::new`] detects the family of the
//! TCP chain ([`IkFamily`]) from the root or, with the chain inverted, from the tip:
//!
//! - a spherical wrist (axes 4, 5, 6 meet) positioned by axes 2 ∥ 3 (ortho-parallel arms:
//!   rotcal6, KUKA KR, ABB IRB, Fanuc, Stäubli), by axes 1 and 2 meeting, by axes 1 ∥ 2, by
//!   axes 2 and 3 meeting, or by skew axes 2 and 3 with no special structure (subproblem 5, a
//!   quartic; and the same from the tip: spherical shoulders such as a Panda with one joint
//!   fixed);
//! - three parallel axes 2 ∥ 3 ∥ 4 with axes 5 and 6 meeting (the UR family, shoulder and
//!   wrist offsets included), or with axes 5 and 6 skew (an offset wrist: subproblem 6, a
//!   quartic);
//! - three parallel axes 1 ∥ 2 ∥ 3 with axes 5 and 6 meeting.
//!
//! These are the 6R families EAIK (Ostermeier et al. 2024) solves analytically. Every family
//! has at most eight solutions: three two-way subproblems, or a quartic's four roots and one
//! two-way subproblem. Detection tolerates the rounding of real descriptions (see
//! [`STRUCTURE_TOL`](screws)); a chain that fits only within the tolerance has its solutions
//! polished by Newton steps on its exact screws. A chain outside every family gets an error
//! that names, for each family, the condition that failed; the numeric solver stays the
//! fallback. The constructor then verifies itself on sample configurations. (The closed form
//! solves the idealised chain: for a chain off by a deviation `δ`, a pair of solutions within
//! about `√δ` of merging may have no counterpart there and be missed.)
//!
//! At a singularity a subproblem loses its isolated roots: the free angle takes its value from
//! the seed (or zero) and the solution is flagged ([`Singularity`]). The newer families (those
//! of [`IkFamily::verifies_singular`]) accept near-tangent and double roots, which rounding
//! leaves off by about `√ε`, and polish and verify the solutions flagged singular.

mod batch;
mod family;
mod parallel;
mod parallel_first;
mod parallel_offset;
mod polish;
mod screws;
mod spherical;
mod spherical_general;

use nalgebra::{Isometry3, IsometryMatrix3, Rotation3, Vector3};

use super::subproblems::{cos_sin_equation, perp, rotation_angle};
use crate::error::{CoreError, Result};
use crate::math::to_matrix_isometry;
use crate::model::{JointKind, JointLimits, Robot};
pub(crate) use batch::ROTATION_TOLERANCE;
pub use batch::{BatchStart, MAX_SOLUTIONS};
pub use family::{IkFamily, Positioning};
use parallel::PlanarLinks;
use screws::Screws;
use spherical::distinct;

/// Structural deviation (relative) above which solutions are polished on the exact screws.
const POLISH_ABOVE: f64 = 1e-13;

/// Relative slack by which a two-root subproblem of the families that verify their singular
/// solutions ([`IkFamily::verifies_singular`]) may miss reachability and still give its
/// tangent root: beside a singularity the subproblems before it leave errors of about `√ε`.
pub(super) const TANGENT_SLACK: f64 = 1e-7;

/// Pose residual (rotation in rad plus translation over the chain's scale) above which a
/// verified singular solution is dropped.
const VERIFIED_RESIDUAL: f64 = 1e-10;

/// A short label of a family for error messages.
fn family_label(family: IkFamily) -> &'static str {
    match family {
        IkFamily::SphericalWrist(Positioning::Parallel23) => "spherical wrist, axes 2 ∥ 3",
        IkFamily::SphericalWrist(Positioning::Intersecting12) => {
            "spherical wrist, axes 1 and 2 meeting"
        }
        IkFamily::SphericalWrist(Positioning::Parallel12) => "spherical wrist, axes 1 ∥ 2",
        IkFamily::SphericalWrist(Positioning::Intersecting23) => {
            "spherical wrist, axes 2 and 3 meeting"
        }
        IkFamily::SphericalWrist(Positioning::General) => "spherical wrist, axes 2 and 3 skew",
        IkFamily::ThreeParallel => "three parallel axes",
        IkFamily::ThreeParallelFirst => "axes 1 ∥ 2 ∥ 3 with axes 5 and 6 meeting",
        IkFamily::ThreeParallelOffset => "three parallel axes with an offset wrist",
    }
}

/// Which singularities a solution lies on. The names are those of an arm solved from its root;
/// for one solved from its tip (see [`ClosedFormIk::reversed`]) they refer to the subproblems in
/// the same order: first (shoulder), second (elbow), third (wrist).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Singularity {
    /// The first subproblem is degenerate: its two roots coincide (e.g. a UR wrist passing over
    /// the base; for the families solved through a quartic, two of its roots nearly do), or its
    /// joint is free and was taken from the seed (the wrist centre on axis 1).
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
    /// Shoulder root (front / back; 0–3, the quartic's root, for the families solved through
    /// one: [`IkFamily::needs_quartic`]).
    pub shoulder: u8,
    /// Elbow root (up / down).
    pub elbow: u8,
    /// Wrist root (flip / no flip).
    pub wrist: u8,
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Values of the six chain joints, in chain order (see [`ClosedFormIk::chain`]).
    pub q: [f64; 6],
    /// The branch the solution came from.
    pub branch: Branch,
    /// Singularities the solution lies on.
    pub singularity: Singularity,
}

/// Options of [`ClosedFormIk::solve`].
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

/// Closed-form IK of one robot: the family its TCP chain belongs to, with the geometry read off
/// the model at the zero configuration; see the module docs.
#[derive(Debug, Clone)]
pub struct ClosedFormIk {
    chain: [usize; 6],
    family: IkFamily,
    reversed: bool,
    /// The screws in solving order (reversed when solving from the tip).
    screws: Screws,
    /// The family's special point (wrist centre, or where axes 5 and 6 meet), zero configuration.
    centre: Vector3<f64>,
    /// Where axes 1 and 2 (or 2 and 3) meet, for the positionings that have such a point.
    point: Vector3<f64>,
    home_inverse: IsometryMatrix3<f64>,
    /// A unit vector perpendicular to the last solving axis, to read its joint angle from.
    reference_perp: Vector3<f64>,
    /// Joint limits in chain order.
    limits: [JointLimits; 6],
    /// Joint limits in solving order.
    solving_limits: [JointLimits; 6],
    /// Newton steps that polish each solution on the exact screws: 0 for a chain that fits its
    /// family exactly, 1–2 for one that fits only within the tolerance.
    polish_steps: u8,
    /// Axes 4 and 6 are parallel and axis 5 is perpendicular to them (exactly, to rounding):
    /// the second wrist solution is the first turned, `(q4 + π, −q5, q6 + π)`.
    euler_wrist: bool,
    /// The planar two-link arm of the families with consecutive parallel axes.
    planar: Option<PlanarLinks>,
}

impl ClosedFormIk {
    /// Reads the zero-configuration geometry of `robot`'s TCP chain and finds a family it
    /// belongs to (solved from the root or from the tip); [`CoreError::NotAnalyticClass`]
    /// lists, for every family, the condition that fails.
    pub fn new(robot: &Robot) -> Result<Self> {
        let not = |m: String| Err(CoreError::NotAnalyticClass(m));
        let chain = robot.chain();
        if let Some(c) = robot.coupling() {
            let mimics: Vec<String> = chain
                .iter()
                .filter(|&&j| c.is_mimic(j))
                .map(|&j| {
                    let leader = c.independent_joints()[c.coordinate(j)];
                    format!(
                        "'{}' follows '{}'",
                        robot.joints()[j].name,
                        robot.joints()[leader].name
                    )
                })
                .collect();
            if !mimics.is_empty() {
                return not(format!(
                    "the chain to the tip has mimic joints ({}): no closed-form family is \
                     detected on reduced coordinates; use the numeric solver (ik_numeric)",
                    mimics.join(", ")
                ));
            }
        }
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
        let forward = Screws { axis, point, scale };
        // No mimic joint on the chain: its joints are coordinates, in the same order.
        let coordinates = robot.chain_coordinates();
        let mut limits = [JointLimits::unbounded(); 6];
        for (k, &c) in coordinates.iter().enumerate() {
            limits[k] = robot.coordinate_limits()[c];
        }
        let mut reasons = Vec::new();
        let tries = [false, true].into_iter().flat_map(|quartic| {
            [false, true].into_iter().flat_map(move |reversed| {
                IkFamily::ALL
                    .into_iter()
                    .filter(move |f| f.needs_quartic() == quartic)
                    .map(move |f| (reversed, f))
            })
        });
        for (reversed, family) in tries {
            let screws = if reversed {
                forward.reversed()
            } else {
                forward
            };
            let found = match family.detect(&screws) {
                Ok(found) => found,
                Err(reason) => {
                    let from = if reversed {
                        "from the tip"
                    } else {
                        "from the root"
                    };
                    let line = format!("{} {from}: {reason}", family_label(family));
                    if !reasons.contains(&line) {
                        reasons.push(line);
                    }
                    continue;
                }
            };
            let last = screws.axis[5];
            let any = if last.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let solver = Self {
                chain: std::array::from_fn(|k| coordinates[k]),
                family,
                reversed,
                screws,
                centre: found.centre,
                point: found.point,
                home_inverse: home.inverse(),
                reference_perp: perp(&last, &any).normalize(),
                limits,
                solving_limits: if reversed {
                    std::array::from_fn(|k| limits[5 - k])
                } else {
                    limits
                },
                polish_steps: polish::polish_steps(found.noise, POLISH_ABOVE),
                euler_wrist: screws.axis[3].cross(&screws.axis[5]).norm() <= POLISH_ABOVE
                    && screws.axis[3].dot(&screws.axis[4]).abs() <= POLISH_ABOVE,
                planar: match family {
                    IkFamily::ThreeParallel | IkFamily::ThreeParallelOffset => {
                        Some(PlanarLinks::new(&screws, 1, &screws.point[3]))
                    }
                    IkFamily::ThreeParallelFirst => {
                        Some(PlanarLinks::new(&screws, 0, &screws.point[2]))
                    }
                    IkFamily::SphericalWrist(Positioning::Parallel23) => {
                        Some(PlanarLinks::new(&screws, 1, &found.centre))
                    }
                    IkFamily::SphericalWrist(_) => None,
                },
            };
            solver.self_check(robot)?;
            return Ok(solver);
        }
        not(format!(
            "no closed-form family fits the chain ({}); use the numeric solver",
            reasons.join("; ")
        ))
    }

    /// The family the chain was found to belong to.
    pub fn family(&self) -> IkFamily {
        self.family
    }

    /// Whether the chain is solved from its tip (the family's joint 1 is the chain's joint 6).
    pub fn reversed(&self) -> bool {
        self.reversed
    }

    /// The family as a readable name in the chain's own joint numbers, e.g.
    /// "axes 2 ∥ 3 ∥ 4 parallel; axes 5 and 6 meet".
    pub fn family_name(&self) -> String {
        self.family.describe(self.reversed)
    }

    /// The joint-vector indices (coordinates) of the six chain joints, in chain order (the
    /// indices in [`Robot::joints`] too when the robot has no mimic joints).
    pub fn chain(&self) -> &[usize; 6] {
        &self.chain
    }

    /// All solutions for the TCP pose `target` (world frame).
    pub fn solve(&self, target: &Isometry3<f64>, options: &IkOptions) -> Result<Vec<IkSolution>> {
        let mut out = Vec::with_capacity(8);
        self.solve_into(target, options, &mut out)?;
        Ok(out)
    }

    /// [`ClosedFormIk::solve`] into a reused vector (cleared first). Allocates only if
    /// `out` has too little capacity.
    pub fn solve_into(
        &self,
        target: &Isometry3<f64>,
        options: &IkOptions,
        out: &mut Vec<IkSolution>,
    ) -> Result<()> {
        crate::math::check_pose("IK target pose", target)?;
        self.solve_matrix_into(&to_matrix_isometry(target), options, out)
    }

    /// [`ClosedFormIk::solve_into`] for a target with a rotation matrix (orthonormal, as
    /// [`Rotation3`] promises; e.g. from [`crate::math::matrix_pose_from_row_major`]): the
    /// form the solver works in, so no conversion.
    pub fn solve_matrix_into(
        &self,
        target: &IsometryMatrix3<f64>,
        options: &IkOptions,
        out: &mut Vec<IkSolution>,
    ) -> Result<()> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !(finite(target.rotation.matrix().as_slice())
            && finite(target.translation.vector.as_slice()))
        {
            return Err(CoreError::InvalidArgument(
                "IK target pose has non-finite entries".into(),
            ));
        }
        if let Some(seed) = options.seed {
            crate::error::check_finite("IK seed value", seed)?;
        }
        out.clear();
        let mut g = target * self.home_inverse;
        let reversed_seed;
        let mut seed = options.seed;
        if self.reversed {
            g = g.inverse();
            reversed_seed = options.seed.map(reverse);
            seed = reversed_seed.as_ref();
        }
        let mut raw = [IkSolution {
            q: [0.0; 6],
            branch: Branch::default(),
            singularity: Singularity::default(),
        }; 8];
        let n = self.solve_raw(&g, seed, options.respect_limits, &mut raw);
        for sol in &mut raw[..n] {
            if sol.singularity.any() && self.family.verifies_singular() {
                // Also polishes on the exact screws, so it replaces the plain polish.
                if self.polish_singular(&g, &mut sol.q) > VERIFIED_RESIDUAL {
                    continue;
                }
            } else {
                self.polish(&g, &mut sol.q);
            }
            if self.reversed {
                sol.q = reverse(&sol.q);
            }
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

    /// Geometric solutions of `g = T · M⁻¹` (product of the six joint motions), in solving
    /// order. With `prune`, branches with a joint that has no 2π-equivalent within its limits
    /// are dropped early.
    fn solve_raw(
        &self,
        g: &IsometryMatrix3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        out: &mut [IkSolution; 8],
    ) -> usize {
        match self.family {
            IkFamily::SphericalWrist(p) => self.solve_spherical(p, g, seed, prune, out),
            IkFamily::ThreeParallel => self.solve_three_parallel(g, seed, prune, out),
            IkFamily::ThreeParallelFirst => self.solve_three_parallel_first(g, seed, prune, out),
            IkFamily::ThreeParallelOffset => self.solve_three_parallel_offset(g, seed, prune, out),
        }
    }

    /// Angles of joint 1 that keep the point `w` (the image of `c`) in the plane of motion
    /// that joint 2 (and joints parallel to it) keep `c` in: `u2 · Rot(u1, −θ)(w − p1) =
    /// u2 · (c − p1)`. Up to two roots, the count, and whether the shoulder is singular: the
    /// roots coincide, or joint 1 is free (`w` on axis 1: the seed's value, or zero, is used).
    fn first_joint_from_plane(
        &self,
        w: &Vector3<f64>,
        c: &Vector3<f64>,
        seed: Option<&[f64; 6]>,
    ) -> Option<([f64; 2], usize, bool)> {
        let [u1, u2, ..] = &self.screws.axis;
        let p1 = &self.screws.point[0];
        let scale = self.screws.scale;
        let v = w - p1;
        let v_par = u1 * u1.dot(&v);
        let v_perp = v - v_par;
        let a = u2.dot(&v_perp);
        let b = -u2.dot(&u1.cross(&v_perp));
        let rhs = u2.dot(&(c - p1)) - u2.dot(&v_par);
        if (a * a + b * b).sqrt() < 1e-9 * scale {
            if rhs.abs() > 1e-9 * scale {
                return None;
            }
            let s = seed.map_or(0.0, |s| s[0]);
            return Some(([s, s], 1, true));
        }
        let roots = cos_sin_equation(a, b, rhs, 1e-10)?;
        let count = distinct(&roots);
        Some((roots, count, count == 1))
    }

    /// The angle of the last solving joint from its rotation `r6`.
    #[inline]
    fn last_joint(&self, r6: &Rotation3<f64>) -> f64 {
        self.last_joint_from_image(&(r6 * self.reference_perp))
    }

    /// The angle of the last solving joint from the image `r6 · e` of its reference vector
    /// `e` (`reference_perp`): cheaper than forming `r6` when it is a product of rotations.
    #[inline]
    fn last_joint_from_image(&self, image: &Vector3<f64>) -> f64 {
        rotation_angle(&self.screws.axis[5], &self.reference_perp, image, 1e-12).unwrap_or(0.0)
    }

    /// Whether some 2π-equivalent of `angle` lies within the limits of solving joint `k`
    /// (always true without `prune`).
    #[inline]
    fn admissible(&self, k: usize, angle: f64, prune: bool) -> bool {
        use std::f64::consts::TAU;
        if !prune {
            return true;
        }
        let lim = &self.solving_limits[k];
        if !lim.is_bounded() || lim.upper - lim.lower >= TAU {
            return true;
        }
        let lifted = angle + TAU * crate::math::ceil_i64((lim.lower - 1e-12 - angle) / TAU) as f64;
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
    #[inline(always)]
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
                let (lo, hi) = robot.coordinate_limits()[j].sampling_range(JointKind::Revolute);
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
                dp < 1e-7 * self.screws.scale && dr < 1e-7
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

/// A chain configuration in reversed order.
#[inline]
fn reverse(q: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|k| q[5 - k])
}
