//! Small geometry helpers shared by every crate: elementary rotations, URDF roll-pitch-yaw,
//! conversions between the rotation-matrix isometries used in hot loops and the quaternion
//! isometries of the public API, and pose-error measures.

use nalgebra::{
    DMatrix, Isometry3, IsometryMatrix3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion,
    Vector3,
};

use crate::error::{CoreError, Result};
use crate::quad::Real;

/// Rotation by `angle` about the x axis.
pub fn rot_x(angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), angle)
}

/// Rotation by `angle` about the z axis.
pub fn rot_z(angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), angle)
}

/// A pure translation as a rotation-matrix isometry.
pub fn translation(x: f64, y: f64, z: f64) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(Translation3::new(x, y, z), Rotation3::identity())
}

/// A pure rotation as a rotation-matrix isometry.
pub fn rotation(r: Rotation3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(Translation3::identity(), r)
}

/// URDF `rpy` (fixed axes x, then y, then z): `R = Rz(yaw) * Ry(pitch) * Rx(roll)`.
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(roll, pitch, yaw)
}

/// A rotation that maps the z axis onto `axis` (which must be a unit vector). Chooses the
/// smallest rotation, and a half turn about x when `axis` is -z.
pub fn align_z_to(axis: &Unit<Vector3<f64>>) -> Rotation3<f64> {
    let z = Vector3::z();
    if axis.dot(&z) < -1.0 + 1e-12 {
        rot_x(std::f64::consts::PI)
    } else {
        Rotation3::rotation_between(&z, axis).unwrap_or_else(Rotation3::identity)
    }
}

/// Converts a rotation-matrix isometry to the quaternion isometry of the public API.
#[inline(always)]
pub fn to_isometry(m: &IsometryMatrix3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(m.translation, quaternion_from_rotation(&m.rotation))
}

/// The unit quaternion of a rotation matrix by Shepperd's method (the largest of the four
/// squared components picks the formula, so the division is always well conditioned), with
/// `w >= 0`. Exact to rounding for an orthonormal matrix: one square root and one division,
/// then a Newton step restores the unit norm (a full normalisation when the matrix is far
/// from orthonormal).
#[inline(always)]
pub fn quaternion_from_rotation(r: &Rotation3<f64>) -> UnitQuaternion<f64> {
    let m = r.matrix();
    let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let trace = m00 + m11 + m22;
    // `big` = 2 |q_k| for the largest component k; the others are off-diagonal sums / (2 big).
    let q = if trace > 0.0 {
        let big = (trace + 1.0).sqrt();
        let s = 0.5 / big;
        nalgebra::Quaternion::new(
            0.5 * big,
            (m[(2, 1)] - m[(1, 2)]) * s,
            (m[(0, 2)] - m[(2, 0)]) * s,
            (m[(1, 0)] - m[(0, 1)]) * s,
        )
    } else if m00 > m11 && m00 > m22 {
        let big = (1.0 + m00 - m11 - m22).sqrt();
        let s = 0.5 / big;
        nalgebra::Quaternion::new(
            (m[(2, 1)] - m[(1, 2)]) * s,
            0.5 * big,
            (m[(0, 1)] + m[(1, 0)]) * s,
            (m[(0, 2)] + m[(2, 0)]) * s,
        )
    } else if m11 > m22 {
        let big = (1.0 + m11 - m00 - m22).sqrt();
        let s = 0.5 / big;
        nalgebra::Quaternion::new(
            (m[(0, 2)] - m[(2, 0)]) * s,
            (m[(0, 1)] + m[(1, 0)]) * s,
            0.5 * big,
            (m[(1, 2)] + m[(2, 1)]) * s,
        )
    } else {
        let big = (1.0 + m22 - m00 - m11).sqrt();
        let s = 0.5 / big;
        nalgebra::Quaternion::new(
            (m[(1, 0)] - m[(0, 1)]) * s,
            (m[(0, 2)] + m[(2, 0)]) * s,
            (m[(1, 2)] + m[(2, 1)]) * s,
            0.5 * big,
        )
    };
    let q = if q.w < 0.0 { -q } else { q };
    let n2 = q.norm_squared();
    let scale = if (n2 - 1.0).abs() < 1e-6 {
        1.5 - 0.5 * n2 // 1/sqrt(n2) to O((n2 - 1)²)
    } else {
        1.0 / n2.sqrt()
    };
    UnitQuaternion::new_unchecked(q * scale)
}

