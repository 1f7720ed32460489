//! The rotational symmetries of a part, found from its dense surface samples at training.
//!
//! A rigid motion `g` (template frame) is a symmetry when it maps the sampled surface onto
//! itself: every moved sample lies as close to another sample as samples lie to each other.
//! The candidates are rotations about the samples' principal axes through their centroid
//! (any symmetry axis of a body passes through its centroid and is a principal axis, or lies
//! in a plane of equal principal moments):
//! - about an axis whose two perpendicular moments differ, only the half turn can be one;
//! - about an axis with equal perpendicular moments, turns of `2π/k` for `k` up to
//!   [`MAX_AXIS_ORDER`], and every angle (a continuous axis, as a disc or a shaft has);
//! - in a plane of equal moments, half turns about directions swept every degree;
//! - with all three moments equal, half, third and quarter turns about axes swept over the
//!   sphere (their products give the cubic and icosahedral groups).
//!
//! Each candidate is screened on 256 samples, then refined by a damped point-to-plane ICP
//! (the centroid and the axes carry sampling noise) and accepted on 512 samples: a mean
//! nearest-sample distance within [`MEAN_FACTOR`] times the samples' own spacing and at most
//! [`OUTLIER_SHARE`] of them farther than [`OUTLIER_FACTOR`] spacings. The accepted turns
//! generate the reported group. That tolerance decides near-symmetric parts: a feature that
//! breaks the symmetry over less than about 1 % of the surface (a small keyway) or by less
//! than about a sample spacing (a chamfer on one end) goes unseen, and the part reads as
//! symmetric; a ball is reported with one continuous axis.

use nalgebra::{
    Isometry3, Matrix3, Matrix6, Point3, Translation3, Unit, UnitQuaternion, Vector3, Vector6,
};

use super::kdtree::KdTree;

/// The largest order of a discrete symmetry axis that is searched.
pub const MAX_AXIS_ORDER: u32 = 12;
/// A refined motion's mean nearest-sample distance may be this many times the samples' own
/// mean nearest-neighbour spacing.
pub const MEAN_FACTOR: f64 = 1.5;
/// A moved sample farther than this many mean spacings from every sample is an outlier.
pub const OUTLIER_FACTOR: f64 = 4.0;
/// The largest share of outliers a symmetry may leave.
pub const OUTLIER_SHARE: f64 = 0.01;
/// The largest group listed (the icosahedral rotation group has 60 elements).
const MAX_GROUP: usize = 60;
/// Samples used to screen a candidate.
const SCREEN_POINTS: usize = 256;
/// Samples used to refine and accept one.
const CHECK_POINTS: usize = 512;
/// Point-to-plane ICP iterations of a refinement (at most).
const REFINE_ITERATIONS: usize = 8;
/// Moments closer than this share of the largest are equal.
const EQUAL_MOMENTS: f64 = 0.05;
/// Angles (fractions of a turn) that all pass about a continuous axis.
const CONTINUOUS_TURNS: [f64; 3] = [0.1373, 0.3719, 0.6180];
/// Two group elements whose rotations differ by less than this are the same, rad (distinct
/// elements of a group with axes of order at most [`MAX_AXIS_ORDER`] differ by 30° or more).
const SAME_ANGLE: f64 = 0.2;
/// Sweep directions closer than this (cosine) to a found generator's axis are skipped.
const SAME_AXIS_COS: f64 = 0.985;
/// Directions swept over a sphere when all three moments are equal.
const SPHERE_AXES: usize = 300;

/// The rotational symmetries of a part (template frame).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Symmetry {
    /// The rigid motions that map the part onto itself, identity excluded. With a
    /// continuous [`Symmetry::axis`], the rotations about it are not listed: at most one
    /// half turn that reverses the axis is.
    pub elements: Vec<Isometry3<f64>>,
    /// A line the part is symmetric about at every angle: a point on it and its unit
    /// direction.
    pub axis: Option<(Point3<f64>, Vector3<f64>)>,
}

