"""Vendor URDFs as shipped: inconsistent inertias, missing meshes, URDF text, escaping."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import rotcal

# Link 2 carries the xArm6 link2 principal moments, which miss the triangle inequality by < 1 %.
ARM = """<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <link name="link1">
    <inertial><mass value="2.0"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://arm_description/meshes/visual/link1.dae"/></geometry></visual>
  </link>
  <link name="{link2}">
    <inertial><origin xyz="0 0 0.1" rpy="0.3 0 0"/><mass value="1.7"/>
      <inertia ixx="0.0269" iyy="0.003058" izz="0.02364" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="{link2}"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
</robot>"""


def arm(name: str = "arm", link2: str = "link2") -> str:
    return ARM.format(name=name, link2=link2)


def test_inconsistent_inertia_warns_and_strict_refuses() -> None:
    with pytest.warns(UserWarning) as record:
        robot = rotcal.Robot.from_urdf_string(arm())
    messages = [str(w.message) for w in record]
    assert any("link 'link2'" in m and "triangle inequality" in m for m in messages), messages
    assert any("visual mesh not found" in m and "link1.dae" in m for m in messages), messages
    assert robot.dof == 2
    with pytest.raises(rotcal.RotcalError, match="link 'link2'.*triangle inequality"):
        rotcal.Robot.from_urdf_string(arm(), strict=True)
    with pytest.raises(rotcal.RotcalError, match="exclude each other"):
        rotcal.Robot.from_urdf_string(arm(), strict=True, balance_inertia=True)


def test_balanced_inertia_matches_the_mean_of_the_moments() -> None:
    with pytest.warns(UserWarning, match="replaced by their mean"):
        robot = rotcal.Robot.from_urdf_string(arm(), balance_inertia=True)
    raw = np.diag([0.0269, 0.003058, 0.02364])
    mean = np.trace(raw) / 3
    # Gravity torque of joint 2 depends on mass and COM only; the mass matrix entry of joint 2
    # about its own axis is I_yy(balanced, rotated) + m d^2 = mean + m * 0.1^2 (COM on z).
    m = rotcal.dynamics.mass_matrix(robot, np.zeros(2))
    np.testing.assert_allclose(m[1, 1], mean + 1.7 * 0.1**2, rtol=1e-12)


def test_missing_visual_meshes_load_for_kinematics() -> None:
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        robot = rotcal.Robot.from_urdf_string(arm(), balance_inertia=True, strict=False)
    assert any("link1.dae" in str(w.message) for w in record)
    np.testing.assert_allclose(robot.fk(np.zeros(2))[:3, 3], [0.0, 0.0, 0.5], atol=1e-15)


def test_names_with_xml_characters_round_trip() -> None:
    name = 'cell & <arm> "7"'
    link2 = "link <2> & 'b'"
    text = arm(name="cell &amp; &lt;arm&gt; &quot;7&quot;", link2="link &lt;2&gt; &amp; &apos;b&apos;")
    with pytest.warns(UserWarning):
        robot = rotcal.Robot.from_urdf_string(text)
    assert robot.name == name
    exported = robot.to_urdf()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = rotcal.Robot.from_urdf_string(exported, tip=link2)
    assert again.name == name
    assert again.joint_names == robot.joint_names
    q = np.array([0.3, -0.8])
    np.testing.assert_allclose(again.fk(q), robot.fk(q), atol=1e-12)