/// Converts a quaternion isometry to a rotation-matrix isometry.
pub fn to_matrix_isometry(p: &Isometry3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(p.translation, p.rotation.to_rotation_matrix())
}

/// Builds a rotation from a 3x3 matrix that is orthonormal to within `tol`, re-orthonormalised.
pub fn rotation_from_matrix(m: &Matrix3<f64>, tol: f64) -> Result<Rotation3<f64>> {
    if !m.as_slice().iter().all(|v| v.is_finite()) {
        return Err(CoreError::InvalidArgument(
            "rotation matrix has non-finite entries".into(),
        ));
    }
    let defect = m.transpose() * m - Matrix3::identity();
    let err = defect.amax();
    if err > tol || m.determinant() < 0.0 {
        return Err(CoreError::InvalidArgument(format!(
            "matrix is not a rotation (orthonormality error {err:.3e}, determinant {:.6})",
            m.determinant()
        )));
    }
    Ok(nearest_rotation(m, defect))
}

/// The rotation nearest to `m` (its orthogonal polar factor) for a matrix that is already
/// orthonormal to within ~1e-3, by Newton–Schulz steps `X ← X (3I − XᵀX) / 2`. Each step
/// squares the orthonormality error, so an input within 1e-6 takes two steps and an exact
/// rotation none (nalgebra's general `Rotation3::from_matrix` iterates from the identity and
/// costs about a microsecond). `defect` is `mᵀm − I`, which the caller has already formed.
fn nearest_rotation(m: &Matrix3<f64>, defect: Matrix3<f64>) -> Rotation3<f64> {
    let mut x = *m;
    let mut e = defect;
    for _ in 0..6 {
        if e.amax() <= 1e-15 {
            break;
        }
        x -= 0.5 * x * e;
        e = x.transpose() * x - Matrix3::identity();
    }
    Rotation3::from_matrix_unchecked(x)
}

/// Checks that a pose has finite translation and rotation.
pub fn check_pose(what: &'static str, pose: &Isometry3<f64>) -> Result<()> {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    if t.iter().chain(q.iter()).any(|v| !v.is_finite()) {
        return Err(CoreError::InvalidArgument(format!(
            "{what} has non-finite entries"
        )));
    }
    Ok(())
}

/// Translation distance (m) and rotation angle (rad) between two poses, accurate down to
/// rounding (unlike `acos`-based angles, which lose precision below about 1e-8 rad).
pub fn pose_distance(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let rel = a.rotation.inverse() * b.rotation;
    let q = rel.quaternion();
    let dr = 2.0 * q.imag().norm().atan2(q.w.abs());
    (dp, dr)
}

/// The rotation vector ω (axis · angle, angle in [0, π]) with `exp([ω]×) = r`, accurate for
/// small and near-π angles alike.
pub fn rotation_log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let v = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
    let s = v.norm();
    let c = 0.5 * (m.trace() - 1.0);
    let angle = s.atan2(c);
    if angle < 1e-4 {
        // θ / sin θ = 1 + θ²/6 + O(θ⁴)
        return v * (1.0 + angle * angle / 6.0);
    }
    if angle < std::f64::consts::PI - 1e-4 {
        return v * (angle / s);
    }
    // Near π, sin θ carries no precision: use the symmetric part instead,
    // (R + Rᵀ)/2 - cos θ · I = (1 - cos θ) a aᵀ, and read the axis off its largest column.
    let b = (m + m.transpose()) * 0.5 - Matrix3::identity() * c;
    let k = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .unwrap_or(0);
    let mut axis: Vector3<f64> = b.column(k).into_owned();
    axis /= axis.norm().max(f64::MIN_POSITIVE);
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