impl Symmetry {
    /// `true` when the part has no symmetry.
    pub fn is_none(&self) -> bool {
        self.elements.is_empty() && self.axis.is_none()
    }

    /// Whether `a` and `b` (camera ← template) place the part identically up to a symmetry,
    /// within `angle` rad and `distance` m.
    pub fn equivalent(
        &self,
        a: &Isometry3<f64>,
        b: &Isometry3<f64>,
        angle: f64,
        distance: f64,
    ) -> bool {
        let close = |p: &Isometry3<f64>| {
            let (d, w) = rotcal_core::math::pose_distance(p, b);
            d <= distance && w <= angle
        };
        if let Some((point, dir)) = &self.axis {
            let (pa, pb) = (a * point, b * point);
            let (da, db) = (a * dir, b * dir);
            let dot = da.dot(&db);
            let flip = !self.elements.is_empty() && -dot >= angle.cos();
            return (pa - pb).norm() <= distance && (dot >= angle.cos() || flip);
        }
        close(a) || self.elements.iter().any(|g| close(&(a * g)))
    }
}

/// The symmetries of the surface sampled by `samples` with unit `normals`, with `tree` built
/// over the samples. Too few samples (under 64), normals that do not pair with the samples or
/// non-finite values give no symmetry.
pub fn detect(samples: &[Point3<f64>], normals: &[Vector3<f64>], tree: &KdTree) -> Symmetry {
    let finite = samples
        .iter()
        .all(|p| p.coords.iter().all(|v| v.is_finite()))
        && normals.iter().all(|n| n.iter().all(|v| v.is_finite()));
    if samples.len() < 64
        || normals.len() != samples.len()
        || tree.len() != samples.len()
        || !finite
    {
        return Symmetry::default();
    }
    let screen = stride(samples, SCREEN_POINTS, 0);
    let check = stride(samples, CHECK_POINTS, 1);
    let mut knn = Vec::with_capacity(2);
    let spacing = check
        .iter()
        .map(|p| {
            tree.knn(p, 2, &mut knn);
            knn.last().map_or(0.0, |e| e.1.sqrt())
        })
        .sum::<f64>()
        / check.len() as f64;
    if spacing <= 0.0 {
        return Symmetry::default();
    }
    let n = samples.len() as f64;
    let centre = Point3::from(samples.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n);
    let mut cov = Matrix3::zeros();
    for p in samples {
        let d = p - centre;
        cov += d * d.transpose();
    }
    let eig = (cov / n).symmetric_eigen();
    let moments = eig.eigenvalues;
    let axes: [Vector3<f64>; 3] = std::array::from_fn(|i| eig.eigenvectors.column(i).into());
    let largest = moments.amax().max(f64::MIN_POSITIVE);
    let equal = |i: usize, j: usize| (moments[i] - moments[j]).abs() <= EQUAL_MOMENTS * largest;
    let finder = Finder {
        samples,
        normals,
        tree,
        screen: &screen,
        check: &check,
        centre,
        spacing,
        screen_gate: (4.0 * spacing).max(0.03 * largest.sqrt()),
    };
    let mut generators = Vec::new();
    if equal(0, 1) && equal(1, 2) {
        if let Some(axis) = finder.continuous_axis(&axes[0]) {
            // A ball: reported with one continuous axis.
            return finder.group(Vec::new(), Some(axis));
        }
        for dir in super::template::sphere_directions(2 * SPHERE_AXES) {
            let known = generators.iter().any(|g: &Isometry3<f64>| {
                g.rotation
                    .axis()
                    .is_some_and(|a| a.dot(&dir).abs() > SAME_AXIS_COS)
            });
            if dir.z < 0.0 || known {
                continue;
            }
            for k in (2..=4).rev() {
                if let Some(g) = finder.turn(&dir, k) {
                    generators.push(g);
                    break;
                }
            }
        }
        return finder.group(generators, None);
    }
    let mut continuous = None;
    // An axis whose perpendicular moments are equal (at most one when not all three are).
    match (0..3).find(|&i| equal((i + 1) % 3, (i + 2) % 3)) {
        None => generators.extend(axes.iter().filter_map(|a| finder.turn(a, 2))),
        Some(i) => {
            continuous = finder.continuous_axis(&axes[i]);
            if continuous.is_none() {
                generators.extend(
                    (2..=MAX_AXIS_ORDER)
                        .rev()
                        .find_map(|k| finder.turn(&axes[i], k)),
                );
            }
            // Half turns about the directions of the plane of equal moments.
            let (u, v) = (axes[(i + 1) % 3], axes[(i + 2) % 3]);
            generators.extend((0..180).find_map(|step| {
                let a = f64::from(step).to_radians();
                finder.turn(&(u * a.cos() + v * a.sin()), 2)
            }));
        }
    }
    if let Some((_, dir)) = continuous {
        // Only a motion that reverses the axis adds to the rotations about it.
        generators.retain(|g| (g * dir).dot(&dir) < 0.0);
    }
    finder.group(generators, continuous)
}

