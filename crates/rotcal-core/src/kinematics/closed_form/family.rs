//! The closed-form families and their detection from the screw axes.

use nalgebra::Vector3;

use super::screws::{Screws, STRUCTURE_TOL};

/// How the first three joints place the wrist centre of a spherical-wrist arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Positioning {
    /// Axes 2 and 3 are parallel (ortho-parallel arms: KUKA KR, ABB IRB, Fanuc, rotcal6).
    Parallel23,
    /// Axes 1 and 2 meet in a point (offset-free shoulders, the Panda seen from its flange).
    Intersecting12,
    /// Axes 1 and 2 are parallel (SCARA-like shoulders).
    Parallel12,
    /// Axes 2 and 3 meet in a point.
    Intersecting23,
    /// Axes 2 and 3 are skew (neither parallel nor meeting), whatever axis 1 does: the wrist
    /// centre by subproblem 5 (a quartic), up to four arm solutions.
    General,
}

/// A family of six-joint chains with a closed-form inverse by subproblem decomposition
/// (after IK-Geo, Elias & Wen 2022). Joint numbers are those of the solving direction; a chain
/// may also be solved from its tip (see [`super::ClosedFormIk::reversed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IkFamily {
    /// Axes 4, 5 and 6 meet in one point (spherical wrist), positioned by the first three
    /// joints as the variant says: up to 8 solutions.
    SphericalWrist(Positioning),
    /// Axes 2, 3 and 4 are parallel and axes 5 and 6 meet (Universal Robots UR3/5/10/16 and
    /// their e-series, with shoulder and wrist offsets): up to 8 solutions.
    ThreeParallel,
    /// Axes 1, 2 and 3 are parallel and axes 5 and 6 meet (a planar three-link shoulder, as
    /// EAIK's "three parallel, two intersecting" class): up to 8 solutions.
    ThreeParallelFirst,
    /// Axes 2, 3 and 4 are parallel and axes 5 and 6 are skew (an offset wrist): joints 1 and
    /// 5 by subproblem 6 (a quartic), up to 8 solutions.
    ThreeParallelOffset,
}

