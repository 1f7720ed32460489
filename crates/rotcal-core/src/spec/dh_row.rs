//! [`DhRowSpec`]: one D-H row as written in a TOML table or a Python dict, and
//! [`InertialSpec`], a link's mass properties.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{GeometrySpec, SpecError};
use crate::model::dh::DhRow;
use crate::model::{Inertia, JointKind, JointLimits};

/// A link's mass properties: `mass` (kg), `com` (m, link frame, default zero) and `inertia`
/// `[ixx, iyy, izz, ixy, ixz, iyz]` (kg·m²) about the centre of mass in link-frame axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertialSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    #[serde(default)]
    pub com: [f64; 3],
    /// `[ixx, iyy, izz, ixy, ixz, iyz]` about the centre of mass (kg·m²).
    pub inertia: [f64; 6],
}

impl InertialSpec {
    /// The checked inertia; `what` names it in errors.
    pub fn to_inertia(&self, what: &str) -> Result<Inertia, SpecError> {
        Inertia::from_components(self.mass, Vector3::from(self.com), self.inertia)
            .map_err(|e| SpecError::new(what, e.to_string()))
    }
}

/// The joint type of a row: `"revolute"` or `"prismatic"`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RowKind {
    /// A rotation about the row's z axis.
    #[default]
    Revolute,
    /// A translation along the row's z axis.
    Prismatic,
}

impl<'de> Deserialize<'de> for RowKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        match name.as_str() {
            "revolute" => Ok(Self::Revolute),
            "prismatic" => Ok(Self::Prismatic),
            _ => Err(serde::de::Error::custom(format!(
                "must be 'revolute' or 'prismatic', got '{name}'"
            ))),
        }
    }
}

/// One row of a modified or standard D-H table (see `model::dh` for the conventions).
///
/// Angles are given in radians or in degrees (`alpha` or `alpha_deg`, never both); position
/// limits of a revolute joint likewise (`lower` / `lower_deg`), of a prismatic joint in metres.
/// The geometry `a`, `d` and `alpha` (or `alpha_deg`) is required; absent limits are
/// unbounded; `theta_offset`, `damping` and `friction` default to zero.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DhRowSpec {
    /// Joint name (default `joint_<i>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `revolute` (default) or `prismatic`.
    #[serde(rename = "type", default)]
    pub kind: RowKind,
    /// Link length a (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
    /// Link twist (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Link twist (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_deg: Option<f64>,
    /// Link offset d (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<f64>,
    /// Constant added to the joint variable for theta (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_offset: Option<f64>,
    /// The same in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_offset_deg: Option<f64>,
    /// Lower position limit (rad or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper position limit (rad or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Lower position limit of a revolute joint (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower_deg: Option<f64>,
    /// Upper position limit of a revolute joint (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper_deg: Option<f64>,
    /// Velocity limit (rad/s or m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
    /// Effort limit (N·m or N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort: Option<f64>,
    /// Viscous friction coefficient.
    #[serde(default)]
    pub damping: f64,
    /// Coulomb friction.
    #[serde(default)]
    pub friction: f64,
    /// Mass properties of the row's link.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertial: Option<InertialSpec>,
    /// Collision geometry of the row's link, in its frame.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub collision: Vec<GeometrySpec>,
}

/// One of a radian field or a degree field (not both); `None` when neither is present.
fn angle(rad: Option<f64>, deg: Option<f64>, what: &str) -> Result<Option<f64>, String> {
    match (rad, deg) {
        (Some(_), Some(_)) => Err(format!(
            "give {what} either in radians or in degrees, not both"
        )),
        (Some(r), None) => Ok(Some(r)),
        (None, Some(d)) => Ok(Some(d.to_radians())),
        (None, None) => Ok(None),
    }
}

