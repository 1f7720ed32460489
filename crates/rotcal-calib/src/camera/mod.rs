//! Pinhole camera with OpenCV's full lens-distortion model: projection, unprojection
//! (iterative undistortion), depth image to point cloud, and the calibration files of OpenCV
//! (`FileStorage` YAML / JSON) and ROS (`camera_info` YAML).
//!
//! Camera frame: z along the optical axis (forward), x to the right, y down the image. A
//! point `(X, Y, Z)` with `Z > 0` has normalised coordinates `(x, y) = (X/Z, Y/Z)`, distorted
//! (r² = x² + y²) by OpenCV's model (`cv::projectPoints`):
//!
//! ```text
//! x' = x (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
//!      + 2 p1 x y + p2 (r² + 2 x²) + s1 r² + s2 r⁴
//! y' = y (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
//!      + p1 (r² + 2 y²) + 2 p2 x y + s3 r² + s4 r⁴
//! (x_d, y_d) = tilt(τx, τy) applied to (x', y')   (OpenCV's computeTiltProjectionMatrix)
//! ```
//!
//! and lands on pixel `(u, v) = (fx x_d + cx, fy y_d + cy)`. The coefficients come in OpenCV's
//! order `(k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, τx, τy]]]])`: vectors of 4, 5, 8,
//! 12 or 14 values ([`Distortion::from_opencv`]). The tilt is the image sensor turned by τx
//! about x, then τy about y, with the image projected back onto the plane orthogonal to the
//! optical axis: `M = P_z(R) R` with `R = R_y(τy) R_x(τx)` and
//! `P_z = [[R₂₂, 0, -R₀₂], [0, R₂₂, -R₁₂], [0, 0, 1]]`; `(x_d, y_d)` is `M (x', y', 1)`
//! dehomogenised.
//!
//! Pixel centres sit at integer coordinates, so the centre of a `w x h` image is
//! `((w - 1) / 2, (h - 1) / 2)`.

mod files;
mod yaml;

pub use files::CameraFileFormat;

use nalgebra::{Matrix2, Matrix3, Point2, Point3, Vector2, Vector3};

use crate::error::{CalibError, Result};

/// Pixel pitch of the paper's cameras (Daheng MER-502-79U3M), m.
pub const MER_502_PIXEL_PITCH: f64 = 3.45e-6;
/// Sensor width and height of the paper's cameras, pixels.
pub const MER_502_RESOLUTION: usize = 2048;

/// The lengths of OpenCV distortion vectors: Brown–Conrady without and with k3, rational
/// (k4, k5, k6), thin prism (s1..s4) and tilted sensor (τx, τy).
pub const OPENCV_DISTORTION_LENGTHS: [usize; 5] = [4, 5, 8, 12, 14];

/// Iteration cap of [`Camera::undistort_normalized`].
const UNDISTORT_MAX_ITERATIONS: usize = 100;
/// Step halvings of one damped Newton step of the undistortion.
const UNDISTORT_MAX_HALVINGS: usize = 40;

/// Pinhole intrinsics in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length along the image x axis, px.
    pub fx: f64,
    /// Focal length along the image y axis, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
}

impl Intrinsics {
    /// The intrinsics of an OpenCV camera matrix `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`
    /// (rows). Anything else — skew, a last row other than `(0, 0, 1)`, non-finite values,
    /// non-positive focal lengths — is an error naming the entry.
    pub fn from_matrix(k: &Matrix3<f64>) -> Result<Self> {
        for r in 0..3 {
            for c in 0..3 {
                if !k[(r, c)].is_finite() {
                    return Err(CalibError::InvalidArgument(format!(
                        "camera matrix: entry [{r}][{c}] is not finite ({})",
                        k[(r, c)]
                    )));
                }
            }
        }
        let must = [
            ((0, 1), 0.0, "the skew K[0][1] must be 0"),
            ((1, 0), 0.0, "K[1][0] must be 0"),
            (
                (2, 0),
                0.0,
                "the last row must be (0, 0, 1): K[2][0] must be 0",
            ),
            (
                (2, 1),
                0.0,
                "the last row must be (0, 0, 1): K[2][1] must be 0",
            ),
            (
                (2, 2),
                1.0,
                "the last row must be (0, 0, 1): K[2][2] must be 1",
            ),
        ];
        for ((r, c), want, what) in must {
            if k[(r, c)] != want {
                return Err(CalibError::InvalidArgument(format!(
                    "camera matrix: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]: {what}, got {}",
                    k[(r, c)]
                )));
            }
        }
        let (fx, fy) = (k[(0, 0)], k[(1, 1)]);
        if !(fx > 0.0 && fy > 0.0) {
            return Err(CalibError::InvalidArgument(format!(
                "camera matrix: focal lengths must be positive, got fx = {fx}, fy = {fy}"
            )));
        }
        Ok(Self {
            fx,
            fy,
            cx: k[(0, 2)],
            cy: k[(1, 2)],
        })
    }

    /// The camera matrix `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`.
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }
}