/// Every `len / count`-th sample from `offset`, at most `count` of them.
fn stride(samples: &[Point3<f64>], count: usize, offset: usize) -> Vec<Point3<f64>> {
    let step = (samples.len() / count).max(1);
    samples
        .iter()
        .skip(offset.min(step - 1))
        .step_by(step)
        .take(count)
        .copied()
        .collect()
}

/// Screens, refines and accepts candidate rotations.
struct Finder<'a> {
    samples: &'a [Point3<f64>],
    normals: &'a [Vector3<f64>],
    tree: &'a KdTree,
    screen: &'a [Point3<f64>],
    check: &'a [Point3<f64>],
    centre: Point3<f64>,
    spacing: f64,
    /// The distance from the samples that nine in ten moved screening samples must stay
    /// within (the centroid's and the axes' sampling noise moves an exact symmetry by about
    /// this much).
    screen_gate: f64,
}

impl Finder<'_> {
    /// The line along `dir` (refined) about which every angle is a symmetry (checked at
    /// [`CONTINUOUS_TURNS`]), if there is one.
    fn continuous_axis(&self, dir: &Vector3<f64>) -> Option<(Point3<f64>, Vector3<f64>)> {
        let mut last = None;
        for t in CONTINUOUS_TURNS {
            last = Some(self.rotation(dir, t * std::f64::consts::TAU)?);
        }
        let g = last?;
        let axis = g.rotation.axis()?;
        let axis = if axis.dot(dir) < 0.0 { -axis } else { axis };
        Some((self.fixed_point(&g, &axis), axis.into_inner()))
    }

    /// The turn of `2π/k` about `dir`, refined and snapped to exactly `2π/k` about the refined
    /// axis, if it is a symmetry and stays a `1/k` turn.
    fn turn(&self, dir: &Vector3<f64>, k: u32) -> Option<Isometry3<f64>> {
        let angle = std::f64::consts::TAU / k as f64;
        let g = self.rotation(dir, angle)?;
        let (axis, refined) = g.rotation.axis_angle()?;
        if (refined - angle).abs() >= 0.25 * angle {
            return None;
        }
        // A second refinement from the snapped turn converges where the first, started from
        // an axis a few degrees off, stopped short.
        let g = self.refine(self.snapped(&g, axis, angle))?;
        let (axis, _) = g.rotation.axis_angle()?;
        Some(self.snapped(&g, axis, angle))
    }

    /// The rotation by exactly `angle` about `axis`, on the line `g` turns about nearest the
    /// centroid (`g` carries the refinement's noise: a screw part, an angle off by a little).
    fn snapped(&self, g: &Isometry3<f64>, axis: Unit<Vector3<f64>>, angle: f64) -> Isometry3<f64> {
        let fixed = self.fixed_point(g, &axis);
        let rot = UnitQuaternion::from_axis_angle(&axis, angle);
        Isometry3::from_parts(Translation3::from(fixed - rot * fixed), rot)
    }

    /// The point nearest the centroid on the line `g` turns about (`axis`, its rotation's
    /// axis), ignoring `g`'s screw part along it.
    fn fixed_point(&self, g: &Isometry3<f64>, axis: &Unit<Vector3<f64>>) -> Point3<f64> {
        let i_r = Matrix3::identity() - g.rotation.to_rotation_matrix().into_inner();
        let c = self.centre.coords;
        let t = g.translation.vector;
        let b = t - axis.into_inner() * t.dot(axis) - i_r * c;
        Point3::from(i_r.pseudo_inverse(1e-9).map_or(c, |p| c + p * b))
    }

    /// The rotation by `angle` about the line through the centroid along `dir`, refined, if
    /// it is a symmetry that has not slid back to the identity.
    fn rotation(&self, dir: &Vector3<f64>, angle: f64) -> Option<Isometry3<f64>> {
        let rot = UnitQuaternion::from_axis_angle(&Unit::new_normalize(*dir), angle);
        let c = self.centre.coords;
        let start = Isometry3::from_parts(Translation3::from(c - rot * c), rot);
        // Screening: at most a tenth of the screening samples beyond the gate, stopping at
        // the first sample over that share (most candidates fail within a few dozen).
        let allowed = self.screen.len() / 10;
        let gate2 = self.screen_gate * self.screen_gate;
        let mut far = 0;
        for p in self.screen {
            if self.tree.nearest_within(&(start * p), gate2).is_none() {
                far += 1;
                if far > allowed {
                    return None;
                }
            }
        }
        let g = self.refine(start)?;
        let (mut sum, mut far) = (0.0, 0usize);
        for p in self.check {
            let e = self.distance(&(g * p));
            sum += e;
            far += usize::from(e > OUTLIER_FACTOR * self.spacing);
        }
        let n = self.check.len() as f64;
        let symmetric = sum / n <= MEAN_FACTOR * self.spacing && far as f64 <= OUTLIER_SHARE * n;
        (symmetric && turn_angle(&g.rotation) > 0.5 * angle.min(std::f64::consts::TAU - angle))
            .then_some(g)
    }

    /// The group `generators` generate, each element refined again (a product carries the
    /// errors of its factors).
    fn group(
        &self,
        generators: Vec<Isometry3<f64>>,
        axis: Option<(Point3<f64>, Vector3<f64>)>,
    ) -> Symmetry {
        let mut s = closure(generators, axis);
        for g in &mut s.elements {
            *g = self.refine(*g).unwrap_or(*g);
        }
        s
    }

    /// Damped point-to-plane ICP of the check samples onto all samples from `start`: the
    /// damping leaves a free motion (the turn about a continuous axis) where it is instead
    /// of failing on it. `None` when too few samples pair up.
    fn refine(&self, start: Isometry3<f64>) -> Option<Isometry3<f64>> {
        let mut g = start;
        let gate = (6.0 * self.spacing).max(self.screen_gate);
        for _ in 0..REFINE_ITERATIONS {
            let mut h = Matrix6::<f64>::zeros();
            let mut b = Vector6::<f64>::zeros();
            let mut count = 0;
            for p in self.check {
                let q = g * p;
                let Some((i, _)) = self.tree.nearest_within(&q, gate * gate) else {
                    continue;
                };
                let n = self.normals[i];
                let a = q.coords.cross(&n);
                let j = Vector6::new(a.x, a.y, a.z, n.x, n.y, n.z);
                h += j * j.transpose();
                b += j * n.dot(&(q - self.samples[i]));
                count += 1;
            }
            if count < self.check.len() / 2 {
                return None;
            }
            h += Matrix6::identity() * (1e-9 * h.trace()).max(f64::MIN_POSITIVE);
            let x = h.cholesky()?.solve(&(-b));
            let (w, v) = (x.fixed_rows::<3>(0), x.fixed_rows::<3>(3));
            g = Isometry3::from_parts(
                Translation3::from(v.into_owned()),
                UnitQuaternion::from_scaled_axis(w.into_owned()),
            ) * g;
            if w.norm() + v.norm() < 1e-10 {
                break;
            }
        }
        Some(g)
    }

    /// The distance from `q` to the nearest sample.
    fn distance(&self, q: &Point3<f64>) -> f64 {
        self.tree
            .nearest(q)
            .map_or(f64::INFINITY, |(_, d2)| d2.sqrt())
    }
}