/// `atan(x)` for `x >= 0` (finite), the fdlibm algorithm: argument reduction to four
/// breakpoints and an odd polynomial, error below one ulp.
#[inline]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients, verbatim
fn atan_nonnegative(x: f64) -> f64 {
    const ATAN_HI: [f64; 4] = [
        4.636_476_090_008_061e-1,
        std::f64::consts::FRAC_PI_4,
        9.827_937_232_473_29e-1,
        std::f64::consts::FRAC_PI_2,
    ];
    const ATAN_LO: [f64; 4] = [
        2.269_877_745_296_168_7e-17,
        3.061_616_997_868_383e-17,
        1.390_331_103_123_099_8e-17,
        6.123_233_995_736_766e-17,
    ];
    const T: [f64; 11] = [
        3.333_333_333_333_293e-1,
        -1.999_999_999_987_648_3e-1,
        1.428_571_427_250_346_6e-1,
        -1.111_111_040_546_235_6e-1,
        9.090_887_133_436_507e-2,
        -7.691_876_205_044_83e-2,
        6.661_073_137_387_531e-2,
        -5.833_570_133_790_573_5e-2,
        4.976_877_994_615_932_4e-2,
        -3.653_157_274_421_691_6e-2,
        1.628_582_011_536_578_2e-2,
    ];
    if x >= 7.378_697_629_483_821e19 {
        return ATAN_HI[3] + ATAN_LO[3];
    }
    let (id, t) = if x < 0.4375 {
        if x < 7.450_580_596_923_828e-9 {
            return x;
        }
        (None, x)
    } else if x < 0.6875 {
        (Some(0), (2.0 * x - 1.0) / (2.0 + x))
    } else if x < 1.1875 {
        (Some(1), (x - 1.0) / (x + 1.0))
    } else if x < 2.4375 {
        (Some(2), (x - 1.5) / (1.0 + 1.5 * x))
    } else {
        (Some(3), -1.0 / x)
    };
    let z = t * t;
    let w = z * z;
    let s1 = z * (T[0] + w * (T[2] + w * (T[4] + w * (T[6] + w * (T[8] + w * T[10])))));
    let s2 = w * (T[1] + w * (T[3] + w * (T[5] + w * (T[7] + w * T[9]))));
    match id {
        None => t - t * (s1 + s2),
        Some(i) => ATAN_HI[i] - ((t * (s1 + s2) - ATAN_LO[i]) - t),
    }
}

/// `atan2(y, x)` to within about one ulp, several times faster than `f64::atan2` (glibc).
/// Zeros, infinities and NaN go to the standard library.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    const PI_LO: f64 = 1.224_646_799_147_353_2e-16;
    if !(x.is_finite() && y.is_finite()) || x == 0.0 || y == 0.0 {
        return y.atan2(x);
    }
    let z = atan_nonnegative((y / x).abs());
    let r = if x > 0.0 {
        z
    } else {
        std::f64::consts::PI - (z - PI_LO)
    };
    r.copysign(y)
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues' formula, fast `sin_cos`).
#[inline]
pub fn rotation_about(axis: &Vector3<f64>, angle: f64) -> Rotation3<f64> {
    let (s, c) = sin_cos(angle);
    rotation_about_cos_sin(axis, c, s)
}

/// Rotation about the unit vector `axis` by the angle whose cosine and sine are `c` and `s`
/// (`c² + s² = 1`; Rodrigues' formula).
#[inline]
pub fn rotation_about_cos_sin(axis: &Vector3<f64>, c: f64, s: f64) -> Rotation3<f64> {
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Rotation3::from_matrix_unchecked(Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    ))
}

/// `v` rotated about the unit vector `axis` by the angle whose cosine and sine are `c` and `s`
/// (Rodrigues' formula on the vector: cheaper than forming the matrix for one product).
#[inline]
pub fn rotate_cos_sin(axis: &Vector3<f64>, c: f64, s: f64, v: &Vector3<f64>) -> Vector3<f64> {
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

/// The skew-symmetric cross-product matrix of `v`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `⌊x⌋` as an integer, without the library call `f64::floor` is on baseline x86-64 (which
/// lacks SSE4.1's rounding instruction). Exact for |x| < 2⁶³; NaN gives 0 and values beyond
/// the range saturate, as `as` casts do.
#[inline]
pub fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    t - i64::from((t as f64) > x)
}