/// OpenCV's distortion coefficients, by name (see the module docs for the model). The
/// default is no distortion; Brown–Conrady cameras set only `k1, k2, p1, p2, k3`:
/// `Distortion { k1: -0.1, ..Distortion::default() }`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Distortion {
    /// Radial r² coefficient (numerator).
    pub k1: f64,
    /// Radial r⁴ coefficient (numerator).
    pub k2: f64,
    /// First tangential coefficient.
    pub p1: f64,
    /// Second tangential coefficient.
    pub p2: f64,
    /// Radial r⁶ coefficient (numerator).
    pub k3: f64,
    /// Rational model: r² coefficient of the denominator.
    pub k4: f64,
    /// Rational model: r⁴ coefficient of the denominator.
    pub k5: f64,
    /// Rational model: r⁶ coefficient of the denominator.
    pub k6: f64,
    /// Thin prism: r² coefficient of x.
    pub s1: f64,
    /// Thin prism: r⁴ coefficient of x.
    pub s2: f64,
    /// Thin prism: r² coefficient of y.
    pub s3: f64,
    /// Thin prism: r⁴ coefficient of y.
    pub s4: f64,
    /// Tilted sensor: rotation about the x axis, rad.
    pub tau_x: f64,
    /// Tilted sensor: rotation about the y axis, rad.
    pub tau_y: f64,
}

impl Distortion {
    /// Brown–Conrady distortion (OpenCV's five coefficients).
    pub fn brown_conrady(k1: f64, k2: f64, p1: f64, p2: f64, k3: f64) -> Self {
        Self {
            k1,
            k2,
            p1,
            p2,
            k3,
            ..Self::default()
        }
    }

    /// The distortion of an OpenCV coefficient vector `(k1, k2, p1, p2[, k3[, k4, k5, k6[, s1,
    /// s2, s3, s4[, τx, τy]]]])` of 4, 5, 8, 12 or 14 finite values.
    pub fn from_opencv(coefficients: &[f64]) -> Result<Self> {
        let n = coefficients.len();
        if !OPENCV_DISTORTION_LENGTHS.contains(&n) {
            return Err(CalibError::InvalidArgument(format!(
                "distortion coefficients: expected 4, 5, 8, 12 or 14 values (OpenCV's models), \
                 got {n}"
            )));
        }
        if let Some(i) = coefficients.iter().position(|c| !c.is_finite()) {
            return Err(CalibError::InvalidArgument(format!(
                "distortion coefficients: value {i} is not finite ({})",
                coefficients[i]
            )));
        }
        let mut all = [0.0; 14];
        all[..n].copy_from_slice(coefficients);
        Ok(Self::from_array(all))
    }

    fn from_array(c: [f64; 14]) -> Self {
        let [k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4, tau_x, tau_y] = c;
        Self {
            k1,
            k2,
            p1,
            p2,
            k3,
            k4,
            k5,
            k6,
            s1,
            s2,
            s3,
            s4,
            tau_x,
            tau_y,
        }
    }

    /// All 14 coefficients in OpenCV's order.
    pub fn to_array(&self) -> [f64; 14] {
        [
            self.k1, self.k2, self.p1, self.p2, self.k3, self.k4, self.k5, self.k6, self.s1,
            self.s2, self.s3, self.s4, self.tau_x, self.tau_y,
        ]
    }

    /// The shortest OpenCV vector length (5, 8, 12 or 14) that holds every non-zero
    /// coefficient; 5 when only Brown–Conrady coefficients are set.
    pub fn opencv_len(&self) -> usize {
        let c = self.to_array();
        let last = c.iter().rposition(|&v| v != 0.0).map_or(0, |i| i + 1);
        OPENCV_DISTORTION_LENGTHS
            .into_iter()
            .skip(1)
            .find(|&n| n >= last)
            .unwrap_or(14)
    }

    /// True when every coefficient is zero (an ideal pinhole).
    pub fn is_zero(&self) -> bool {
        self.to_array().iter().all(|&c| c == 0.0)
    }

    /// True when only the Brown–Conrady coefficients `k1, k2, p1, p2, k3` may be non-zero.
    pub fn is_brown_conrady(&self) -> bool {
        self.to_array()[5..].iter().all(|&c| c == 0.0)
    }

    /// Applies the distortion to normalised coordinates (computing the tilt matrix when τx or
    /// τy is set).
    pub fn distort(&self, x: &Vector2<f64>) -> Vector2<f64> {
        Model::new(*self).distort(x)
    }

    /// Checks that every coefficient is finite and the tilt angles are below 90°.
    fn validate(&self) -> Result<()> {
        let c = self.to_array();
        if let Some(i) = c.iter().position(|v| !v.is_finite()) {
            return Err(CalibError::InvalidArgument(format!(
                "distortion coefficient {i} (OpenCV order) is not finite ({})",
                c[i]
            )));
        }
        let right = std::f64::consts::FRAC_PI_2;
        if !(self.tau_x.abs() < right && self.tau_y.abs() < right) {
            return Err(CalibError::InvalidArgument(format!(
                "sensor tilt must be below 90 degrees, got tau_x = {}, tau_y = {} rad",
                self.tau_x, self.tau_y
            )));
        }
        Ok(())
    }
}

