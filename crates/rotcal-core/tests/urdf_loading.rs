//! Loading vendor URDFs as shipped: inconsistent inertias (warn, strict, balance), missing
//! visual and collision meshes, mimic joints, `package://` through the ROS environment
//! variables, and export with XML escaping.

use std::path::Path;

use rotcal_core::model::urdf::{
    load_urdf_str, InertiaPolicy, MimicPolicy, MissingMeshPolicy, UrdfOptions,
};
use rotcal_core::CoreError;

/// A two-link arm; `inertia` is link2's `<inertia .../>` attributes, `extra` goes into link2.
fn arm(inertia: &str, extra: &str, joint2_extra: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="link1">
    <inertial><mass value="2.0"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0 0 0.1" rpy="0.3 0 0"/><mass value="1.7"/><inertia {inertia}/></inertial>
    {extra}
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>{joint2_extra}
  </joint>
</robot>"#
    )
}

/// xArm6 link2's principal moments (off the triangle inequality by less than 1 %).
const XARM_LINK2: &str = r#"ixx="0.0269" iyy="0.003058" izz="0.02364" ixy="0" ixz="0" iyz="0""#;

fn load_str(
    text: &str,
    options: &UrdfOptions,
) -> rotcal_core::Result<rotcal_core::model::urdf::UrdfLoad> {
    load_urdf_str(text, "arm.urdf", None, options)
}

