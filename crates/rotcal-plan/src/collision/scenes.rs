//! Built-in arm scenes.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::world::Obstacle;
use rotcal_core::model::Shape;

/// Three workstations around rotcal6 (base at the origin, joint 1 limited to ±90°): tables
/// (0.4 x 0.6 x 0.3 m boxes, top at z = 0.3 m) centred 0.75 m from the base at azimuths
/// -75°, 0° and +75°, a 0.6 m high post (cylinder, radius 0.08 m) between each pair of
/// neighbouring tables at 0.55 m, and the floor (a 3 x 3 m slab just below z = 0).
pub fn three_workstations() -> Vec<Obstacle> {
    let at = |azimuth_deg: f64, radius: f64, z: f64| {
        let a = azimuth_deg.to_radians();
        Isometry3::from_parts(
            Translation3::new(radius * a.cos(), radius * a.sin(), z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a),
        )
    };
    let mut scene: Vec<Obstacle> = [-75.0, 0.0, 75.0]
        .iter()
        .map(|&az| {
            Obstacle::new(
                Shape::Box {
                    size: Vector3::new(0.4, 0.6, 0.3),
                },
                at(az, 0.75, 0.15),
            )
        })
        .collect();
    for az in [-37.5, 37.5] {
        scene.push(Obstacle::new(
            Shape::Cylinder {
                radius: 0.08,
                length: 0.6,
            },
            at(az, 0.55, 0.3),
        ));
    }
    scene.push(Obstacle::new(
        Shape::Box {
            size: Vector3::new(3.0, 3.0, 0.1),
        },
        Isometry3::translation(0.0, 0.0, -0.06),
    ));
    scene
}