impl DhRowSpec {
    /// The row; `index` (0-based) names it in errors and gives the default name.
    pub fn to_row(&self, index: usize) -> Result<DhRow, SpecError> {
        let name = self
            .name
            .clone()
            .unwrap_or_else(|| format!("joint_{}", index + 1));
        let what = format!("joint {} ('{name}')", index + 1);
        let err = |m: String| SpecError::new(&what, m);
        let kind = match self.kind {
            RowKind::Revolute => JointKind::Revolute,
            RowKind::Prismatic => JointKind::Prismatic,
        };
        let (lower, upper) = match kind {
            JointKind::Revolute => (
                angle(self.lower, self.lower_deg, "the lower limit")
                    .map_err(err)?
                    .unwrap_or(f64::NEG_INFINITY),
                angle(self.upper, self.upper_deg, "the upper limit")
                    .map_err(err)?
                    .unwrap_or(f64::INFINITY),
            ),
            JointKind::Prismatic => {
                if self.lower_deg.is_some() || self.upper_deg.is_some() {
                    return Err(err(
                        "a prismatic joint's limits are lengths (lower/upper in m)".into(),
                    ));
                }
                (
                    self.lower.unwrap_or(f64::NEG_INFINITY),
                    self.upper.unwrap_or(f64::INFINITY),
                )
            }
        };
        let alpha = angle(self.alpha, self.alpha_deg, "alpha").map_err(err)?;
        let theta_offset = angle(self.theta_offset, self.theta_offset_deg, "the theta offset")
            .map_err(err)?
            .unwrap_or(0.0);
        let missing = |key: &str| err(format!("missing key '{key}'"));
        let a = self.a.ok_or_else(|| missing("a"))?;
        let alpha = alpha.ok_or_else(|| err("missing key 'alpha' (or 'alpha_deg')".into()))?;
        let d = self.d.ok_or_else(|| missing("d"))?;
        for (field, v) in [
            ("a", a),
            ("alpha", alpha),
            ("d", d),
            ("theta_offset", theta_offset),
            ("damping", self.damping),
            ("friction", self.friction),
        ] {
            if !v.is_finite() {
                return Err(err(format!("non-finite parameter {field} = {v}")));
            }
        }
        let inertia = self
            .inertial
            .as_ref()
            .map(|i| i.to_inertia(&what))
            .transpose()?;
        Ok(DhRow {
            name,
            kind,
            a,
            alpha,
            d,
            theta_offset,
            limits: JointLimits {
                lower,
                upper,
                velocity: self.velocity.unwrap_or(f64::INFINITY),
                effort: self.effort.unwrap_or(f64::INFINITY),
            },
            inertia,
            collision: self.collision.iter().map(|g| g.0.clone()).collect(),
            damping: self.damping,
            friction: self.friction,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_and_radians_give_one_row() {
        let deg: DhRowSpec =
            toml::from_str("name = \"j\"\na = 0.15\nalpha_deg = -90.0\nd = 0.4\nlower_deg = -90.0")
                .unwrap();
        let rad = DhRowSpec {
            name: Some("j".into()),
            a: Some(0.15),
            alpha: Some(-std::f64::consts::FRAC_PI_2),
            d: Some(0.4),
            lower: Some(-std::f64::consts::FRAC_PI_2),
            ..DhRowSpec::default()
        };
        assert_eq!(deg.to_row(0).unwrap(), rad.to_row(0).unwrap());
    }

    #[test]
    fn bad_rows_are_named() {
        let both = DhRowSpec {
            alpha: Some(0.0),
            alpha_deg: Some(0.0),
            ..DhRowSpec::default()
        };
        let e = both.to_row(2).unwrap_err().to_string();
        assert!(e.contains("joint 3") && e.contains("alpha"), "{e}");
        let nan = DhRowSpec {
            a: Some(0.0),
            alpha: Some(0.0),
            d: Some(f64::NAN),
            ..DhRowSpec::default()
        };
        assert!(nan
            .to_row(0)
            .unwrap_err()
            .to_string()
            .contains("non-finite parameter d"));
        let no_d = DhRowSpec {
            a: Some(0.0),
            alpha_deg: Some(90.0),
            ..DhRowSpec::default()
        };
        assert_eq!(no_d.to_row(0).unwrap_err().message, "missing key 'd'");
        let no_alpha = DhRowSpec {
            a: Some(0.0),
            d: Some(0.0),
            ..DhRowSpec::default()
        };
        assert!(no_alpha
            .to_row(0)
            .unwrap_err()
            .message
            .contains("alpha_deg"));
        assert!(toml::from_str::<DhRowSpec>("alpah = 1.0").is_err());
    }
}