/// The group generated by `generators` (identity excluded), at most [`MAX_GROUP`] elements.
fn closure(generators: Vec<Isometry3<f64>>, axis: Option<(Point3<f64>, Vector3<f64>)>) -> Symmetry {
    let same = |a: &Isometry3<f64>, b: &Isometry3<f64>| {
        turn_angle(&(a.rotation.inverse() * b.rotation)) < SAME_ANGLE
    };
    let mut group = vec![Isometry3::identity()];
    let mut fresh = generators;
    while let Some(g) = fresh.pop() {
        if group.len() >= MAX_GROUP || group.iter().any(|h| same(h, &g)) {
            continue;
        }
        group.push(g);
        fresh.extend(group.iter().flat_map(|h| [h * g, g * h]));
    }
    group.remove(0);
    group.sort_by(|a, b| turn_angle(&a.rotation).total_cmp(&turn_angle(&b.rotation)));
    Symmetry {
        elements: group,
        axis,
    }
}

/// The angle a rotation turns by, in `[0, π]`, whichever sign its quaternion has.
fn turn_angle(r: &UnitQuaternion<f64>) -> f64 {
    2.0 * r.imag().norm().atan2(r.w.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn turn(axis: [f64; 3], angle: f64) -> Isometry3<f64> {
        let a = Unit::new_normalize(Vector3::from(axis));
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&a, angle),
        )
    }

    #[test]
    fn bad_samples_give_no_symmetry() {
        let ring: Vec<Point3<f64>> = (0..200)
            .map(|i| {
                let a = f64::from(i) * 0.0314;
                Point3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let up = vec![Vector3::z(); ring.len()];
        let tree = KdTree::new(&ring);
        assert!(detect(&ring[..10], &up[..10], &KdTree::new(&ring[..10])).is_none());
        assert!(detect(&ring, &up[..5], &tree).is_none());
        assert!(detect(&ring[..100], &up[..100], &tree).is_none());
        for bad in [f64::NAN, f64::INFINITY, -f64::INFINITY] {
            let mut points = ring.clone();
            points[7].x = bad;
            assert!(detect(&points, &up, &tree).is_none());
            let mut normals = up.clone();
            normals[3].y = bad;
            assert!(detect(&ring, &normals, &tree).is_none());
        }
    }

    #[test]
    fn closure_generates_the_rotation_groups() {
        let q = std::f64::consts::FRAC_PI_2;
        let third = std::f64::consts::TAU / 3.0;
        let cases = [
            (vec![turn([0.0, 0.0, 1.0], q)], 3),
            (
                vec![turn([0.0, 0.0, 1.0], q), turn([1.0, 0.0, 0.0], 2.0 * q)],
                7,
            ),
            (
                vec![turn([0.0, 0.0, 1.0], q), turn([1.0, 1.0, 1.0], third)],
                23,
            ),
            (
                vec![turn([0.0, 0.0, 1.0], 2.0 * q), turn([1.0, 1.0, 1.0], third)],
                11,
            ),
        ];
        for (generators, expected) in cases {
            assert_eq!(closure(generators, None).elements.len(), expected);
        }
    }
}
