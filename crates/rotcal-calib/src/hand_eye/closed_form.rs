//! The closed-form `AX = XB` solvers.

use nalgebra::{
    Isometry3, Matrix3, Matrix4, Quaternion, SMatrix, SVector, SymmetricEigen, Translation3,
    UnitQuaternion, Vector3, Vector4,
};
use rotcal_core::math::skew;

use super::Motion;

/// The motions a closed form reads, streamed (each form passes over them once or twice):
/// a slice's or [`super::pair_motions`]' iterator.
pub(super) trait Motions: Iterator<Item = Motion> + Clone {}
impl<I: Iterator<Item = Motion> + Clone> Motions for I {}
use crate::error::{CalibError, Result};

const WHAT: &str = "hand-eye calibration";

fn degenerate(reason: &str) -> CalibError {
    CalibError::Degenerate {
        what: WHAT,
        reason: reason.into(),
    }
}

/// Least-squares translation for a known rotation: `(R_A − I) t = R t_B − t_A`.
fn translation(motions: impl Motions, r: &UnitQuaternion<f64>) -> Result<Vector3<f64>> {
    let mut n = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for m in motions {
        let ra = m.a.rotation.to_rotation_matrix().into_inner() - Matrix3::identity();
        let b = r * m.b.translation.vector - m.a.translation.vector;
        n += ra.transpose() * ra;
        rhs += ra.transpose() * b;
    }
    n.cholesky()
        .map(|c| c.solve(&rhs))
        .ok_or_else(|| degenerate("the translation is undetermined (parallel rotation axes)"))
}

fn with_translation(motions: impl Motions, r: UnitQuaternion<f64>) -> Result<Isometry3<f64>> {
    let t = translation(motions, &r)?;
    Ok(Isometry3::from_parts(Translation3::from(t), r))
}

/// Below this `|cos(θ/2)|` (rotations within about 1.1° of a half turn) the sign of a motion's
/// quaternion, and so of its axis in the Tsai–Lenz and Daniilidis forms, is set by rounding
/// and noise: those forms leave such motions out.
const HALF_TURN_MARGIN: f64 = 1e-2;

/// Whether a motion turns by about half a turn on either side ([`HALF_TURN_MARGIN`]).
fn near_half_turn(m: &Motion) -> bool {
    m.a.rotation.w.abs() < HALF_TURN_MARGIN || m.b.rotation.w.abs() < HALF_TURN_MARGIN
}

/// Counts the motions a sign-sensitive form leaves out ([`near_half_turn`]) while it reads
/// them in its own pass (no second pass over streamed motions).
#[derive(Default)]
struct HalfTurns {
    seen: usize,
    left_out: usize,
}

impl HalfTurns {
    /// Whether the form may use `m` (counted either way).
    fn keep(&mut self, m: &Motion) -> bool {
        self.seen += 1;
        let near = near_half_turn(m);
        self.left_out += usize::from(near);
        !near
    }

    /// An error when the half turns left fewer than 2 usable motions while some were given.
    fn check(&self, form: &str) -> Result<()> {
        if self.left_out > 0 && self.seen - self.left_out < 2 {
            return Err(degenerate(&format!(
                "{} of {} motions rotate by about 180 degrees, where {form} cannot tell the \
                 sign of their axes, and fewer than 2 others remain: use park_martin, horaud or \
                 andreff, or poses whose relative rotations are not half turns",
                self.left_out, self.seen
            )));
        }
        Ok(())
    }
}

/// Tsai–Lenz: with `P = 2 sin(θ/2) n`, `[P_A + P_B]× c = P_B − P_A` for
/// `c = tan(θ_X/2) n_X` (Cayley's relation between `P_A = R_X P_B` and `P_B`). Motions of
/// about half a turn are left out (their `P` has no reliable sign).
pub(super) fn tsai_lenz(motions: impl Motions) -> Result<Isometry3<f64>> {
    let mut n = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    let mut half_turns = HalfTurns::default();
    for m in motions.clone().filter(|m| half_turns.keep(m)) {
        let pa = modified_rodrigues(&m.a.rotation);
        let pb = modified_rodrigues(&m.b.rotation);
        let s = skew(&(pa + pb));
        n += s.transpose() * s;
        rhs += s.transpose() * (pb - pa);
    }
    half_turns.check("Tsai-Lenz")?;
    let c = n
        .cholesky()
        .map(|ch| ch.solve(&rhs))
        .ok_or_else(|| degenerate("the rotation is undetermined (parallel rotation axes)"))?;
    let norm = c.norm();
    let r = if norm > 0.0 {
        UnitQuaternion::from_scaled_axis(c * (2.0 * norm.atan() / norm))
    } else {
        UnitQuaternion::identity()
    };
    with_translation(motions, r)
}

