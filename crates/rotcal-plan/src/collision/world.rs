//! Obstacles of an arm scene and their broad phase (a parry BVH over the obstacles' boxes).

use std::path::Path;

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query;
use parry3d_f64::shape::{Shape as ParryShape, SharedShape};
use rotcal_core::mesh::TriMesh;
use rotcal_core::model::{Geometry, Shape};

use super::convert::{point_to_vector, to_pose};
use crate::error::{PlanError, Result};

/// A posed obstacle: a core [`Geometry`] whose origin is its pose in the world. Scene files and
/// Python dicts describe it with the one schema of `rotcal_core::spec::GeometrySpec`.
pub type Obstacle = Geometry;

/// Build the parry shape; meshes from files are read here.
pub(crate) fn build_shape(shape: &Shape) -> Result<SharedShape> {
    shape.validate().map_err(PlanError::InvalidGeometry)?;
    Ok(match shape {
        Shape::Box { size } => SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
        Shape::Sphere { radius } => SharedShape::ball(*radius),
        Shape::Capsule { radius, length } => SharedShape::capsule_z(length / 2.0, *radius),
        // parry cylinders run along y; a fixed rotation is folded in by `local_frame`.
        Shape::Cylinder { radius, length } => SharedShape::cylinder(length / 2.0, *radius),
        Shape::HexagonalPrism {
            circumradius,
            height,
        } => {
            let pts: Vec<Vector> = (0..12)
                .map(|k| {
                    let t = std::f64::consts::PI / 3.0 * (k % 6) as f64;
                    let z = if k < 6 { -height / 2.0 } else { height / 2.0 };
                    Vector::new(circumradius * t.cos(), circumradius * t.sin(), z)
                })
                .collect();
            hull(&pts)?
        }
        Shape::ConvexHull { points } => {
            hull(&points.iter().map(point_to_vector).collect::<Vec<_>>())?
        }
        Shape::Mesh { path, scale, .. } => {
            let (vertices, indices) = mesh_vertices(path, scale)?;
            SharedShape::trimesh(vertices, indices)
                .map_err(|e| PlanError::InvalidGeometry(format!("{}: {e:?}", path.display())))?
        }
    })
}

/// The scaled vertices and triangle indices of a mesh file.
pub(crate) fn mesh_vertices(
    path: &Path,
    scale: &Vector3<f64>,
) -> Result<(Vec<Vector>, Vec<[u32; 3]>)> {
    let mesh = TriMesh::read(path)?.scaled(scale);
    let vertices = mesh
        .vertices()
        .iter()
        .map(|v| Vector::new(v.x, v.y, v.z))
        .collect();
    Ok((vertices, mesh.triangles().to_vec()))
}

pub(crate) fn hull(points: &[Vector]) -> Result<SharedShape> {
    if points.iter().any(|p| !p.is_finite()) {
        return Err(PlanError::InvalidGeometry("non-finite hull point".into()));
    }
    SharedShape::convex_hull(points).ok_or_else(|| {
        PlanError::InvalidGeometry(format!("degenerate convex hull of {} points", points.len()))
    })
}

/// parry's cylinders are along y; rotcal's (URDF's) along z.
pub(crate) fn local_frame(shape: &Shape) -> Isometry3<f64> {
    match shape {
        Shape::Cylinder { .. } => Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2),
        _ => Isometry3::identity(),
    }
}

/// The obstacles of a scene with a BVH over their world boxes.
pub struct CollisionWorld {
    obstacles: Vec<Obstacle>,
    shapes: Vec<SharedShape>,
    poses: Vec<Pose>,
    boxes: Vec<Aabb>,
    bvh: Bvh,
}

impl std::fmt::Debug for CollisionWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionWorld")
            .field("obstacles", &self.shapes.len())
            .finish()
    }
}

impl CollisionWorld {
    /// Build the scene; errors on degenerate shapes or unreadable meshes.
    pub fn new(obstacles: &[Obstacle]) -> Result<Self> {
        let mut shapes = Vec::with_capacity(obstacles.len());
        let mut poses = Vec::with_capacity(obstacles.len());
        let mut boxes = Vec::with_capacity(obstacles.len());
        for o in obstacles {
            let shape = build_shape(&o.shape)?;
            let pose = to_pose(&(o.origin * local_frame(&o.shape)));
            boxes.push(shape.compute_aabb(&pose));
            shapes.push(shape);
            poses.push(pose);
        }
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
        Ok(Self {
            obstacles: obstacles.to_vec(),
            shapes,
            poses,
            boxes,
            bvh,
        })
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether the scene is empty.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// The obstacles the scene was built from.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Whether `shape` at `pose` (world box `aabb`, already loosened by `padding`) comes within
    /// `padding` of any obstacle.
    pub(crate) fn collides(
        &self,
        shape: &dyn ParryShape,
        pose: &Pose,
        aabb: &Aabb,
        padding: f64,
    ) -> bool {
        if self.shapes.len() <= 8 {
            return (0..self.shapes.len())
                .any(|i| self.boxes[i].intersects(aabb) && self.narrow(i, shape, pose, padding));
        }
        self.bvh
            .intersect_aabb(aabb)
            .any(|i| self.narrow(i as usize, shape, pose, padding))
    }

    /// Whether a ball (centre, radius already including padding, world box `aabb`) touches any
    /// obstacle: one exact point-distance query per overlapping obstacle.
    pub(crate) fn collides_ball(&self, center: Vector, radius: f64, aabb: &Aabb) -> bool {
        let hit =
            |i: usize| self.shapes[i].distance_to_point(&self.poses[i], center, true) <= radius;
        if self.shapes.len() <= 8 {
            return (0..self.shapes.len()).any(|i| self.boxes[i].intersects(aabb) && hit(i));
        }
        self.bvh.intersect_aabb(aabb).any(|i| hit(i as usize))
    }

    fn narrow(&self, i: usize, shape: &dyn ParryShape, pose: &Pose, padding: f64) -> bool {
        if padding > 0.0 {
            query::distance(pose, shape, &self.poses[i], &*self.shapes[i].0)
                .map_or(true, |d| d.distance <= padding)
        } else {
            query::intersection_test(pose, shape, &self.poses[i], &*self.shapes[i].0)
                .map_or(true, |r| r.intersecting)
        }
    }

    /// Smallest distance from `shape` at `pose` to any obstacle (0 when touching or
    /// penetrating, `+inf` for an empty scene). Unsupported shape pairs count as touching.
    pub(crate) fn distance(&self, shape: &dyn ParryShape, pose: &Pose) -> f64 {
        (0..self.shapes.len())
            .map(|i| {
                query::distance(pose, shape, &self.poses[i], &*self.shapes[i].0)
                    .map_or(0.0, |d| d.distance)
            })
            .fold(f64::INFINITY, f64::min)
    }
}
