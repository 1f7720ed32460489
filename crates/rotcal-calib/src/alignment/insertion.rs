//! Clearance and the insertion check: after alignment the robot drives the shaft along its
//! own axis into the hole; the shaft enters when its axis stays within the radial clearance
//! `(hole diameter − shaft diameter) / 2` at the hole's mouth and at the insertion depth
//! (the tilt widens the shaft's section by `r (1/cos θ − 1)`, counted too).

use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

/// The outcome of the insertion check of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Insertion {
    /// Radial clearance, mm.
    pub clearance_mm: f64,
    /// Radial offset of the shaft (axis offset plus tilt widening) at the mouth, mm.
    pub mouth_offset_mm: f64,
    /// The same at the insertion depth, mm.
    pub depth_offset_mm: f64,
    /// Angle between the shaft and the hole axis, °.
    pub tilt_deg: f64,
    /// Whether the shaft enters: both offsets within the clearance and the shaft pointing
    /// into the hole.
    pub inserted: bool,
}

impl Insertion {
    /// The larger of the two offsets, mm (what a clearance must exceed for this run to insert).
    pub fn required_clearance_mm(&self) -> f64 {
        self.mouth_offset_mm.max(self.depth_offset_mm)
    }
}

/// Checks the insertion of a shaft of `shaft_diameter` (m) whose true TCP (tip, tool z along
/// the shaft towards the hole) is `tcp_in_hole` in the frame of a hole (z out of the hole,
/// origin at the mouth centre) of `hole_diameter`, to `depth` (m) below the mouth.
pub fn check(
    tcp_in_hole: &Isometry3<f64>,
    shaft_diameter: f64,
    hole_diameter: f64,
    depth: f64,
) -> Insertion {
    let clearance = 0.5 * (hole_diameter - shaft_diameter);
    let tip = tcp_in_hole.translation.vector;
    let u: Vector3<f64> = tcp_in_hole.rotation * Vector3::z();
    let cos_tilt = -u.z;
    let tilt = cos_tilt.clamp(-1.0, 1.0).acos();
    let offset_at = |z: f64| {
        if cos_tilt <= 1e-6 {
            return f64::INFINITY;
        }
        // tip + s u reaches the plane z at s = (tip.z − z) / cos_tilt.
        let s = (tip.z - z) / cos_tilt;
        let p = tip + u * s;
        p.xy().norm() + 0.5 * shaft_diameter * (1.0 / cos_tilt - 1.0)
    };
    let (mouth, bottom) = (offset_at(0.0), offset_at(-depth));
    Insertion {
        clearance_mm: clearance * 1e3,
        mouth_offset_mm: mouth * 1e3,
        depth_offset_mm: bottom * 1e3,
        tilt_deg: tilt.to_degrees(),
        inserted: mouth <= clearance && bottom <= clearance,
    }
}

/// The fraction of `required` clearances (mm, one per run; ∞ for runs that did not end at a
/// pose) that each of `clearances` (mm) admits: the insertion success rate against clearance.
pub fn success_rate(required: &[f64], clearances: &[f64]) -> Vec<f64> {
    let n = required.len().max(1) as f64;
    clearances
        .iter()
        .map(|c| required.iter().filter(|r| **r <= *c).count() as f64 / n)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn pose(x: f64, tilt: f64) -> Isometry3<f64> {
        // Tool z pointing down the hole (−z), tilted about x.
        let r = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI + tilt);
        Isometry3::from_parts(Translation3::new(x, 0.0, 0.02), r)
    }

    #[test]
    fn offset_and_tilt_decide_the_insertion() {
        // Centred and straight: enters any positive clearance.
        let c = check(&pose(0.0, 0.0), 9.95e-3, 10.01e-3, 0.015);
        assert!(c.inserted && c.mouth_offset_mm.abs() < 1e-12, "{c:?}");
        assert!((c.clearance_mm - 0.03).abs() < 1e-12);
        // 0.04 mm off: not into the 0.03 mm clearance, but into 0.115 mm.
        assert!(!check(&pose(4e-5, 0.0), 9.95e-3, 10.01e-3, 0.015).inserted);
        assert!(check(&pose(4e-5, 0.0), 9.95e-3, 10.18e-3, 0.015).inserted);
        // A tilt of 0.2° moves the axis by 15 mm · tan(0.2°) ≈ 0.05 mm at depth.
        let t = check(&pose(0.0, 0.2f64.to_radians()), 9.95e-3, 10.01e-3, 0.015);
        assert!(
            !t.inserted && t.depth_offset_mm > t.mouth_offset_mm,
            "{t:?}"
        );
        assert!((t.tilt_deg - 0.2).abs() < 1e-9);
        // Pointing away from the hole never inserts.
        let away = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.02),
            UnitQuaternion::identity(),
        );
        assert!(!check(&away, 9.95e-3, 10.01e-3, 0.015).inserted);
        let rates = success_rate(&[0.01, 0.02, 0.05, f64::INFINITY], &[0.0, 0.015, 0.03, 1.0]);
        assert_eq!(rates, vec![0.0, 0.25, 0.5, 0.75]);
    }
}