/// Which terms of the distortion are active (fast paths for the common cases).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// No distortion.
    Zero,
    /// Only k1, k2, p1, p2, k3.
    BrownConrady,
    /// Rational, thin prism or tilt terms.
    Full,
}

impl Kind {
    fn of(d: &Distortion) -> Self {
        if d.is_zero() {
            Self::Zero
        } else if d.is_brown_conrady() {
            Self::BrownConrady
        } else {
            Self::Full
        }
    }
}

/// OpenCV's tilt matrix and its inverse.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tilt {
    m: Matrix3<f64>,
    inv: Matrix3<f64>,
}

impl Tilt {
    /// The rotation `R = R_y(τy) R_x(τx)` of the sensor.
    fn rotation(tau_x: f64, tau_y: f64) -> Matrix3<f64> {
        let (sx, cx) = tau_x.sin_cos();
        let (sy, cy) = tau_y.sin_cos();
        let rot_x = Matrix3::new(1.0, 0.0, 0.0, 0.0, cx, sx, 0.0, -sx, cx);
        let rot_y = Matrix3::new(cy, 0.0, -sy, 0.0, 1.0, 0.0, sy, 0.0, cy);
        rot_y * rot_x
    }

    /// `computeTiltProjectionMatrix(τx, τy)`: `P_z(R) R`.
    fn matrix(tau_x: f64, tau_y: f64) -> Matrix3<f64> {
        let r = Self::rotation(tau_x, tau_y);
        let proj_z = Matrix3::new(
            r[(2, 2)],
            0.0,
            -r[(0, 2)],
            0.0,
            r[(2, 2)],
            -r[(1, 2)],
            0.0,
            0.0,
            1.0,
        );
        proj_z * r
    }

    /// The tilt matrix and its inverse `Rᵀ P_z⁻¹`.
    fn new(tau_x: f64, tau_y: f64) -> Self {
        let r = Self::rotation(tau_x, tau_y);
        let inv_proj_z = Matrix3::new(
            1.0 / r[(2, 2)],
            0.0,
            r[(0, 2)] / r[(2, 2)],
            0.0,
            1.0 / r[(2, 2)],
            r[(1, 2)] / r[(2, 2)],
            0.0,
            0.0,
            1.0,
        );
        Self {
            m: Self::matrix(tau_x, tau_y),
            inv: r.transpose() * inv_proj_z,
        }
    }

    /// `m` applied to `(x, y, 1)`, dehomogenised (OpenCV: a zero third coordinate is left
    /// undivided).
    fn apply(m: &Matrix3<f64>, x: &Vector2<f64>) -> Vector2<f64> {
        let v = m * Vector3::new(x.x, x.y, 1.0);
        let w = if v.z != 0.0 { 1.0 / v.z } else { 1.0 };
        Vector2::new(v.x * w, v.y * w)
    }
}

/// A distortion with its active terms sorted out and the tilt matrix computed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Model {
    d: Distortion,
    kind: Kind,
    tilt: Option<Tilt>,
}

impl Model {
    fn new(d: Distortion) -> Self {
        let kind = Kind::of(&d);
        let tilt = (d.tau_x != 0.0 || d.tau_y != 0.0).then(|| Tilt::new(d.tau_x, d.tau_y));
        Self { d, kind, tilt }
    }

    /// The full distortion: lens terms, then the tilt.
    #[inline]
    fn distort(&self, x: &Vector2<f64>) -> Vector2<f64> {
        match self.kind {
            Kind::Zero => *x,
            Kind::BrownConrady => brown_conrady(&self.d, x),
            Kind::Full => {
                let lens = full_lens(&self.d, x);
                match &self.tilt {
                    Some(t) => Tilt::apply(&t.m, &lens),
                    None => lens,
                }
            }
        }
    }

    /// The Jacobian of the lens terms (everything but the tilt).
    fn lens_jacobian(&self, x: &Vector2<f64>) -> Matrix2<f64> {
        match self.kind {
            Kind::Zero => Matrix2::identity(),
            Kind::BrownConrady => brown_conrady_jacobian(&self.d, x),
            Kind::Full => full_lens_jacobian(&self.d, x),
        }
    }

    /// The lens terms only.
    fn lens(&self, x: &Vector2<f64>) -> Vector2<f64> {
        match self.kind {
            Kind::Zero => *x,
            Kind::BrownConrady => brown_conrady(&self.d, x),
            Kind::Full => full_lens(&self.d, x),
        }
    }