/// `⌈x⌉` as an integer, as [`floor_i64`] (no library call).
#[inline]
pub fn ceil_i64(x: f64) -> i64 {
    -floor_i64(-x)
}

/// How the hot kernels evaluate `a · b + c`: rounded twice ([`Plain`], every target) or once
/// ([`Fused`], only with the AVX2 + FMA lanes of [`crate::simd`], inside functions compiled
/// with the `fma` target feature, where it is one instruction; elsewhere `f64::mul_add` would
/// be a slow library call).
pub(crate) trait Arith {
    /// `a · b + c`, lane by lane for a [`crate::quad::Quad`].
    fn madd<T: Real>(a: T, b: T, c: T) -> T;
}

/// Separate multiply and add.
pub(crate) struct Plain;

impl Arith for Plain {
    #[inline(always)]
    fn madd<T: Real>(a: T, b: T, c: T) -> T {
        a * b + c
    }
}

/// Fused multiply-add.
pub(crate) struct Fused;

impl Arith for Fused {
    #[inline(always)]
    fn madd<T: Real>(a: T, b: T, c: T) -> T {
        a.mul_add(b, c)
    }
}

/// Wraps an angle into `[-pi, pi)`.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..PI).contains(&a) {
        return a;
    }
    if a.abs() < 64.0 {
        // A few turns out (the common case: sums and differences of wrapped angles): one
        // multiple of 2π, rounded once (≤ 1e-14 rad off the exact remainder), is several times
        // cheaper than the exact `rem_euclid` (a software fmod).
        let r = a - TAU * floor_i64((a + PI) / TAU) as f64;
        return if r >= PI {
            r - TAU
        } else if r < -PI {
            r + TAU
        } else {
            r
        };
    }
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r >= PI {
        r - TAU
    } else {
        r
    }
}

/// `(sin x, cos x)` to within about one ulp, several times faster than `f64::sin_cos` for the
/// angles kinematics sees (|x| < 1e5; larger values and NaN fall back to the standard library).
///
/// Cody–Waite reduction by π/2 with a two-part constant, then the fdlibm minimax kernels
/// evaluated by Estrin's scheme (a third of Horner's dependency chain, which bounds the speed
/// here), and the quadrant applied by bit masks instead of branches.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    sin_cos_with::<Plain>(x)
}

/// [`sin_cos`] with the multiply-adds of `A` (fused in the FMA code paths).
#[inline(always)]
pub(crate) fn sin_cos_with<A: Arith>(x: f64) -> (f64, f64) {
    if !sin_cos_in_range(x) {
        return x.sin_cos();
    }
    let (s, c, shifted) = sin_cos_kernel::<A, f64>(x);
    apply_quadrant(s, c, shifted)
}

/// Whether [`sin_cos_kernel`] covers `x` (not NaN, |x| < 1e5).
#[inline(always)]
pub(crate) fn sin_cos_in_range(x: f64) -> bool {
    !(x.is_nan() || x.abs() >= 1e5)
}