#[test]
fn inconsistent_inertia_loads_with_a_warning_and_fails_when_strict() {
    let text = arm(XARM_LINK2, "", "");
    let load = load_str(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(load.warnings.len(), 1, "{:?}", load.warnings);
    let w = &load.warnings[0];
    assert!(
        w.contains("link 'link2'")
            && w.contains("triangle inequality")
            && w.contains("kept as written"),
        "{w}"
    );
    // Kept as written: the trace of the tensor is preserved (rotation-invariant).
    let link2 = &load.robot.joints()[1].inertia;
    assert!((link2.inertia_com.trace() - (0.0269 + 0.003058 + 0.02364)).abs() < 1e-12);
    let strict = UrdfOptions {
        inertia: InertiaPolicy::Strict,
        ..UrdfOptions::default()
    };
    match load_urdf_str(&text, "arm.urdf", None, &strict) {
        Err(CoreError::Urdf { message, .. }) => {
            assert!(
                message.contains("link 'link2'") && message.contains("triangle"),
                "{message}"
            )
        }
        other => panic!("strict load accepted: {other:?}"),
    }
}

#[test]
fn balance_repairs_an_inconsistent_inertia() {
    let text = arm(XARM_LINK2, "", "");
    let options = UrdfOptions {
        inertia: InertiaPolicy::Balance,
        ..UrdfOptions::default()
    };
    let load = load_str(&text, &options).unwrap();
    assert!(
        load.warnings[0].contains("replaced by their mean"),
        "{:?}",
        load.warnings
    );
    let body = &load.robot.joints()[1].inertia;
    body.validate().unwrap();
    let mean = (0.0269 + 0.003058 + 0.02364) / 3.0;
    let eig = body.inertia_com.symmetric_eigenvalues();
    for e in eig.iter() {
        assert!((e - mean).abs() < 1e-12, "{eig:?}");
    }
    // A consistent inertia is left alone and gives no warning.
    let fine = arm(
        r#"ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0""#,
        "",
        "",
    );
    assert!(load_urdf_str(&fine, "arm.urdf", None, &options)
        .unwrap()
        .warnings
        .is_empty());
}

#[test]
fn negative_mass_is_an_error_under_every_policy() {
    let text = arm(XARM_LINK2, "", "").replace(r#"<mass value="1.7"/>"#, r#"<mass value="-1.7"/>"#);
    for inertia in [
        InertiaPolicy::Warn,
        InertiaPolicy::Balance,
        InertiaPolicy::Strict,
    ] {
        let options = UrdfOptions {
            inertia,
            ..UrdfOptions::default()
        };
        assert!(load_str(&text, &options).is_err(), "{inertia:?}");
    }
}

#[test]
fn missing_visual_meshes_never_stop_a_kinematic_load() {
    let extra = r#"<visual><geometry><mesh filename="package://arm_description/meshes/visual/link2.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://arm_description/meshes/collision/link2.stl"/></geometry></collision>"#;
    let text = arm(
        r#"ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0""#,
        extra,
        "",
    );
    let load = load_str(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(load.robot.dof(), 2);
    assert_eq!(load.skipped_meshes.len(), 2);
    assert!(load
        .warnings
        .iter()
        .any(|w| w.starts_with("visual mesh not found") && w.contains("link2.dae")));
    assert!(load
        .warnings
        .iter()
        .any(|w| w.starts_with("collision mesh not found") && w.contains("link2.stl")));
    // Asking for a complete collision model makes the missing collision mesh an error, and
    // only that one: the visual mesh is still not needed.
    let strict = UrdfOptions {
        missing_meshes: MissingMeshPolicy::Error,
        ..UrdfOptions::default()
    };
    match load_str(&text, &strict) {
        Err(CoreError::MissingMesh { link, filename, .. }) => {
            assert_eq!(link, "link2");
            assert!(filename.ends_with("link2.stl"), "{filename}");
        }
        other => panic!("strict collision load accepted: {other:?}"),
    }
    let visual_only = arm(
        r#"ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0""#,
        r#"<visual><geometry><mesh filename="package://arm_description/meshes/visual/link2.dae"/></geometry></visual>"#,
        "",
    );
    assert!(load_str(&visual_only, &strict).is_ok());
}

#[test]
fn package_paths_fall_back_to_ros_and_ament_environments() {
    let dir = std::env::temp_dir().join(format!("rotcal-pkg-{}", std::process::id()));
    let ros = dir.join("ros");
    let ament = dir.join("ament");
    let write = |path: &Path| {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, "solid t\nendsolid t\n").unwrap();
    };
    write(&ros.join("ros_pkg/meshes/a.stl"));
    write(&ament.join("share/ament_pkg/meshes/b.stl"));
    let extra = r#"<collision><geometry><mesh filename="package://ros_pkg/meshes/a.stl"/></geometry></collision>
    <collision><geometry><mesh filename="package://ament_pkg/meshes/b.stl"/></geometry></collision>"#;
    let text = arm(
        r#"ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0""#,
        extra,
        "",
    );
    let strict = UrdfOptions {
        missing_meshes: MissingMeshPolicy::Error,
        ..UrdfOptions::default()
    };
    // Both variables are set once, for this test only (no other test reads them).
    std::env::set_var(
        "ROS_PACKAGE_PATH",
        format!("/nonexistent:{}", ros.display()),
    );
    std::env::set_var("AMENT_PREFIX_PATH", ament.display().to_string());
    let load = load_str(&text, &strict);
    std::env::remove_var("ROS_PACKAGE_PATH");
    std::env::remove_var("AMENT_PREFIX_PATH");
    let load = load.unwrap();
    let meshes: Vec<_> = load
        .robot
        .frames()
        .iter()
        .flat_map(|f| f.geometry.collision.iter())
        .collect();
    assert_eq!(meshes.len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mimic_joints_follow_by_default_and_are_reported_when_independent() {
    let text = arm(
        r#"ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0""#,
        "",
        r#"<mimic joint="joint1" multiplier="-1" offset="0.1"/>"#,
    );
    // By default the mimic joint follows: one coordinate, no warning about it.
    let load = load_str(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(load.robot.dof(), 1);
    assert_eq!(load.robot.joints().len(), 2);
    assert!(
        load.warnings.iter().all(|w| !w.contains("mimics")),
        "{:?}",
        load.warnings
    );
    let independent = UrdfOptions {
        mimic: MimicPolicy::Independent,
        ..UrdfOptions::default()
    };
    let load = load_str(&text, &independent).unwrap();
    assert_eq!(load.robot.dof(), 2);
    assert!(
        load.warnings
            .iter()
            .any(|w| w.contains("joint 'joint2' mimics 'joint1'")
                && w.contains("multiplier -1")
                && w.contains("independent")),
        "{:?}",
        load.warnings
    );
    // A fixed joint with a <mimic> (the Panda's second finger in MotionBenchMaker's sphere
    // model) does not move, so there is nothing to warn about.
    let fixed = text.replace(
        r#"<joint name="joint2" type="revolute">"#,
        r#"<joint name="joint2" type="fixed">"#,
    );
    let load = load_str(&fixed, &independent).unwrap();
    assert_eq!(load.robot.dof(), 1);
    assert!(
        load.warnings.iter().all(|w| !w.contains("mimics")),
        "{:?}",
        load.warnings
    );
}

#[test]
fn export_escapes_names_so_they_round_trip() {
    let text = arm(
        r#"ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0""#,
        "",
        "",
    )
    .replace("\"link2\"", "\"link &amp; &lt;2&gt; &quot;q&quot;\"")
    .replace("\"joint1\"", "\"j&lt;1&gt; &amp; 'x'\"");
    let robot = load_str(&text, &UrdfOptions::default()).unwrap().robot;
    assert!(robot.frame_index("link & <2> \"q\"").is_ok());
    let exported = robot.to_urdf_string();
    let again = load_str(&exported, &UrdfOptions::default()).unwrap().robot;
    assert_eq!(robot.joint_names(), again.joint_names());
    assert!(again.frame_index("link & <2> \"q\"").is_ok());
    assert!(again.joint_index("j<1> & 'x'").is_ok());
    let q = [0.4, -0.7];
    let (dp, dr) = rotcal_core::math::pose_distance(&robot.fk(&q).unwrap(), &again.fk(&q).unwrap());
    assert!(dp < 1e-12 && dr < 1e-12);
}