/// `2 sin(θ/2) n` of a rotation (the vector part of its quaternion, doubled, w >= 0).
fn modified_rodrigues(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let v = q.imag() * 2.0;
    if q.w < 0.0 {
        -v
    } else {
        v
    }
}

/// Park–Martin: `R_X = (MᵀM)^(-1/2) Mᵀ` with `M = Σ β αᵀ` (α, β the rotation vectors of A
/// and B), computed as the orthogonal Procrustes solution `V Uᵀ` of `M = U Σ Vᵀ`.
pub(super) fn park_martin(motions: impl Motions) -> Result<Isometry3<f64>> {
    let mut m = Matrix3::zeros();
    for mo in motions.clone() {
        let alpha = mo.a.rotation.scaled_axis();
        let beta = mo.b.rotation.scaled_axis();
        m += beta * alpha.transpose();
    }
    // α = R_X β: the Kabsch rotation of the correlation Σ α βᵀ = Mᵀ.
    let rot = crate::procrustes::kabsch_rotation(&m.transpose())
        .ok_or_else(|| degenerate("the rotation is undetermined (parallel rotation axes)"))?;
    with_translation(motions, UnitQuaternion::from_rotation_matrix(&rot))
}

/// Daniilidis: for unit dual quaternions `a = q_A + ε q'_A`, `b`, the unknown `x = q + ε q'`
/// satisfies (with equal scalar parts of a and b) `(a − b) q₀ + [a + b]× q = 0` and
/// `(a' − b') q₀ + [a' + b']× q + (a − b) q'₀ + [a + b]× q' = 0` (vector parts). The stacked
/// 6 x 8 blocks have a two-dimensional null space `λ₁ v₁ + λ₂ v₂`; the unit conditions
/// `|q| = 1`, `q · q' = 0` fix λ. Motions of about half a turn are left out (the relative sign
/// of their quaternions is set by rounding).
pub(super) fn daniilidis(motions: impl Motions) -> Result<Isometry3<f64>> {
    let mut tt = SMatrix::<f64, 8, 8>::zeros();
    let mut half_turns = HalfTurns::default();
    for m in motions.filter(|m| half_turns.keep(m)) {
        let qa = m.a.rotation.into_inner();
        let mut qb = m.b.rotation.into_inner();
        if qa.w * qb.w < 0.0 {
            qb = -qb;
        }
        let ta = Quaternion::from_imag(m.a.translation.vector);
        let tb = Quaternion::from_imag(m.b.translation.vector);
        let da = ta * qa * 0.5;
        let db = tb * qb * 0.5;
        let (a, b) = (qa.imag(), qb.imag());
        let (ad, bd) = (da.imag(), db.imag());
        let mut s = SMatrix::<f64, 6, 8>::zeros();
        s.fixed_view_mut::<3, 1>(0, 0).copy_from(&(a - b));
        s.fixed_view_mut::<3, 3>(0, 1).copy_from(&skew(&(a + b)));
        s.fixed_view_mut::<3, 1>(3, 0).copy_from(&(ad - bd));
        s.fixed_view_mut::<3, 3>(3, 1).copy_from(&skew(&(ad + bd)));
        s.fixed_view_mut::<3, 1>(3, 4).copy_from(&(a - b));
        s.fixed_view_mut::<3, 3>(3, 5).copy_from(&skew(&(a + b)));
        tt += s.transpose() * s;
    }
    half_turns.check("Daniilidis")?;
    let eig = SymmetricEigen::new(tt);
    let mut order: Vec<usize> = (0..8).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let scale = eig.eigenvalues.max().max(f64::MIN_POSITIVE);
    if eig.eigenvalues[order[2]] <= 1e-12 * scale {
        return Err(degenerate(
            "the dual-quaternion system has more than a 2-D null space",
        ));
    }
    let v1 = eig.eigenvectors.column(order[0]).into_owned();
    let v2 = eig.eigenvectors.column(order[1]).into_owned();
    let (u1, w1) = (
        v1.fixed_rows::<4>(0).into_owned(),
        v1.fixed_rows::<4>(4).into_owned(),
    );
    let (u2, w2) = (
        v2.fixed_rows::<4>(0).into_owned(),
        v2.fixed_rows::<4>(4).into_owned(),
    );
    // q · q' = 0: (λ₁, λ₂) Q (λ₁, λ₂)ᵀ = 0 with Q symmetric 2 x 2.
    let qa = u1.dot(&w1);
    let qb = 0.5 * (u1.dot(&w2) + u2.dot(&w1));
    let qc = u2.dot(&w2);
    let sym = nalgebra::Matrix2::new(qa, qb, qb, qc);
    let e = SymmetricEigen::new(sym);
    let (mu1, mu2) = (e.eigenvalues[0], e.eigenvalues[1]);
    let (e1, e2) = (
        e.eigenvectors.column(0).into_owned(),
        e.eigenvectors.column(1).into_owned(),
    );
    let candidates: Vec<nalgebra::Vector2<f64>> = if mu1 * mu2 < 0.0 {
        // μ₁ x² + μ₂ y² = 0 in the eigenbasis.
        let r = (-mu1 / mu2).abs().sqrt();
        vec![e1 + e2 * r, e1 - e2 * r]
    } else if mu1.abs() < mu2.abs() {
        vec![e1]
    } else {
        vec![e2]
    };
    let mut best: Option<(f64, Vector4<f64>, Vector4<f64>)> = None;
    for l in candidates {
        let q = u1 * l[0] + u2 * l[1];
        let qd = w1 * l[0] + w2 * l[1];
        let norm = q.norm();
        if best.as_ref().is_none_or(|(n, _, _)| norm > *n) {
            best = Some((norm, q, qd));
        }
    }
    let (norm, q, qd) = best.ok_or_else(|| degenerate("no unit dual quaternion"))?;
    if norm <= 1e-12 {
        return Err(degenerate("no unit dual quaternion"));
    }
    let (q, qd) = (q / norm, qd / norm);
    let real = Quaternion::new(q[0], q[1], q[2], q[3]);
    let dual = Quaternion::new(qd[0], qd[1], qd[2], qd[3]);
    let t = (dual * real.conjugate() * 2.0).imag();
    Ok(Isometry3::from_parts(
        Translation3::from(t),
        UnitQuaternion::new_normalize(real),
    ))
}

