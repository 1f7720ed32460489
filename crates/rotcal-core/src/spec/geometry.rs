//! [`GeometrySpec`]: the file and dict form of a posed [`Geometry`], one flat table per shape.
//!
//! ```toml
//! shape = "box"              # box {size}, sphere {radius}, capsule {radius, length},
//! size = [0.4, 0.6, 0.3]     # cylinder {radius, length}, hexagonal_prism {circumradius,
//! xyz = [0.75, 0.0, 0.15]    # height}, convex_hull {points = [[x, y, z], ...]},
//! rpy_deg = [0.0, 0.0, 0.0]  # mesh (alias stl) {path, scale = [sx, sy, sz]}
//! ```
//!
//! The placement takes every form of [`PoseSpec`]: `xyz` with `rpy`, `rpy_deg` or
//! `quat_xyzw`, or `pose`, a 4 x 4 homogeneous matrix. Unknown keys and keys that the shape does
//! not have are errors, as are non-positive or non-finite sizes.

use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::{PoseSpec, SpecError};
use crate::model::{Geometry, Shape};

/// The shape names of the flat form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ShapeKind {
    Box,
    Sphere,
    Capsule,
    Cylinder,
    HexagonalPrism,
    ConvexHull,
    Mesh,
}

impl ShapeKind {
    /// Every kind by its name in files (`stl` is an alias of `mesh`).
    const NAMES: [(&'static str, ShapeKind); 8] = [
        ("box", Self::Box),
        ("sphere", Self::Sphere),
        ("capsule", Self::Capsule),
        ("cylinder", Self::Cylinder),
        ("hexagonal_prism", Self::HexagonalPrism),
        ("convex_hull", Self::ConvexHull),
        ("mesh", Self::Mesh),
        ("stl", Self::Mesh),
    ];

    fn parse(name: &str) -> Result<Self, String> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, k)| *k)
            .ok_or_else(|| {
                format!(
                    "unknown shape '{name}' (expected box, sphere, capsule, cylinder, \
                     hexagonal_prism, convex_hull, mesh or stl)"
                )
            })
    }

    fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, k)| *k == self)
            .map_or("mesh", |(n, _)| n)
    }
}

/// A posed shape as users write it (see the module docs); `.0` is the checked [`Geometry`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GeometryFields", into = "GeometryFields")]
pub struct GeometrySpec(pub Geometry);

