//! Pinhole camera with Brown–Conrady distortion: projection, unprojection (iterative
//! undistortion) and depth image to point cloud.
//!
//! Camera frame: z along the optical axis (forward), x to the right, y down the image. A
//! point `(X, Y, Z)` with `Z > 0` has normalised coordinates `(x, y) = (X/Z, Y/Z)`, distorted
//! by (r² = x² + y²)
//!
//! ```text
//! x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
//! y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y
//! ```
//!
//! and lands on pixel `(u, v) = (fx x_d + cx, fy y_d + cy)` (OpenCV's model and coefficient
//! order). Pixel centres sit at integer coordinates, so the centre of a `w x h` image is
//! `((w - 1) / 2, (h - 1) / 2)`.

use nalgebra::{Matrix2, Point2, Point3, Vector2};

use crate::error::{CalibError, Result};

/// Pixel pitch of the paper's cameras (Daheng MER-502-79U3M), m.
pub const MER_502_PIXEL_PITCH: f64 = 3.45e-6;
/// Sensor width and height of the paper's cameras, pixels.
pub const MER_502_RESOLUTION: usize = 2048;

/// Iteration cap of [`Camera::undistort_normalized`].
const UNDISTORT_MAX_ITERATIONS: usize = 50;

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

/// Brown–Conrady distortion coefficients (OpenCV order k1, k2, p1, p2, k3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Distortion {
    /// Radial r² coefficient.
    pub k1: f64,
    /// Radial r⁴ coefficient.
    pub k2: f64,
    /// First tangential coefficient.
    pub p1: f64,
    /// Second tangential coefficient.
    pub p2: f64,
    /// Radial r⁶ coefficient.
    pub k3: f64,
}

impl Distortion {
    /// True when every coefficient is zero (an ideal pinhole).
    pub fn is_zero(&self) -> bool {
        [self.k1, self.k2, self.p1, self.p2, self.k3]
            .iter()
            .all(|&c| c == 0.0)
    }

    /// Applies the distortion to normalised coordinates.
    pub fn distort(&self, x: &Vector2<f64>) -> Vector2<f64> {
        let (xx, yy) = (x.x, x.y);
        let r2 = xx * xx + yy * yy;
        let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        Vector2::new(
            xx * radial + 2.0 * self.p1 * xx * yy + self.p2 * (r2 + 2.0 * xx * xx),
            yy * radial + self.p1 * (r2 + 2.0 * yy * yy) + 2.0 * self.p2 * xx * yy,
        )
    }

    /// The Jacobian of [`Distortion::distort`] with respect to the normalised coordinates.
    fn jacobian(&self, x: &Vector2<f64>) -> Matrix2<f64> {
        let (xx, yy) = (x.x, x.y);
        let r2 = xx * xx + yy * yy;
        let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        // d(radial)/d(r²)
        let dr = self.k1 + r2 * (2.0 * self.k2 + 3.0 * self.k3 * r2);
        let (drx, dry) = (2.0 * xx * dr, 2.0 * yy * dr);
        Matrix2::new(
            radial + xx * drx + 2.0 * self.p1 * yy + 6.0 * self.p2 * xx,
            xx * dry + 2.0 * self.p1 * xx + 2.0 * self.p2 * yy,
            yy * drx + 2.0 * self.p1 * xx + 2.0 * self.p2 * yy,
            radial + yy * dry + 6.0 * self.p1 * yy + 2.0 * self.p2 * xx,
        )
    }
}

/// A pinhole camera with distortion and an image size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    intrinsics: Intrinsics,
    distortion: Distortion,
    width: usize,
    height: usize,
}

impl Camera {
    /// A camera; focal lengths must be positive and every value finite.
    pub fn new(
        intrinsics: Intrinsics,
        distortion: Distortion,
        width: usize,
        height: usize,
    ) -> Result<Self> {
        let i = intrinsics;
        let d = distortion;
        crate::error::check_finite(
            "camera parameter",
            &[i.fx, i.fy, i.cx, i.cy, d.k1, d.k2, d.p1, d.p2, d.k3],
            1,
        )?;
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
    pub fn paper_local() -> Self {
        Self::from_lens(
            9e-3,
            MER_502_PIXEL_PITCH,
            MER_502_RESOLUTION,
            MER_502_RESOLUTION,
        )
        .expect("valid preset")
    }

    /// The same camera with other distortion coefficients.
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
        let d = self.distortion.distort(&Vector2::new(p.x / p.z, p.y / p.z));
        let i = &self.intrinsics;
        Ok(Point2::new(i.fx * d.x + i.cx, i.fy * d.y + i.cy))
    }

    /// Inverts the distortion: the normalised coordinates whose distorted image is `xd`.
    /// Newton's method from `xd`; fails with [`CalibError::NoConvergence`] when the Jacobian
    /// turns singular or the residual does not fall below 1e-14 (relative) within 50
    /// iterations (a point outside the range where the distortion polynomial is invertible).
    pub fn undistort_normalized(&self, xd: &Vector2<f64>) -> Result<Vector2<f64>> {
        if self.distortion.is_zero() {
            return Ok(*xd);
        }
        let tol = 1e-14 * (1.0 + xd.norm());
        let mut x = *xd;
        for _ in 0..UNDISTORT_MAX_ITERATIONS {
            let r = self.distortion.distort(&x) - xd;
            if r.norm() <= tol {
                return Ok(x);
            }
            // A singular Jacobian means the distortion folds over here: not invertible.
            let Some(step) = self.distortion.jacobian(&x).lu().solve(&r) else {
                break;
            };
            x -= step;
            if !(x.x.is_finite() && x.y.is_finite()) {
                break;
            }
        }
        Err(CalibError::NoConvergence {
            what: "undistortion",
            iterations: UNDISTORT_MAX_ITERATIONS,
            detail: format!(
                "distorted normalised point ({}, {}) is outside the invertible range",
                xd.x, xd.y
            ),
        })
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