/// A structural condition of a family, for its name.
enum Condition {
    Meet(&'static [usize]),
    Parallel(&'static [usize]),
    Skew(&'static [usize]),
}

impl IkFamily {
    /// Every family. [`super::ClosedFormIk::new`] tries those without a quartic first (from
    /// the root, then from the tip), then those with one (see [`IkFamily::needs_quartic`]),
    /// each group in this order.
    pub const ALL: [IkFamily; 8] = [
        IkFamily::SphericalWrist(Positioning::Parallel23),
        IkFamily::ThreeParallel,
        IkFamily::SphericalWrist(Positioning::Intersecting12),
        IkFamily::SphericalWrist(Positioning::Parallel12),
        IkFamily::SphericalWrist(Positioning::Intersecting23),
        IkFamily::ThreeParallelFirst,
        IkFamily::SphericalWrist(Positioning::General),
        IkFamily::ThreeParallelOffset,
    ];

    /// Whether the family's solution goes through a quartic (subproblem 5 or 6) rather than
    /// only the one- and two-root subproblems 1–4.
    pub fn needs_quartic(&self) -> bool {
        matches!(
            self,
            IkFamily::SphericalWrist(Positioning::General) | IkFamily::ThreeParallelOffset
        )
    }

    /// Whether the family's solutions that lie on or beside a singularity are polished on the
    /// pose and dropped unless they meet it: the families whose subproblems accept tangent
    /// roots within a slack (a quartic's double roots, near-tangent subproblems 3 and 4).
    pub fn verifies_singular(&self) -> bool {
        matches!(
            self,
            IkFamily::SphericalWrist(Positioning::General)
                | IkFamily::ThreeParallelFirst
                | IkFamily::ThreeParallelOffset
        )
    }

    fn conditions(&self) -> Vec<Condition> {
        use Condition::{Meet, Parallel, Skew};
        match self {
            IkFamily::SphericalWrist(p) => vec![
                Meet(&[4, 5, 6]),
                match p {
                    Positioning::Parallel23 => Parallel(&[2, 3]),
                    Positioning::Intersecting12 => Meet(&[1, 2]),
                    Positioning::Parallel12 => Parallel(&[1, 2]),
                    Positioning::Intersecting23 => Meet(&[2, 3]),
                    Positioning::General => Skew(&[2, 3]),
                },
            ],
            IkFamily::ThreeParallel => vec![Parallel(&[2, 3, 4]), Meet(&[5, 6])],
            IkFamily::ThreeParallelFirst => vec![Parallel(&[1, 2, 3]), Meet(&[5, 6])],
            IkFamily::ThreeParallelOffset => vec![Parallel(&[2, 3, 4]), Skew(&[5, 6])],
        }
    }

    /// A readable name with the joint numbers of the chain (root to tip), e.g.
    /// "axes 4, 5, 6 meet (spherical wrist); axes 2 ∥ 3"; `reversed` renumbers for a chain
    /// solved from its tip.
    pub fn describe(&self, reversed: bool) -> String {
        let number = |k: usize| if reversed { 7 - k } else { k };
        let list = |axes: &[usize], sep: &str| {
            let mut v: Vec<usize> = axes.iter().map(|&k| number(k)).collect();
            v.sort_unstable();
            v.iter()
                .map(|k| k.to_string())
                .collect::<Vec<_>>()
                .join(sep)
        };
        let parts: Vec<String> = self
            .conditions()
            .iter()
            .map(|c| match c {
                Condition::Meet(a) if a.len() == 3 => {
                    let which = if reversed { "shoulder" } else { "wrist" };
                    format!("axes {} meet (spherical {which})", list(a, ", "))
                }
                Condition::Meet(a) => format!("axes {} meet", list(a, " and ")),
                Condition::Parallel(a) => format!("axes {} parallel", list(a, " ∥ ")),
                Condition::Skew(a) => format!("axes {} skew", list(a, " and ")),
            })
            .collect();
        parts.join("; ")
    }

    /// Checks the family's conditions on `s`: the special points on success, or the first
    /// failing condition.
    pub(super) fn detect(&self, s: &Screws) -> Result<Detected, String> {
        match self {
            IkFamily::SphericalWrist(p) => {
                let (centre, wrist_noise) = spherical_wrist(s)?;
                let (point, noise) = positioning(s, *p, &centre)?;
                Ok(Detected {
                    centre,
                    point,
                    noise: noise.max(wrist_noise),
                })
            }
            IkFamily::ThreeParallel => three_parallel(s),
            IkFamily::ThreeParallelFirst => three_parallel_first(s),
            IkFamily::ThreeParallelOffset => three_parallel_offset(s),
        }
    }
}

/// What detection found: the family's special points and how far the chain is from exact
/// structure (relative), so that noisy descriptions get their solutions polished.
#[derive(Debug, Clone, Copy)]
pub(super) struct Detected {
    /// Spherical wrist: the wrist centre; three parallel (either): where axes 5 and 6 meet;
    /// offset wrist: the point of axis 6.
    pub centre: Vector3<f64>,
    /// Where axes 1 and 2 (or 2 and 3) meet, for the positionings that have such a point.
    pub point: Vector3<f64>,
    /// Largest relative deviation from exact structure.
    pub noise: f64,
}

fn degrees(sine: f64) -> f64 {
    sine.clamp(0.0, 1.0).asin().to_degrees()
}

/// Axes 4, 5, 6 meet: the wrist centre and the deviation.
fn spherical_wrist(s: &Screws) -> Result<(Vector3<f64>, f64), String> {
    if s.parallel(3, 4) || s.parallel(4, 5) {
        return Err("spherical wrist: wrist axes 4 and 5, or 5 and 6, are parallel".into());
    }
    let c45 = s.meeting_point(3, 4).map_err(|m| {
        format!("spherical wrist: axes 4 and 5 do not meet (they miss by {m:.3e} m)")
    })?;
    let miss = s.distance_to_axis(5, &c45);
    if miss > STRUCTURE_TOL * s.scale {
        return Err(format!(
            "spherical wrist: axes 4, 5 and 6 do not meet in one point (axis 6 misses the wrist centre by {miss:.3e} m)"
        ));
    }
    Ok((c45, s.deviation_point(&c45, &[3, 4, 5])))
}

/// The positioning conditions of a spherical-wrist arm with wrist centre `c`.
fn positioning(
    s: &Screws,
    p: Positioning,
    c: &Vector3<f64>,
) -> Result<(Vector3<f64>, f64), String> {
    let tol = STRUCTURE_TOL * s.scale;
    let not_on = |k: usize, x: &Vector3<f64>, what: &str| {
        if s.distance_to_axis(k, x) < tol {
            Err(format!("{what} lies on axis {}", k + 1))
        } else {
            Ok(())
        }
    };
    match p {
        Positioning::Parallel23 => {
            if s.parallel(0, 1) {
                return Err("axes 1 and 2 are parallel".into());
            }
            if !s.parallel(1, 2) {
                return Err(format!(
                    "axes 2 and 3 are not parallel (angle {:.4}°)",
                    degrees(s.sine(1, 2))
                ));
            }
            if s.coincide(1, 2) {
                return Err("axes 2 and 3 coincide".into());
            }
            not_on(2, c, "the wrist centre")?;
            Ok((*c, s.deviation_parallel(&[(1, 2)])))
        }
        Positioning::Intersecting12 => {
            if s.parallel(0, 1) {
                return Err("axes 1 and 2 are parallel, so they do not meet in a point".into());
            }
            let o = s
                .meeting_point(0, 1)
                .map_err(|m| format!("axes 1 and 2 do not meet (they miss by {m:.3e} m)"))?;
            not_on(2, &o, "the meeting point of axes 1 and 2")?;
            not_on(2, c, "the wrist centre")?;
            if (c - o).norm() < tol {
                return Err("the wrist centre is where axes 1 and 2 meet".into());
            }
            Ok((o, s.deviation_point(&o, &[0, 1])))
        }
        Positioning::Parallel12 => {
            if !s.parallel(0, 1) {
                return Err(format!(
                    "axes 1 and 2 are not parallel (angle {:.4}°)",
                    degrees(s.sine(0, 1))
                ));
            }
            if s.coincide(0, 1) {
                return Err("axes 1 and 2 coincide".into());
            }
            if s.parallel(0, 2) {
                return Err("axes 1, 2 and 3 are all parallel".into());
            }
            not_on(2, c, "the wrist centre")?;
            Ok((*c, s.deviation_parallel(&[(0, 1)])))
        }
        Positioning::Intersecting23 => {
            if s.parallel(1, 2) {
                return Err("axes 2 and 3 are parallel, so they do not meet in a point".into());
            }
            let o = s
                .meeting_point(1, 2)
                .map_err(|m| format!("axes 2 and 3 do not meet (they miss by {m:.3e} m)"))?;
            not_on(0, &o, "the meeting point of axes 2 and 3")?;
            if (c - o).norm() < tol {
                return Err("the wrist centre is where axes 2 and 3 meet".into());
            }
            Ok((o, s.deviation_point(&o, &[1, 2])))
        }
        Positioning::General => {
            if s.parallel(1, 2) {
                return Err("axes 2 and 3 are parallel".into());
            }
            if s.meeting_point(1, 2).is_ok() {
                return Err("axes 2 and 3 meet".into());
            }
            if s.coincide(0, 1) {
                return Err("axes 1 and 2 coincide".into());
            }
            not_on(2, c, "the wrist centre")?;
            Ok((*c, 0.0))
        }
    }
}

/// Axes 2, 3, 4 parallel and axes 5, 6 meeting.
fn three_parallel(s: &Screws) -> Result<Detected, String> {
    for (i, j) in [(1, 2), (2, 3)] {
        if !s.parallel(i, j) {
            return Err(format!(
                "three parallel axes: axes {} and {} are not parallel (angle {:.4}°)",
                i + 1,
                j + 1,
                degrees(s.sine(i, j))
            ));
        }
    }
    if s.parallel(0, 1) {
        return Err("three parallel axes: axis 1 is parallel to axes 2–4".into());
    }
    if s.parallel(4, 1) {
        return Err("three parallel axes: axis 5 is parallel to axes 2–4".into());
    }
    if s.coincide(1, 2) || s.coincide(2, 3) {
        return Err("three parallel axes: two of axes 2, 3 and 4 coincide".into());
    }
    if s.parallel(4, 5) {
        return Err("three parallel axes: axes 5 and 6 are parallel".into());
    }
    let c = s.meeting_point(4, 5).map_err(|m| {
        format!("three parallel axes: axes 5 and 6 do not meet (they miss by {m:.3e} m)")
    })?;
    let noise = s
        .deviation_parallel(&[(1, 2), (2, 3)])
        .max(s.deviation_point(&c, &[4, 5]));
    Ok(Detected {
        centre: c,
        point: c,
        noise,
    })
}

/// Axes 1, 2, 3 parallel and axes 5, 6 meeting (off axis 4).
fn three_parallel_first(s: &Screws) -> Result<Detected, String> {
    let name = "axes 1 ∥ 2 ∥ 3";
    for (i, j) in [(0, 1), (1, 2)] {
        if !s.parallel(i, j) {
            return Err(format!(
                "{name}: axes {} and {} are not parallel (angle {:.4}°)",
                i + 1,
                j + 1,
                degrees(s.sine(i, j))
            ));
        }
    }
    if s.parallel(3, 0) {
        return Err(format!("{name}: axis 4 is parallel to axes 1–3"));
    }
    if s.coincide(0, 1) || s.coincide(1, 2) || s.coincide(0, 2) {
        return Err(format!("{name}: two of axes 1, 2 and 3 coincide"));
    }
    if s.parallel(4, 5) {
        return Err(format!("{name}: axes 5 and 6 are parallel"));
    }
    let c = s
        .meeting_point(4, 5)
        .map_err(|m| format!("{name}: axes 5 and 6 do not meet (they miss by {m:.3e} m)"))?;
    if s.distance_to_axis(3, &c) < STRUCTURE_TOL * s.scale {
        return Err(format!(
            "{name}: the point where axes 5 and 6 meet lies on axis 4"
        ));
    }
    let noise = s
        .deviation_parallel(&[(0, 1), (1, 2)])
        .max(s.deviation_point(&c, &[4, 5]));
    Ok(Detected {
        centre: c,
        point: c,
        noise,
    })
}

/// Axes 2, 3, 4 parallel and axes 5, 6 skew.
fn three_parallel_offset(s: &Screws) -> Result<Detected, String> {
    let name = "axes 2 ∥ 3 ∥ 4, offset wrist";
    for (i, j) in [(1, 2), (2, 3)] {
        if !s.parallel(i, j) {
            return Err(format!(
                "{name}: axes {} and {} are not parallel (angle {:.4}°)",
                i + 1,
                j + 1,
                degrees(s.sine(i, j))
            ));
        }
    }
    if s.parallel(0, 1) {
        return Err(format!("{name}: axis 1 is parallel to axes 2–4"));
    }
    if s.parallel(4, 1) {
        return Err(format!("{name}: axis 5 is parallel to axes 2–4"));
    }
    if s.coincide(1, 2) || s.coincide(2, 3) {
        return Err(format!("{name}: two of axes 2, 3 and 4 coincide"));
    }
    if s.parallel(4, 5) {
        return Err(format!("{name}: axes 5 and 6 are parallel"));
    }
    if s.meeting_point(4, 5).is_ok() {
        return Err(format!("{name}: axes 5 and 6 meet"));
    }
    Ok(Detected {
        centre: s.point[5],
        point: s.point[5],
        noise: s.deviation_parallel(&[(1, 2), (2, 3)]),
    })
}