/// The flat table as written; [`GeometrySpec`] converts from and to it.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GeometryFields {
    shape: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    size: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    circumradius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    height: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points: Option<Vec<[f64; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    path: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scale: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pose: Option<[[f64; 4]; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    xyz: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rpy: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rpy_deg: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    quat_xyzw: Option<[f64; 4]>,
}

impl GeometryFields {
    /// The shape-parameter keys that are present, by name.
    fn present(&self) -> Vec<&'static str> {
        [
            ("size", self.size.is_some()),
            ("radius", self.radius.is_some()),
            ("length", self.length.is_some()),
            ("circumradius", self.circumradius.is_some()),
            ("height", self.height.is_some()),
            ("points", self.points.is_some()),
            ("path", self.path.is_some()),
            ("scale", self.scale.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, p)| p.then_some(k))
        .collect()
    }

    fn into_geometry(self) -> Result<Geometry, SpecError> {
        let what = self
            .name
            .as_ref()
            .map(|n| format!("geometry '{n}'"))
            .unwrap_or_default();
        let err = |m: String| SpecError::new(&what, m);
        let kind = self
            .shape
            .as_deref()
            .ok_or_else(|| err("missing key 'shape'".into()))
            .and_then(|name| ShapeKind::parse(name).map_err(err))?;
        let (keys, optional): (&[&str], &[&str]) = match kind {
            ShapeKind::Box => (&["size"], &[]),
            ShapeKind::Sphere => (&["radius"], &[]),
            ShapeKind::Capsule | ShapeKind::Cylinder => (&["radius", "length"], &[]),
            ShapeKind::HexagonalPrism => (&["circumradius", "height"], &[]),
            ShapeKind::ConvexHull => (&["points"], &[]),
            ShapeKind::Mesh => (&["path"], &["scale"]),
        };
        let shape_name = kind.name();
        for key in self.present() {
            if !keys.contains(&key) && !optional.contains(&key) {
                return Err(err(format!(
                    "unknown key '{key}' for a {shape_name} (it takes {})",
                    keys.iter()
                        .chain(optional)
                        .copied()
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        let missing = |key: &str| err(format!("missing key '{key}' (a {shape_name} needs it)"));
        let shape = match kind {
            ShapeKind::Box => Shape::Box {
                size: Vector3::from(self.size.ok_or_else(|| missing("size"))?),
            },
            ShapeKind::Sphere => Shape::Sphere {
                radius: self.radius.ok_or_else(|| missing("radius"))?,
            },
            ShapeKind::Capsule => Shape::Capsule {
                radius: self.radius.ok_or_else(|| missing("radius"))?,
                length: self.length.ok_or_else(|| missing("length"))?,
            },
            ShapeKind::Cylinder => Shape::Cylinder {
                radius: self.radius.ok_or_else(|| missing("radius"))?,
                length: self.length.ok_or_else(|| missing("length"))?,
            },
            ShapeKind::HexagonalPrism => Shape::HexagonalPrism {
                circumradius: self.circumradius.ok_or_else(|| missing("circumradius"))?,
                height: self.height.ok_or_else(|| missing("height"))?,
            },
            ShapeKind::ConvexHull => Shape::ConvexHull {
                points: self
                    .points
                    .ok_or_else(|| missing("points"))?
                    .into_iter()
                    .map(Point3::from)
                    .collect(),
            },
            ShapeKind::Mesh => {
                let filename = self.path.ok_or_else(|| missing("path"))?;
                Shape::Mesh {
                    path: PathBuf::from(&filename),
                    filename,
                    scale: Vector3::from(self.scale.unwrap_or([1.0; 3])),
                }
            }
        };
        shape.validate().map_err(err)?;
        let origin = PoseSpec {
            matrix: self.pose,
            xyz: self.xyz,
            rpy: self.rpy,
            rpy_deg: self.rpy_deg,
            quat_xyzw: self.quat_xyzw,
        }
        .to_isometry(if what.is_empty() { "pose" } else { &what })?;
        Ok(Geometry {
            name: self.name,
            origin,
            shape,
        })
    }
}

impl TryFrom<GeometryFields> for GeometrySpec {
    type Error = SpecError;

    fn try_from(fields: GeometryFields) -> Result<Self, SpecError> {
        fields.into_geometry().map(GeometrySpec)
    }
}

impl From<GeometrySpec> for GeometryFields {
    fn from(GeometrySpec(g): GeometrySpec) -> Self {
        let pose = PoseSpec::from_isometry(&g.origin);
        let mut f = GeometryFields {
            name: g.name,
            xyz: pose.xyz,
            quat_xyzw: pose.quat_xyzw,
            ..GeometryFields::default()
        };
        match g.shape {
            Shape::Box { size } => {
                f.shape = Some(ShapeKind::Box.name().into());
                f.size = Some(size.into());
            }
            Shape::Sphere { radius } => {
                f.shape = Some(ShapeKind::Sphere.name().into());
                f.radius = Some(radius);
            }
            Shape::Capsule { radius, length } => {
                f.shape = Some(ShapeKind::Capsule.name().into());
                (f.radius, f.length) = (Some(radius), Some(length));
            }
            Shape::Cylinder { radius, length } => {
                f.shape = Some(ShapeKind::Cylinder.name().into());
                (f.radius, f.length) = (Some(radius), Some(length));
            }
            Shape::HexagonalPrism {
                circumradius,
                height,
            } => {
                f.shape = Some(ShapeKind::HexagonalPrism.name().into());
                (f.circumradius, f.height) = (Some(circumradius), Some(height));
            }
            Shape::ConvexHull { points } => {
                f.shape = Some(ShapeKind::ConvexHull.name().into());
                f.points = Some(points.iter().map(|p| [p.x, p.y, p.z]).collect());
            }
            Shape::Mesh {
                filename, scale, ..
            } => {
                f.shape = Some(ShapeKind::Mesh.name().into());
                f.path = Some(filename);
                f.scale = Some(scale.into());
            }
        }
        f
    }
}

impl GeometrySpec {
    /// The geometry with a relative mesh path resolved against `dir` (the folder of the file the geometry was
    /// read from); other shapes and absolute paths are unchanged.
    pub fn resolve_relative_to(self, dir: &Path) -> Geometry {
        let mut g = self.0;
        if let Shape::Mesh { path, .. } = &mut g.shape {
            if path.is_relative() {
                *path = dir.join(&*path);
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Geometry, String> {
        toml::from_str::<GeometrySpec>(text)
            .map(|s| s.0)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn flat_tables_become_geometry() {
        let g = parse("shape = \"box\"\nsize = [0.4, 0.6, 0.3]\nxyz = [1.0, 0.0, 0.15]\n").unwrap();
        assert_eq!(
            g.shape,
            Shape::Box {
                size: Vector3::new(0.4, 0.6, 0.3)
            }
        );
        assert_eq!(g.origin.translation.vector, Vector3::new(1.0, 0.0, 0.15));
        let stl = parse("shape = \"stl\"\npath = \"part.stl\"\n").unwrap();
        assert!(matches!(stl.shape, Shape::Mesh { scale, .. } if scale == Vector3::repeat(1.0)));
    }

    #[test]
    fn typos_extra_keys_and_bad_sizes_are_named() {
        let typo = parse("shape = \"box\"\nsize = [1.0, 1.0, 1.0]\nxzy = [1.0, 0.0, 0.0]\n");
        assert!(typo.unwrap_err().contains("xzy"));
        let extra = parse("shape = \"sphere\"\nradius = 0.1\nlength = 2.0\n").unwrap_err();
        assert!(
            extra.contains("unknown key 'length' for a sphere"),
            "{extra}"
        );
        let negative = parse("shape = \"capsule\"\nradius = 0.1\nlength = -2.0\n").unwrap_err();
        assert!(negative.contains("length"), "{negative}");
        let nan = parse("shape = \"sphere\"\nradius = nan\n").unwrap_err();
        assert!(nan.contains("radius"), "{nan}");
        let zero_scale = parse("shape = \"mesh\"\npath = \"a.stl\"\nscale = [1.0, 0.0, 1.0]\n");
        assert!(zero_scale.unwrap_err().contains("scale"));
        let nan_pose = parse("shape = \"sphere\"\nradius = 0.1\nxyz = [nan, 0.0, 0.0]\n");
        assert!(nan_pose.unwrap_err().contains("xyz"));
    }

    #[test]
    fn geometry_round_trips_through_its_flat_form() {
        let g = parse(
            "shape = \"cylinder\"\nname = \"post\"\nradius = 0.05\nlength = 1.2\n\
             xyz = [0.2, 0.3, 0.4]\nrpy_deg = [10.0, 20.0, 30.0]\n",
        )
        .unwrap();
        let text = toml::to_string(&GeometrySpec(g.clone())).unwrap();
        let back = parse(&text).unwrap();
        assert_eq!(back.shape, g.shape);
        assert_eq!(back.name, g.name);
        assert!(
            (back.origin.to_homogeneous() - g.origin.to_homogeneous())
                .abs()
                .max()
                < 1e-12
        );
    }
}