/// The motions as OpenCV's `calibrateHandEye` pairs them (`Hgij = Hgⱼ⁻¹ Hgᵢ`,
/// `Hcij = Hcⱼ Hcᵢ⁻¹`): the inverses of [`Motion`]'s, which satisfy the same `AX = XB`. The
/// Horaud and Andreff forms below use them so that they reproduce OpenCV's results.
fn opencv_pairs(motions: impl Motions) -> impl Motions {
    motions.map(|m| Motion {
        a: m.a.inverse(),
        b: m.b.inverse(),
    })
}

/// A quaternion `(w, x, y, z)` with `w >= 0`.
fn quat_wxyz(q: &UnitQuaternion<f64>) -> Vector4<f64> {
    let v = Vector4::new(q.w, q.i, q.j, q.k);
    if q.w < 0.0 {
        -v
    } else {
        v
    }
}

/// Horaud and Dornaika (1995), as OpenCV's `CALIB_HAND_EYE_HORAUD`: the unit quaternion `q`
/// of R_X minimising `Σ |q_A q − q q_B|² = qᵀ (Σ (Q(q_A) − W(q_B))ᵀ (Q(q_A) − W(q_B))) q`
/// (Q, W the left and right product matrices) is the eigenvector of the smallest eigenvalue;
/// the translation follows by least squares.
pub(super) fn horaud(motions: impl Motions) -> Result<Isometry3<f64>> {
    let pairs = opencv_pairs(motions);
    let mut a = Matrix4::zeros();
    for m in pairs.clone() {
        let r = quat_wxyz(&m.a.rotation);
        #[rustfmt::skip]
        let q = Matrix4::new(
            r[0], -r[1], -r[2], -r[3],
            r[1],  r[0], -r[3],  r[2],
            r[2],  r[3],  r[0], -r[1],
            r[3], -r[2],  r[1],  r[0],
        );
        let r = quat_wxyz(&m.b.rotation);
        #[rustfmt::skip]
        let w = Matrix4::new(
            r[0], -r[1], -r[2], -r[3],
            r[1],  r[0],  r[3], -r[2],
            r[2], -r[3],  r[0],  r[1],
            r[3],  r[2], -r[1],  r[0],
        );
        let d = q - w;
        a += d.transpose() * d;
    }
    let eig = SymmetricEigen::new(a);
    let mut order = [0, 1, 2, 3];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let scale = eig.eigenvalues.max().max(f64::MIN_POSITIVE);
    if eig.eigenvalues[order[1]] <= 1e-12 * scale {
        return Err(degenerate(
            "the quaternion system has more than one null direction",
        ));
    }
    let v = eig.eigenvectors.column(order[0]);
    let r = UnitQuaternion::new_normalize(Quaternion::new(v[0], v[1], v[2], v[3]));
    with_translation(pairs, r)
}