    /// Inverts [`Model::distort`]: the tilt exactly, the lens terms by damped Newton steps
    /// (see [`Camera::undistort_normalized`]).
    fn undistort(&self, xd: &Vector2<f64>) -> Result<Vector2<f64>> {
        if self.kind == Kind::Zero {
            return Ok(*xd);
        }
        let target = match &self.tilt {
            Some(t) => Tilt::apply(&t.inv, xd),
            None => *xd,
        };
        let fail = |iterations: usize, why: &str| CalibError::NoConvergence {
            what: "undistortion",
            iterations,
            detail: format!(
                "distorted normalised point ({}, {}): {why}; it is outside the range where \
                 the distortion is invertible",
                xd.x, xd.y
            ),
        };
        if !(target.x.is_finite() && target.y.is_finite()) {
            return Err(fail(0, "the tilt maps it to infinity"));
        }
        let scale = 1.0 + target.norm();
        let tol = 1e-14 * scale;
        let mut x = target;
        let mut jac = self.lens_jacobian(&x);
        let mut res = self.lens(&x) - target;
        let mut norm = res.norm();
        for it in 0..UNDISTORT_MAX_ITERATIONS {
            if norm <= tol {
                return accept(x, &jac).map_err(|why| fail(it, &why));
            }
            // A singular Jacobian means the distortion folds over here: not invertible.
            let Some(step) = jac.lu().solve(&res) else {
                return Err(fail(it, "the Jacobian of the distortion is singular"));
            };
            if step.norm() <= 1e-16 * (1.0 + x.norm()) && norm <= 1e-11 * scale {
                // Newton stalls at the rounding floor of the model.
                return accept(x, &jac).map_err(|why| fail(it, &why));
            }
            let mut t = 1.0;
            let mut improved = None;
            for _ in 0..UNDISTORT_MAX_HALVINGS {
                let cand = x - step * t;
                if cand.x.is_finite() && cand.y.is_finite() {
                    let r = self.lens(&cand) - target;
                    let n = r.norm();
                    if n < norm {
                        improved = Some((cand, r, n));
                        break;
                    }
                }
                t *= 0.5;
            }
            let Some((cand, r, n)) = improved else {
                if norm <= 1e-11 * scale {
                    // No step lowers the residual any more: converged to rounding.
                    return accept(x, &jac).map_err(|why| fail(it, &why));
                }
                return Err(fail(it, "no Newton step lowers the residual"));
            };
            x = cand;
            res = r;
            norm = n;
            jac = self.lens_jacobian(&x);
        }
        Err(fail(
            UNDISTORT_MAX_ITERATIONS,
            &format!("the residual is still {norm:e}"),
        ))
    }
}

/// A root of the lens distortion is the undistorted point when the distortion there is
/// locally like it is at the image centre (the identity): orientation kept (Jacobian
/// determinant > 0) and not turned over (trace > 0). A root beyond a fold of the polynomial,
/// where the radial or the tangential scale has changed sign, is a spurious preimage.
fn accept(x: Vector2<f64>, jac: &Matrix2<f64>) -> std::result::Result<Vector2<f64>, String> {
    let (det, trace) = (jac.determinant(), jac.trace());
    if det > 0.0 && trace > 0.0 {
        Ok(x)
    } else {
        Err(format!(
            "the preimage found, ({}, {}), lies beyond a fold of the distortion \
             (Jacobian determinant {det:e}, trace {trace:e})",
            x.x, x.y
        ))
    }
}

/// Brown–Conrady terms (k1, k2, p1, p2, k3): the cheap common case.
#[inline]
fn brown_conrady(d: &Distortion, x: &Vector2<f64>) -> Vector2<f64> {
    let (xx, yy) = (x.x, x.y);
    let r2 = xx * xx + yy * yy;
    let radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    Vector2::new(
        xx * radial + 2.0 * d.p1 * xx * yy + d.p2 * (r2 + 2.0 * xx * xx),
        yy * radial + d.p1 * (r2 + 2.0 * yy * yy) + 2.0 * d.p2 * xx * yy,
    )
}

/// The Jacobian of [`brown_conrady`] with respect to the normalised coordinates.
fn brown_conrady_jacobian(d: &Distortion, x: &Vector2<f64>) -> Matrix2<f64> {
    let (xx, yy) = (x.x, x.y);
    let r2 = xx * xx + yy * yy;
    let radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    // d(radial)/d(r²)
    let dr = d.k1 + r2 * (2.0 * d.k2 + 3.0 * d.k3 * r2);
    let (drx, dry) = (2.0 * xx * dr, 2.0 * yy * dr);
    Matrix2::new(
        radial + xx * drx + 2.0 * d.p1 * yy + 6.0 * d.p2 * xx,
        xx * dry + 2.0 * d.p1 * xx + 2.0 * d.p2 * yy,
        yy * drx + 2.0 * d.p1 * xx + 2.0 * d.p2 * yy,
        radial + yy * dry + 6.0 * d.p1 * yy + 2.0 * d.p2 * xx,
    )
}

/// Rational, tangential and thin-prism terms, evaluated as `cv::projectPoints` does.
#[inline]
fn full_lens(d: &Distortion, x: &Vector2<f64>) -> Vector2<f64> {
    let (xx, yy) = (x.x, x.y);
    let r2 = xx * xx + yy * yy;
    let r4 = r2 * r2;
    let r6 = r4 * r2;
    let a1 = 2.0 * xx * yy;
    let a2 = r2 + 2.0 * xx * xx;
    let a3 = r2 + 2.0 * yy * yy;
    let cdist = 1.0 + d.k1 * r2 + d.k2 * r4 + d.k3 * r6;
    let icdist2 = 1.0 / (1.0 + d.k4 * r2 + d.k5 * r4 + d.k6 * r6);
    Vector2::new(
        xx * cdist * icdist2 + d.p1 * a1 + d.p2 * a2 + d.s1 * r2 + d.s2 * r4,
        yy * cdist * icdist2 + d.p1 * a3 + d.p2 * a1 + d.s3 * r2 + d.s4 * r4,
    )
}