/// The reduction and polynomials of [`sin_cos`], lane by lane: `(sin r, cos r, shifted)` with
/// `r` the argument reduced to [-π/4, π/4] and the quadrant in the low bits of `shifted`
/// ([`apply_quadrant`] finishes).
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients, verbatim
pub(crate) fn sin_cos_kernel<A: Arith, T: Real>(x: T) -> (T, T, T) {
    const PIO2_HI: f64 = 1.570_796_326_734_125_6; // first 33 bits of π/2
    const PIO2_LO: f64 = 6.077_100_506_506_192e-11; // π/2 - PIO2_HI
                                                    // Adding 1.5·2⁵² rounds to the nearest integer and leaves it in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    const S: [f64; 6] = [
        -1.666_666_666_666_663_2e-1,
        8.333_333_333_322_49e-3,
        -1.984_126_982_985_795e-4,
        2.755_731_370_707_007e-6,
        -2.505_076_025_340_686_3e-8,
        1.589_690_995_211_55e-10,
    ];
    const C: [f64; 6] = [
        4.166_666_666_666_660_2e-2,
        -1.388_888_888_887_411e-3,
        2.480_158_728_947_673e-5,
        -2.755_731_435_139_066_3e-7,
        2.087_572_321_298_175e-9,
        -1.135_964_755_778_819_5e-11,
    ];
    let k = T::splat;
    let shifted = x * k(std::f64::consts::FRAC_2_PI) + k(ROUND);
    let n = shifted - k(ROUND);
    let r = (x - n * k(PIO2_HI)) - n * k(PIO2_LO);
    let z = r * r;
    let (z2, z4) = (z * z, z * z * (z * z));
    let m = A::madd::<T>;
    let ps = m(
        z4,
        m(z, k(S[5]), k(S[4])),
        m(z2, m(z, k(S[3]), k(S[2])), m(z, k(S[1]), k(S[0]))),
    );
    let pc = m(
        z4,
        m(z, k(C[5]), k(C[4])),
        m(z2, m(z, k(C[3]), k(C[2])), m(z, k(C[1]), k(C[0]))),
    );
    let s = m(r * z, ps, r);
    let c = m(z2, pc, m(k(-0.5), z, k(1.0)));
    (s, c, shifted)
}