/// Andreff, Horaud and Espiau (1999), as OpenCV's `CALIB_HAND_EYE_ANDREFF`: the linear system
/// `(I₉ − R_A ⊗ R_B) vec R = 0`, `(I₃ ⊗ t_Bᵀ) vec R + (I₃ − R_A) t = t_A` (row-major `vec`)
/// in all twelve unknowns by least squares, then R scaled to unit determinant and projected
/// onto the rotations; t is kept from the linear solution (which is why its translation is
/// poorer than the others' under noise).
pub(super) fn andreff(motions: impl Motions) -> Result<Isometry3<f64>> {
    let pairs = opencv_pairs(motions);
    let mut n = SMatrix::<f64, 12, 12>::zeros();
    let mut rhs = SVector::<f64, 12>::zeros();
    for m in pairs {
        let ra = m.a.rotation.to_rotation_matrix().into_inner();
        let rb = m.b.rotation.to_rotation_matrix().into_inner();
        let (ta, tb) = (m.a.translation.vector, m.b.translation.vector);
        let mut rows = SMatrix::<f64, 12, 12>::zeros();
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    for l in 0..3 {
                        let id = if i == k && j == l { 1.0 } else { 0.0 };
                        rows[(3 * i + j, 3 * k + l)] = id - ra[(i, k)] * rb[(j, l)];
                    }
                }
            }
            for l in 0..3 {
                rows[(9 + i, 3 * i + l)] = tb[l];
            }
        }
        rows.fixed_view_mut::<3, 3>(9, 9)
            .copy_from(&(Matrix3::identity() - ra));
        let mut b = SVector::<f64, 12>::zeros();
        b.fixed_rows_mut::<3>(9).copy_from(&ta);
        n += rows.transpose() * rows;
        rhs += rows.transpose() * b;
    }
    let x = n
        .cholesky()
        .map(|c| c.solve(&rhs))
        .ok_or_else(|| degenerate("the linear system is rank deficient"))?;
    let r = Matrix3::new(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
    let det = r.determinant();
    if !(det.is_finite() && det.abs() >= f64::from(f32::EPSILON)) {
        return Err(degenerate("the linear rotation estimate is singular"));
    }
    let scaled = r * (det.signum() / det.abs()).cbrt();
    let rot = crate::procrustes::kabsch_rotation(&scaled)
        .ok_or_else(|| degenerate("the linear rotation estimate is singular"))?;
    Ok(Isometry3::from_parts(
        Translation3::new(x[9], x[10], x[11]),
        UnitQuaternion::from_rotation_matrix(&rot),
    ))
}