/// The Jacobian of [`full_lens`] with respect to the normalised coordinates.
fn full_lens_jacobian(d: &Distortion, x: &Vector2<f64>) -> Matrix2<f64> {
    let (xx, yy) = (x.x, x.y);
    let r2 = xx * xx + yy * yy;
    let num = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    let den = 1.0 + r2 * (d.k4 + r2 * (d.k5 + r2 * d.k6));
    let dnum = d.k1 + r2 * (2.0 * d.k2 + 3.0 * d.k3 * r2);
    let dden = d.k4 + r2 * (2.0 * d.k5 + 3.0 * d.k6 * r2);
    let g = num / den;
    // dg/d(r²), and the prism terms' derivatives with respect to r²
    let dg = (dnum * den - num * dden) / (den * den);
    let dpx = d.s1 + 2.0 * d.s2 * r2;
    let dpy = d.s3 + 2.0 * d.s4 * r2;
    Matrix2::new(
        g + 2.0 * xx * xx * dg + 2.0 * d.p1 * yy + 6.0 * d.p2 * xx + 2.0 * xx * dpx,
        2.0 * xx * yy * dg + 2.0 * d.p1 * xx + 2.0 * d.p2 * yy + 2.0 * yy * dpx,
        2.0 * xx * yy * dg + 2.0 * d.p1 * xx + 2.0 * d.p2 * yy + 2.0 * xx * dpy,
        g + 2.0 * yy * yy * dg + 6.0 * d.p1 * yy + 2.0 * d.p2 * xx + 2.0 * yy * dpy,
    )
}

/// A pinhole camera with distortion and an image size.
///
/// Zero and Brown–Conrady distortion take a fast path; the tilted-sensor model computes its
/// tilt matrix (two `sin_cos`) on each projection, which keeps the camera small and `Copy`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    intrinsics: Intrinsics,
    distortion: Distortion,
    kind: Kind,
    /// Length of the OpenCV coefficient vector the camera was built with (4, 5, 8, 12, 14).
    coefficients: u8,
    width: usize,
    height: usize,
}

impl Camera {
    /// A camera; focal lengths must be positive, every value finite and the tilt angles
    /// below 90°. Its OpenCV coefficient vector ([`Camera::opencv_distortion`]) is the
    /// shortest that holds every non-zero coefficient, at least 5 long.
    pub fn new(
        intrinsics: Intrinsics,
        distortion: Distortion,
        width: usize,
        height: usize,
    ) -> Result<Self> {
        Self::build(
            intrinsics,
            distortion,
            distortion.opencv_len(),
            width,
            height,
        )
    }

    /// A camera from OpenCV's calibration results: intrinsics (see
    /// [`Intrinsics::from_matrix`] for a camera matrix) and a distortion vector of 4, 5, 8,
    /// 12 or 14 coefficients, whose length the camera keeps.
    pub fn from_opencv(
        intrinsics: Intrinsics,
        coefficients: &[f64],
        width: usize,
        height: usize,
    ) -> Result<Self> {
        let d = Distortion::from_opencv(coefficients)?;
        Self::build(intrinsics, d, coefficients.len(), width, height)
    }

    fn build(
        intrinsics: Intrinsics,
        distortion: Distortion,
        coefficients: usize,
        width: usize,
        height: usize,
    ) -> Result<Self> {
        let i = intrinsics;
        crate::error::check_finite("camera parameter", &[i.fx, i.fy, i.cx, i.cy], 1)?;
        distortion.validate()?;
        if i.fx <= 0.0 || i.fy <= 0.0 {
            return Err(CalibError::InvalidArgument(format!(
                "focal lengths must be positive, got fx = {}, fy = {}",
                i.fx, i.fy
            )));
        }
        if width == 0 || height == 0 {
            return Err(CalibError::InvalidArgument(format!(
                "image size must be positive, got {width} x {height}"
            )));
        }
        Ok(Self {
            intrinsics,
            distortion,
            kind: Kind::of(&distortion),
            // One of OPENCV_DISTORTION_LENGTHS (at most 14).
            coefficients: coefficients as u8,
            width,
            height,
        })
    }

    /// An ideal (distortion-free) camera from a lens focal length and the pixel pitch (both in
    /// m), with the principal point at the image centre.
    pub fn from_lens(
        focal_length: f64,
        pixel_pitch: f64,
        width: usize,
        height: usize,
    ) -> Result<Self> {
        if !(focal_length > 0.0 && pixel_pitch > 0.0) {
            return Err(CalibError::InvalidArgument(format!(
                "focal length and pixel pitch must be positive, got {focal_length} and {pixel_pitch}"
            )));
        }
        let f = focal_length / pixel_pitch;
        Self::new(
            Intrinsics {
                fx: f,
                fy: f,
                cx: (width as f64 - 1.0) / 2.0,
                cy: (height as f64 - 1.0) / 2.0,
            },
            Distortion::default(),
            width,
            height,
        )
    }

