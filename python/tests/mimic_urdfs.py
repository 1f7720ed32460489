"""Generated URDFs with mimic joints, for the mimic-joint tests: a palletizer whose
parallelogram (two mimic joints on the chain, j4 = -q3 and j5 = -q2) keeps the flange level,
with a gripper whose second finger mimics the first off the chain, and a 4R chain with a mimic
of a mimic."""

from __future__ import annotations

INERTIA = '<inertia ixx="{a}" iyy="{b}" izz="{c}" ixy="0.001" ixz="-0.002" iyz="0.0015"/>'


def link(name: str, mass: float, com: str) -> str:
    inertia = INERTIA.format(a=0.05 * mass, b=0.06 * mass, c=0.04 * mass)
    return (
        f'<link name="{name}"><inertial><origin xyz="{com}" rpy="0.1 -0.2 0.3"/>'
        f'<mass value="{mass}"/>{inertia}</inertial></link>'
    )


def joint(name: str, kind: str, parent: str, child: str, xyz: str, axis: str, limits: tuple[float, float], mimic: str = "") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>'
        f'<limit lower="{limits[0]}" upper="{limits[1]}" effort="100" velocity="3"/>{mimic}</joint>'
    )


def mimic(leader: str, multiplier: float, offset: float) -> str:
    return f'<mimic joint="{leader}" multiplier="{multiplier}" offset="{offset}"/>'


def palletizer() -> str:
    links = [("turret", 8.0, "0 0 0.1"), ("upper", 6.0, "0.2 0 0.05"), ("fore", 4.0, "0.3 0 0"), ("wrist_a", 1.0, "0.02 0 -0.03"),
             ("wrist_b", 0.8, "0 0.01 -0.05"), ("flange", 0.5, "0 0 -0.02"), ("finger_l", 0.1, "0 0.01 -0.03"), ("finger_r", 0.1, "0 -0.01 -0.03")]
    joints = [
        joint("j1", "revolute", "base", "turret", "0 0 0.4", "0 0 1", (-3, 3)),
        joint("j2", "revolute", "turret", "upper", "0.1 0 0.3", "0 1 0", (-1.5, 1.5)),
        joint("j3", "revolute", "upper", "fore", "0 0 0.9", "0 1 0", (-2, 2)),
        joint("j4", "revolute", "fore", "wrist_a", "1.0 0 0", "0 1 0", (-2.5, 2.5), mimic("j3", -1, 0)),
        joint("j5", "revolute", "wrist_a", "wrist_b", "0.1 0 0", "0 1 0", (-1.0, 1.2), mimic("j2", -1, 0)),
        joint("j6", "revolute", "wrist_b", "flange", "0 0 -0.2", "0 0 1", (-3, 3)),
        '<joint name="tool0_fixed" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0 0 -0.05"/></joint>',
        joint("finger_l", "prismatic", "flange", "finger_l", "0 0.02 -0.05", "0 1 0", (0, 0.04)),
        joint("finger_r", "prismatic", "flange", "finger_r", "0 -0.02 -0.05", "0 1 0", (-0.04, 0), mimic("finger_l", -1, 0)),
    ]
    body = "".join(link(*spec) for spec in links) + '<link name="tool0"/>' + "".join(joints)
    return f'<?xml version="1.0"?><robot name="palletizer"><link name="base"/>{body}</robot>'


def mimic_of_mimic(resolved: bool) -> str:
    """j3 = 0.5 q2 + 0.2 and j4 = -2 q3 + 0.1; ``resolved`` writes j4 against j2 instead."""
    j4 = mimic("j2", -2 * 0.5, -2 * 0.2 + 0.1) if resolved else mimic("j3", -2, 0.1)
    links = [("a", 3.0, "0 0 0.1"), ("b", 2.0, "0.2 0 0"), ("c", 1.5, "0.1 0.05 0"), ("tip", 1.0, "0 0 0.05")]
    joints = [
        joint("j1", "revolute", "base", "a", "0 0 0.3", "0 0 1", (-3, 3)),
        joint("j2", "revolute", "a", "b", "0 0.1 0.2", "0 1 0", (-2, 2)),
        joint("j3", "revolute", "b", "c", "0.4 0 0", "1 0 1", (-3, 3), mimic("j2", 0.5, 0.2)),
        joint("j4", "revolute", "c", "tip", "0.3 0 0.1", "0 1 0", (-3, 3), j4),
    ]
    body = "".join(link(*spec) for spec in links) + "".join(joints)
    return f'<?xml version="1.0"?><robot name="mm"><link name="base"/>{body}</robot>'