/// Sine and cosine of `x` from [`sin_cos_kernel`]'s `(sin r, cos r, shifted)`: quadrant
/// `n` mod 4 (the low bits of `shifted`) swaps them in odd quadrants, negates the sine in
/// quadrants 2 and 3 and the cosine in quadrants 1 and 2, by bit masks instead of branches.
#[inline(always)]
pub(crate) fn apply_quadrant(s: f64, c: f64, shifted: f64) -> (f64, f64) {
    let n = shifted.to_bits(); // the quadrant, two's complement in the low bits
    let swap = (n & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_sign = ((n >> 1) & 1) << 63;
    let cos_sign = ((n.wrapping_add(1) >> 1) & 1) << 63;
    (
        f64::from_bits(((sb & !swap) | (cb & swap)) ^ sin_sign),
        f64::from_bits(((cb & !swap) | (sb & swap)) ^ cos_sign),
    )
}

/// Cholesky factorisation `A = L Lᵀ` of a symmetric square matrix, in place and without
/// allocating: the lower triangle (diagonal included) receives `L`, the strict upper triangle
/// is left as it was. Fails with the index of the first pivot that is not above `rel_tol`
/// times the largest diagonal entry of `A` (not positive definite, or numerically singular).
pub fn cholesky_in_place(a: &mut DMatrix<f64>, rel_tol: f64) -> std::result::Result<(), usize> {
    let n = a.nrows();
    let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= rel_tol * scale {
            return Err(j);
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place (`b` becomes `x`) for the factor `L` from
/// [`cholesky_in_place`] (only its lower triangle is read).
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = b.len();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// A pose from a row-major 4x4 homogeneous matrix (16 values): finite entries, bottom row
/// `[0, 0, 0, 1]`, rotation block orthonormal to within `tol` (it is re-orthonormalised).
/// `what` names the matrix in errors. Every binding and batch reads poses through this
/// function or [`matrix_pose_from_row_major`], so a pose gives bit-identical results whichever
/// way it comes in.
pub fn pose_from_row_major(v: &[f64], tol: f64, what: &str) -> Result<Isometry3<f64>> {
    let pose = matrix_pose_from_row_major(v, tol, what)?;
    Ok(Isometry3::from_parts(
        pose.translation,
        quaternion_from_rotation(&pose.rotation),
    ))
}

/// [`pose_from_row_major`] with the rotation kept as a matrix: no round trip through a
/// quaternion for consumers that work on matrices (the closed-form IK).
pub fn matrix_pose_from_row_major(v: &[f64], tol: f64, what: &str) -> Result<IsometryMatrix3<f64>> {
    let err = |m: String| CoreError::InvalidArgument(format!("{what}: {m}"));
    if v.len() != 16 {
        return Err(err(format!(
            "expected 16 values of a (4, 4) matrix, got {}",
            v.len()
        )));
    }
    if !v.iter().all(|x| x.is_finite()) {
        return Err(err("matrix has non-finite entries".into()));
    }
    if v[12..] != [0.0, 0.0, 0.0, 1.0] {
        return Err(err(format!(
            "the bottom row of a homogeneous matrix must be [0, 0, 0, 1], got {:?}",
            &v[12..]
        )));
    }
    let m = Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
    let rotation = rotation_from_matrix(&m, tol).map_err(|e| err(e.to_string()))?;
    Ok(IsometryMatrix3::from_parts(
        nalgebra::Translation3::new(v[3], v[7], v[11]),
        rotation,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn align_z_maps_z_onto_axis() {
        for axis in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.2, 0.9),
        ] {
            let a = Unit::new_normalize(axis);
            let r = align_z_to(&a);
            assert!((r * Vector3::z() - a.into_inner()).norm() < 1e-15);
        }
    }

    #[test]
    fn wrap_angle_range() {
        for a in [-10.0, -3.2, -1.0, 0.0, 3.2, 7.0, std::f64::consts::PI] {
            let w = wrap_angle(a);
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&w));
            assert!(
                ((a - w) / std::f64::consts::TAU).fract().abs() < 1e-12
                    || ((a - w) / std::f64::consts::TAU).fract().abs() > 1.0 - 1e-12
            );
        }
    }

    #[test]
    fn wrap_angle_matches_the_exact_remainder() {
        use std::f64::consts::{PI, TAU};
        let exact = |a: f64| {
            let r = (a + PI).rem_euclid(TAU) - PI;
            if r >= PI {
                r - TAU
            } else {
                r
            }
        };
        let mut a = -70.0;
        while a < 70.0 {
            let (w, e) = (wrap_angle(a), exact(a));
            assert!((-PI..PI).contains(&w), "{a}: {w}");
            // Equal, or the two ends of the interval for an angle on the boundary.
            assert!(
                (w - e).abs() < 1e-14 || (w - e).abs() > TAU - 1e-14,
                "{a}: {w} vs {e}"
            );
            a += 0.001_234_567;
        }
        for k in -10..=10 {
            let boundary = PI + f64::from(k) * TAU;
            for a in [boundary, boundary.next_up(), boundary.next_down()] {
                assert!((-PI..PI).contains(&wrap_angle(a)), "{a}");
            }
        }
    }

    #[test]
    fn rotation_log_inverts_exp() {
        for angle in [
            0.0,
            1e-12,
            1e-9,
            1e-6,
            0.3,
            2.0,
            3.1,
            std::f64::consts::PI - 1e-7,
        ] {
            let axis = Vector3::new(0.3, -0.4, 0.5).normalize();
            let r = Rotation3::from_scaled_axis(axis * angle);
            let w = rotation_log(&r);
            assert!(
                (w - axis * angle).norm() <= 1e-12 * angle.max(1.0),
                "angle {angle}: {w:?}"
            );
        }
    }

    #[test]
    fn pose_distance_resolves_tiny_rotations() {
        let a = Isometry3::identity();
        let b = Isometry3::rotation(Vector3::new(0.0, 0.0, 3e-12));
        let (_, dr) = pose_distance(&a, &b);
        assert!((dr - 3e-12).abs() < 1e-15, "{dr}");
    }

    #[test]
    fn fast_sin_cos_matches_std() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -60.0 + 120.0 * (i as f64) / (n as f64) + 1e-7 * (i % 7) as f64;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst <= 4.5e-16, "worst error {worst:e}");
        for x in [0.0, -0.0, 1e-300, std::f64::consts::FRAC_PI_2, 1e6, -3e7] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 4.5e-16 && (c - c0).abs() <= 4.5e-16,
                "{x}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
    }

    #[test]
    fn floor_i64_is_floor_and_ceil_i64_is_ceil() {
        for x in [
            -2.5,
            -2.0,
            -1e-300,
            -0.0,
            0.0,
            0.3,
            1.0,
            7.999_999_999,
            1e15 + 0.5,
            -1e15 - 0.5,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
            assert_eq!(ceil_i64(x), x.ceil() as i64, "{x}");
        }
        assert_eq!(floor_i64(f64::NAN), 0);
    }

    #[test]
    fn fast_atan2_matches_std() {
        let mut worst: f64 = 0.0;
        let n = 600;
        for i in 0..=n {
            for j in 0..=n {
                let y = -3.0 + 6.0 * i as f64 / n as f64 + 1e-9;
                let x = -3.0 + 6.0 * j as f64 / n as f64 - 2e-9;
                let (a, b) = (atan2(y, x), y.atan2(x));
                worst = worst.max((a - b).abs() / b.abs().max(1e-300));
            }
        }
        assert!(worst <= 4.5e-16, "worst relative error {worst:e}");
        for (y, x) in [
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (1e-300, 1e300),
            (1e300, 1e-300),
            (-1.0, -1e-20),
            (f64::INFINITY, 1.0),
        ] {
            let (a, b) = (atan2(y, x), f64::atan2(y, x));
            assert!(
                a == b || (a - b).abs() <= 4.5e-16 * b.abs(),
                "{y} {x}: {a} vs {b}"
            );
        }
        assert!(atan2(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn cholesky_solves_and_detects_indefinite() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, -1.0, 2.0, 5.0, 1.0, -1.0, 1.0, 3.0]);
        let mut l = a.clone();
        cholesky_in_place(&mut l, 1e-12).unwrap();
        let mut x = [1.0, -2.0, 0.5];
        cholesky_solve_in_place(&l, &mut x);
        let r = &a * nalgebra::DVector::from_column_slice(&x);
        assert!((r - nalgebra::DVector::from_column_slice(&[1.0, -2.0, 0.5])).norm() < 1e-14);
        let mut b = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut b, 1e-12), Err(1));
    }

    #[test]
    fn quaternion_from_rotation_matches_nalgebra() {
        for (k, axis) in [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            Vector3::new(0.3, -0.5, 0.8),
        ]
        .iter()
        .enumerate()
        {
            for angle in [0.0, 1e-9, 0.5, 2.0, 3.0, std::f64::consts::PI, -2.5] {
                let r =
                    Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle + 0.1 * k as f64);
                let a = quaternion_from_rotation(&r);
                let b = UnitQuaternion::from_rotation_matrix(&r);
                let d = a.coords - b.coords;
                let e = a.coords + b.coords;
                assert!(
                    d.norm().min(e.norm()) < 1e-15,
                    "{axis:?} {angle}: {a:?} vs {b:?}"
                );
                assert!((a.to_rotation_matrix().matrix() - r.matrix()).abs().max() < 1e-15);
            }
        }
    }

    #[test]
    fn nearest_rotation_is_the_polar_factor() {
        let mut rng = 0.3f64;
        for k in 0..200 {
            let axis = Vector3::new((k as f64 * 0.37).sin(), (k as f64 * 0.91).cos(), 0.4);
            let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), -3.1 + 0.031 * k as f64);
            let mut m = *r.matrix();
            for v in m.iter_mut() {
                rng = (rng * 997.0 + 0.123).fract();
                *v += (rng - 0.5) * 2e-6 * (k % 3) as f64;
            }
            let ours = rotation_from_matrix(&m, 1e-5).unwrap();
            let reference = Rotation3::from_matrix_eps(&m, 1e-16, 1000, r);
            let q = ours.matrix();
            assert!(
                (q.transpose() * q - Matrix3::identity()).amax() < 2e-15,
                "{k}"
            );
            assert!((q - reference.matrix()).amax() < 1e-13, "{k}");
        }
    }

    #[test]
    fn rejects_non_rotation() {
        let m = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert!(rotation_from_matrix(&m, 1e-9).is_err());
        assert!(rotation_from_matrix(&Matrix3::identity(), 1e-9).is_ok());
    }
}