    /// The paper's global camera (§4.3): MER-502-79U3M, 2048 x 2048 px of 3.45 µm, 5 mm lens
    /// (fx = fy ≈ 1449.3 px), no distortion.
    #[allow(
        clippy::expect_used,
        reason = "a fixed preset within every check of from_lens"
    )]
    pub fn paper_global() -> Self {
        Self::from_lens(
            5e-3,
            MER_502_PIXEL_PITCH,
            MER_502_RESOLUTION,
            MER_502_RESOLUTION,
        )
        .expect("valid preset")
    }

    /// The paper's local (eye-in-hand) camera (§4.3): MER-502-79U3M with a 9 mm lens
    /// (fx = fy ≈ 2608.7 px), no distortion.
    #[allow(
        clippy::expect_used,
        reason = "a fixed preset within every check of from_lens"
    )]
    pub fn paper_local() -> Self {
        Self::from_lens(
            9e-3,
            MER_502_PIXEL_PITCH,
            MER_502_RESOLUTION,
            MER_502_RESOLUTION,
        )
        .expect("valid preset")
    }

    /// The same camera with other distortion coefficients (as [`Camera::new`] takes them).
    pub fn with_distortion(&self, distortion: Distortion) -> Result<Self> {
        Self::new(self.intrinsics, distortion, self.width, self.height)
    }

    /// The intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The distortion coefficients.
    pub fn distortion(&self) -> &Distortion {
        &self.distortion
    }

    /// The distortion as an OpenCV coefficient vector, as long as the camera was built with
    /// (4, 5, 8, 12 or 14; see [`Camera::new`] and [`Camera::from_opencv`]).
    pub fn opencv_distortion(&self) -> Vec<f64> {
        self.distortion.to_array()[..usize::from(self.coefficients)].to_vec()
    }

    /// Image width, px.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Image height, px.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Whether a pixel lies on the sensor (within the outer pixel edges).
    pub fn in_image(&self, pixel: &Point2<f64>) -> bool {
        (-0.5..self.width as f64 - 0.5).contains(&pixel.x)
            && (-0.5..self.height as f64 - 0.5).contains(&pixel.y)
    }

    /// Projects a point in the camera frame (m) to a pixel. Points at or behind the camera
    /// plane (z <= 0) or non-finite points are errors. The pixel may lie outside the image.
    pub fn project(&self, p: &Point3<f64>) -> Result<Point2<f64>> {
        crate::error::check_finite("camera-frame point", p.coords.as_slice(), 3)?;
        if p.z <= 0.0 {
            return Err(CalibError::InvalidArgument(format!(
                "cannot project a point at z = {} (not in front of the camera)",
                p.z
            )));
        }
        let x = Vector2::new(p.x / p.z, p.y / p.z);
        let d = match self.kind {
            Kind::Zero => x,
            Kind::BrownConrady => brown_conrady(&self.distortion, &x),
            Kind::Full => {
                let d = &self.distortion;
                let lens = full_lens(d, &x);
                if d.tau_x != 0.0 || d.tau_y != 0.0 {
                    Tilt::apply(&Tilt::matrix(d.tau_x, d.tau_y), &lens)
                } else {
                    lens
                }
            }
        };
        let i = &self.intrinsics;
        Ok(Point2::new(i.fx * d.x + i.cx, i.fy * d.y + i.cy))
    }

    /// Inverts the distortion: the normalised coordinates whose distorted image is `xd`.
    ///
    /// The tilt is undone exactly; the lens terms by damped Newton steps from the tilt-free
    /// point (each step halved until it lowers the residual), iterated until the residual
    /// falls below 1e-14 (relative), or stalls at the rounding floor below 1e-11. Fails with
    /// [`CalibError::NoConvergence`] when that does not happen within 100 iterations, the
    /// Jacobian turns singular or the root lies beyond a fold of the distortion (where the
    /// Jacobian's determinant or trace is no longer positive): a point outside the range
    /// where the model is invertible.
    pub fn undistort_normalized(&self, xd: &Vector2<f64>) -> Result<Vector2<f64>> {
        if self.kind == Kind::Zero {
            return Ok(*xd);
        }
        Model::new(self.distortion).undistort(xd)
    }

    /// The undistorted normalised coordinates `(X/Z, Y/Z)` of the ray through a pixel.
    pub fn pixel_to_normalized(&self, pixel: &Point2<f64>) -> Result<Vector2<f64>> {
        crate::error::check_finite("pixel coordinate", pixel.coords.as_slice(), 2)?;
        let i = &self.intrinsics;
        self.undistort_normalized(&Vector2::new(
            (pixel.x - i.cx) / i.fx,
            (pixel.y - i.cy) / i.fy,
        ))
    }

    /// The camera-frame point seen at `pixel` at depth `z` (distance along the optical axis,
    /// m, positive).
    pub fn unproject(&self, pixel: &Point2<f64>, z: f64) -> Result<Point3<f64>> {
        if !(z.is_finite() && z > 0.0) {
            return Err(CalibError::InvalidArgument(format!(
                "depth must be positive and finite, got {z}"
            )));
        }
        let n = self.pixel_to_normalized(pixel)?;
        Ok(Point3::new(n.x * z, n.y * z, z))
    }

    /// Converts a depth image (row-major, `width * height` values of z in m, equal to the
    /// camera's image size) to camera-frame points. Pixels without a measurement (depth 0,
    /// negative or non-finite, as depth sensors report them) are skipped; the points come in
    /// row-major pixel order.
    pub fn depth_to_point_cloud(
        &self,
        depth: &[f64],
        width: usize,
        height: usize,
    ) -> Result<Vec<Point3<f64>>> {
        if width != self.width || height != self.height {
            return Err(CalibError::InvalidArgument(format!(
                "depth image is {width} x {height}, the camera {} x {}",
                self.width, self.height
            )));
        }
        if depth.len() != width * height {
            return Err(CalibError::WrongLength {
                what: "depth image",
                expected: width * height,
                got: depth.len(),
            });
        }
        let mut out = Vec::with_capacity(depth.len());
        for (k, &z) in depth.iter().enumerate() {
            if !(z.is_finite() && z > 0.0) {
                continue;
            }
            let pixel = Point2::new((k % width) as f64, (k / width) as f64);
            let n = self.pixel_to_normalized(&pixel)?;
            out.push(Point3::new(n.x * z, n.y * z, z));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Realistic coefficients of an OpenCV vector of length `n`.
    fn coefficients(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let ranges = [
            (-0.3, 0.05),
            (-0.05, 0.15),
            (-1e-3, 1e-3),
            (-1e-3, 1e-3),
            (-0.03, 0.03),
            (-0.1, 0.1),
            (-0.05, 0.05),
            (-0.01, 0.01),
            (-2e-3, 2e-3),
            (-2e-3, 2e-3),
            (-2e-3, 2e-3),
            (-2e-3, 2e-3),
            (-0.02, 0.02),
            (-0.02, 0.02),
        ];
        ranges[..n]
            .iter()
            .map(|&(a, b)| rng.random_range(a..b))
            .collect()
    }

    fn intrinsics() -> Intrinsics {
        Intrinsics {
            fx: 1210.5,
            fy: 1207.75,
            cx: 643.25,
            cy: 481.5,
        }
    }

    #[test]
    fn opencv_vectors_keep_their_length_and_order() {
        for n in OPENCV_DISTORTION_LENGTHS {
            let c = coefficients(n, n as u64);
            let cam = Camera::from_opencv(intrinsics(), &c, 1280, 960).unwrap();
            assert_eq!(cam.opencv_distortion(), c);
            let all = cam.distortion().to_array();
            assert_eq!(&all[..n], &c[..]);
            assert!(all[n..].iter().all(|&v| v == 0.0));
        }
        let d = Distortion::from_opencv(&coefficients(14, 1)).unwrap();
        assert_eq!(
            (d.k4, d.s3, d.tau_y),
            (d.to_array()[5], d.to_array()[10], d.to_array()[13])
        );
        // Camera::new picks the shortest vector holding every coefficient.
        let with = |d: Distortion| Camera::new(intrinsics(), d, 10, 10).unwrap();
        assert_eq!(with(Distortion::default()).opencv_distortion().len(), 5);
        assert_eq!(
            with(Distortion::brown_conrady(0.1, 0.0, 0.0, 0.0, 0.0))
                .opencv_distortion()
                .len(),
            5
        );
        let k6 = Distortion {
            k6: 0.01,
            ..Distortion::default()
        };
        assert_eq!(with(k6).opencv_distortion().len(), 8);
        let s2 = Distortion {
            s2: 1e-4,
            ..Distortion::default()
        };
        assert_eq!(with(s2).opencv_distortion().len(), 12);
        let tilt = Distortion {
            tau_x: 1e-3,
            ..Distortion::default()
        };
        assert_eq!(with(tilt).opencv_distortion().len(), 14);
    }

    #[test]
    fn the_fast_paths_are_chosen() {
        assert_eq!(Model::new(Distortion::default()).kind, Kind::Zero);
        let bc = Distortion::brown_conrady(-0.1, 0.01, 1e-4, 0.0, 0.0);
        assert_eq!(Model::new(bc).kind, Kind::BrownConrady);
        let full = Distortion { k4: 0.01, ..bc };
        assert_eq!(Model::new(full).kind, Kind::Full);
        assert!(Model::new(full).tilt.is_none());
        // The general formula agrees with the Brown–Conrady fast path.
        let x = Vector2::new(0.31, -0.22);
        let fast = brown_conrady(&bc, &x);
        let general = full_lens(&bc, &x);
        assert!((fast - general).norm() < 1e-16);
        assert!((brown_conrady_jacobian(&bc, &x) - full_lens_jacobian(&bc, &x)).norm() < 1e-15);
    }

    #[test]
    fn rational_and_prism_terms_follow_the_model() {
        let (x, y) = (0.3, -0.2);
        let r2: f64 = x * x + y * y;
        let d = Distortion {
            k1: 0.1,
            k4: 0.05,
            k5: -0.02,
            s1: 1e-3,
            s4: -2e-3,
            ..Distortion::default()
        };
        let g = (1.0 + 0.1 * r2) / (1.0 + 0.05 * r2 - 0.02 * r2 * r2);
        let want = Vector2::new(x * g + 1e-3 * r2, y * g - 2e-3 * r2 * r2);
        let got = d.distort(&Vector2::new(x, y));
        assert!((got - want).norm() < 1e-15, "{got} vs {want}");
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let d = Distortion::from_opencv(&coefficients(12, 7)).unwrap();
        let h = 1e-6;
        for &(x, y) in &[(0.0, 0.0), (0.31, -0.22), (-0.5, 0.4), (0.1, 0.45)] {
            let p = Vector2::new(x, y);
            let j = full_lens_jacobian(&d, &p);
            for k in 0..2 {
                let mut e = Vector2::zeros();
                e[k] = h;
                let col = (full_lens(&d, &(p + e)) - full_lens(&d, &(p - e))) / (2.0 * h);
                assert!(
                    (j.column(k) - col).norm() < 1e-8,
                    "{} vs {col}",
                    j.column(k)
                );
            }
        }
    }

    #[test]
    fn tilt_matrix_and_inverse() {
        let t = Tilt::new(0.015, -0.02);
        assert!((t.m * t.inv - Matrix3::identity()).norm() < 1e-15);
        // No tilt leaves the point alone; a tilt about x moves points along y only at x = 0.
        let none = Tilt::new(0.0, 0.0);
        assert!((none.m - Matrix3::identity()).norm() == 0.0);
        let p = Tilt::apply(&Tilt::new(0.02, 0.0).m, &Vector2::new(0.0, 0.3));
        assert!(p.x.abs() < 1e-16 && (p.y - 0.3).abs() > 1e-4);
    }

    #[test]
    fn undistortion_inverts_every_model() {
        for n in OPENCV_DISTORTION_LENGTHS {
            for seed in 0..4 {
                let c = coefficients(n, 100 * n as u64 + seed);
                let cam = Camera::from_opencv(intrinsics(), &c, 1280, 960).unwrap();
                let mut worst: f64 = 0.0;
                for i in 0..=16 {
                    for j in 0..=12 {
                        let px = Point2::new(80.0 * i as f64, 80.0 * j as f64);
                        let nrm = cam.pixel_to_normalized(&px).unwrap();
                        let back = cam.project(&Point3::new(nrm.x, nrm.y, 1.0)).unwrap();
                        worst = worst.max((back - px).norm());
                    }
                }
                assert!(worst < 1e-9, "{n} coefficients, seed {seed}: {worst:e} px");
            }
        }
    }

    #[test]
    fn undistortion_outside_the_invertible_range_is_an_error() {
        // x' = x (1 - r²) / (1 + 0.5 r²) peaks below 0.35: 0.6 has no preimage.
        let d = Distortion {
            k1: -1.0,
            k4: 0.5,
            ..Distortion::default()
        };
        let cam = Camera::new(intrinsics(), d, 100, 100).unwrap();
        let err = cam
            .undistort_normalized(&Vector2::new(0.6, 0.0))
            .unwrap_err();
        assert!(matches!(err, CalibError::NoConvergence { .. }), "{err}");
        assert!(err.to_string().contains("invertible"), "{err}");
    }

    #[test]
    fn bad_coefficients_and_matrices_are_errors() {
        for n in [0, 1, 3, 6, 7, 9, 10, 11, 13, 15] {
            let e = Distortion::from_opencv(&vec![0.0; n]).unwrap_err();
            assert!(e.to_string().contains(&format!("got {n}")), "{e}");
        }
        let mut c = vec![0.0; 8];
        c[6] = f64::NAN;
        assert!(Distortion::from_opencv(&c)
            .unwrap_err()
            .to_string()
            .contains("value 6"));
        let mut tilted = vec![0.0; 14];
        tilted[13] = 1.6;
        assert!(Camera::from_opencv(intrinsics(), &tilted, 10, 10).is_err());
        let nan = Distortion {
            s1: f64::NAN,
            ..Distortion::default()
        };
        assert!(Camera::new(intrinsics(), nan, 10, 10).is_err());

        let k = intrinsics().matrix();
        assert_eq!(Intrinsics::from_matrix(&k).unwrap(), intrinsics());
        for ((r, c), what) in [
            ((0, 1), "skew"),
            ((1, 0), "K[1][0]"),
            ((2, 0), "last row"),
            ((2, 1), "last row"),
            ((2, 2), "last row"),
            ((0, 0), "focal"),
        ] {
            let mut bad = k;
            bad[(r, c)] = if (r, c) == (0, 0) { -5.0 } else { 0.5 };
            let e = Intrinsics::from_matrix(&bad).unwrap_err().to_string();
            assert!(e.contains(what), "{e}");
        }
        let mut bad = k;
        bad[(1, 2)] = f64::INFINITY;
        assert!(Intrinsics::from_matrix(&bad)
            .unwrap_err()
            .to_string()
            .contains("[1][2]"));
    }
}
