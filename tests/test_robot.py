"""Tests of the shipped robot model and the generic URDF Robot class."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet_data
import pytest

from envs.assets import warec_like
from envs.geometry import axis_angle_matrix, quaternion_to_matrix
from envs.robot import POSTURES, Robot, default_urdf_path

LIMBS = warec_like.LIMBS
JOINTS = warec_like.JOINTS


@pytest.fixture(scope="module")
def robot() -> Robot:
    with Robot() as r:
        yield r


def test_shipped_urdf_matches_generator() -> None:
    assert default_urdf_path().read_text() == warec_like.urdf_text()


def test_names_and_joint_count(robot: Robot) -> None:
    assert robot.name == "warec_like"
    assert robot.link_names[0] == "trunk"
    expected = {f"{limb}_{joint}" for limb in LIMBS for joint in JOINTS}
    assert len(robot.joint_names) == 28
    assert set(robot.joint_names) == expected
    links = set(robot.link_names)
    assert {f"{j}_link" for j in expected} <= links
    assert {f"{limb}_foot" for limb in LIMBS} <= links
    assert len(robot.link_names) == 1 + 28 + 4


def _urdf_fk(
    path: Path, base_position: np.ndarray, base_rotation: np.ndarray, angles: dict[str, float]
) -> dict[str, np.ndarray]:
    """Independent forward kinematics from the URDF XML: 4x4 world transform per link."""
    root = ET.parse(path).getroot()
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    base = np.eye(4)
    base[:3, :3], base[:3, 3] = base_rotation, base_position
    poses: dict[str, np.ndarray] = {}

    def pose(link: str) -> np.ndarray:
        if link not in poses:
            if link not in joints:
                poses[link] = base
            else:
                joint = joints[link]
                origin = joint.find("origin")
                assert origin.get("rpy") == "0 0 0"
                local = np.eye(4)
                local[:3, 3] = [float(v) for v in origin.get("xyz").split()]
                if joint.get("type") == "revolute":
                    axis = [float(v) for v in joint.find("axis").get("xyz").split()]
                    local[:3, :3] = axis_angle_matrix(axis, angles[joint.get("name")])
                poses[link] = pose(joint.find("parent").get("link")) @ local
        return poses[link]

    for link in root.findall("link"):
        pose(link.get("name"))
    return poses


def test_forward_kinematics_matches_hand_computation(robot: Robot) -> None:
    rng = np.random.default_rng(0)
    for _ in range(3):
        position = rng.uniform(-1, 1, 3)
        quaternion = rng.normal(size=4)
        angles = {name: rng.uniform(-1.5, 1.5) for name in robot.joint_names}
        robot.set_configuration(position, quaternion, angles)
        expected = _urdf_fk(robot.urdf_path, position, quaternion_to_matrix(quaternion), angles)
        for link, (p, r) in robot.link_poses().items():
            np.testing.assert_allclose(p, expected[link][:3, 3], atol=1e-6)
            np.testing.assert_allclose(r, expected[link][:3, :3], atol=1e-6)


def test_stand_pose_matches_reference_feet(robot: Robot) -> None:
    posture = POSTURES["stand"]
    robot.set_configuration((0, 0, 0), (0, 0, 0, 1), posture.joint_angles)
    # Reference model: foot (HOOK) origins at (+-0.9535, +-0.4126, -0.3583) relative to the hips.
    for limb in LIMBS:
        sx, sy = warec_like.limb_signs(limb)
        position, rotation = robot.link_pose(f"{limb}_foot")
        np.testing.assert_allclose(position, [sx * 0.9535, sy * 0.4126, -0.3583], atol=1e-4)
        np.testing.assert_allclose(rotation[:, 0], [0, 0, -sx], atol=1e-6)  # sole faces down


@pytest.mark.parametrize("name", ["stand", "crawl"])
def test_postures_put_soles_on_ground(robot: Robot, name: str) -> None:
    posture = POSTURES[name]
    robot.set_configuration((0, 0, posture.base_height), (0, 0, 0, 1), posture.joint_angles)
    vertices = robot.collision_vertices()
    z = vertices[robot.collision_faces].reshape(-1, 3, 3)[..., 2]
    assert z.min() == pytest.approx(0.0, abs=1e-6)
    touching = np.unique(robot.face_link[np.any(np.abs(z) < 1e-6, axis=1)])
    assert {robot.link_names[k] for k in touching} == {f"{limb}_foot" for limb in LIMBS}
    for joint, (lower, upper) in robot.joint_limits.items():
        assert lower <= posture.joint_angles[joint] <= upper


def _mirror_name(name: str, limb: str, flip_x: bool, flip_y: bool) -> str:
    front = (limb[0] == "F") != flip_x
    left = (limb[1] == "L") != flip_y
    return ("F" if front else "R") + ("L" if left else "R") + name[2:]


def _world_aabbs(robot: Robot) -> dict[str, np.ndarray]:
    poses = robot.link_poses()
    out = {}
    for name, mesh in robot.link_meshes().items():
        p, r = poses[name]
        v = mesh.vertices @ r.T + p
        out[name] = np.stack([v.min(axis=0), v.max(axis=0)])
    return out


@pytest.mark.parametrize(("flip_x", "flip_y"), [(True, False), (False, True), (True, True)])
def test_mirror_symmetry(robot: Robot, flip_x: bool, flip_y: bool) -> None:
    mirror = np.array([-1.0 if flip_x else 1.0, -1.0 if flip_y else 1.0, 1.0])
    rng = np.random.default_rng(1)
    limits = robot.joint_limits
    for joint in robot.joint_names:
        limb = joint[:2]
        other = _mirror_name(joint, limb, flip_x, flip_y)
        sign = warec_like.mirror_sign(limb, joint[3:]) * warec_like.mirror_sign(
            other[:2], joint[3:]
        )
        np.testing.assert_allclose(sorted(sign * np.array(limits[joint])), limits[other])
    for trial in range(3):
        angles = {}
        if trial > 0:
            for joint in robot.joint_names:
                if joint.startswith("FL"):
                    lo, hi = limits[joint]
                    angles[joint] = rng.uniform(max(lo, -2.0), min(hi, 2.0))
            for joint in list(angles):
                for limb in LIMBS[1:]:
                    sign = warec_like.mirror_sign("FL", joint[3:]) * warec_like.mirror_sign(
                        limb, joint[3:]
                    )
                    angles[limb + joint[2:]] = sign * angles[joint]
        robot.set_configuration((0, 0, 0), (0, 0, 0, 1), np.zeros(28))
        robot.set_configuration(joint_angles=angles)
        boxes = _world_aabbs(robot)
        for name, box in boxes.items():
            other = name if name == "trunk" else _mirror_name(name, name[:2], flip_x, flip_y)
            mirrored = np.sort(box * mirror, axis=0)
            np.testing.assert_allclose(mirrored, boxes[other], atol=1e-9, err_msg=name)


def test_zero_pose_bulk_matches_reference(robot: Robot) -> None:
    robot.set_configuration((0, 0, 0), (0, 0, 0, 1), np.zeros(28))
    mesh, face_link = robot.collision_mesh()
    assert len(face_link) == len(mesh.faces)
    np.testing.assert_allclose(
        mesh.bounds, [[-1.356, -0.2609, -0.11], [1.356, 0.2609, 0.1301]], atol=2e-3
    )


def test_errors(robot: Robot) -> None:
    with pytest.raises(ValueError, match="valid joints"):
        robot.set_configuration(joint_angles={"FL_elbow": 0.0})
    with pytest.raises(ValueError, match="valid links"):
        robot.link_pose("head")
    with pytest.raises(ValueError, match="shape"):
        robot.set_configuration(joint_angles=np.zeros(27))
    with pytest.raises(ValueError, match="NaN"):
        robot.set_configuration(base_position=(0, np.nan, 0))
    with pytest.raises(ValueError, match="shape"):
        robot.set_configuration(base_orientation=(0, 0, 1))
    joint = robot.joint_names[3]
    before = robot.joint_angles
    with pytest.raises(ValueError, match=rf"joint_angles\['{joint}'\] contains NaN"):
        robot.set_configuration(joint_angles={robot.joint_names[0]: 0.1, joint: np.nan})
    with pytest.raises(ValueError, match=rf"joint_angles\['{joint}'\] must have shape"):
        robot.set_configuration(joint_angles={joint: [0.1, 0.2]})
    # None and strings used to raise TypeError (or an unnamed ValueError) from numpy.
    with pytest.raises(ValueError, match=rf"joint_angles\['{joint}'\]"):
        robot.set_configuration(joint_angles={joint: None})
    with pytest.raises(ValueError, match=rf"joint_angles\['{joint}'\] must be a number"):
        robot.set_configuration(joint_angles={joint: "fast"})
    with pytest.raises(ValueError, match=rf"joint_angles\['{joint}'\] must have shape"):
        robot.set_configuration(joint_angles={joint: [0.1, 0.2], robot.joint_names[0]: 0.0})
    np.testing.assert_array_equal(robot.joint_angles, before)  # a rejected call changes nothing
    robot.set_configuration(joint_angles={joint: 0.25, robot.joint_names[0]: -0.5})
    assert robot.joint_angles[3] == 0.25 and robot.joint_angles[0] == -0.5
    robot.set_configuration(joint_angles=before)


def test_base_orientation_is_normalised(robot: Robot) -> None:
    """A quaternion of any positive length means its direction: (0, 0, s, 2c) is a yaw."""
    yaw = 0.8
    robot.set_configuration((0, 0, 0), (0, 0, 2 * np.sin(yaw / 2), 2 * np.cos(yaw / 2)))
    np.testing.assert_allclose(robot.base_orientation, [0, 0, np.sin(yaw / 2), np.cos(yaw / 2)])
    _, rotation = robot.link_pose(robot.link_names[0])
    np.testing.assert_allclose(rotation, axis_angle_matrix((0, 0, 1), yaw), atol=1e-12)
    robot.set_configuration((0, 0, 0), (0, 0, 0, 1))


@pytest.mark.parametrize("urdf", ["laikago/laikago_toes_zup.urdf", "a1/a1.urdf"])
def test_other_quadrupeds_load(urdf: str) -> None:
    with Robot(Path(pybullet_data.getDataPath()) / urdf) as other:
        assert len(other.joint_names) == 12
        other.set_configuration((1.0, 2.0, 0.5), (0, 0, 0, 1))
        mesh, face_link = other.collision_mesh()
        assert len(mesh.faces) > 0
        assert set(np.unique(face_link)) <= set(range(len(other.link_names)))
        poses = other.link_poses()
        assert set(poses) == set(other.link_names)
        # Each child of the base sits at its joint's URDF origin (zero angles, level base).
        base = other.link_names[0]
        children = 0
        model = ET.parse(Path(pybullet_data.getDataPath()) / urdf).getroot()
        for joint in model.findall("joint"):  # not the transmissions' joint references
            if joint.find("parent").get("link") != base:
                continue
            origin = joint.find("origin")
            xyz = [
                float(v)
                for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()
            ]
            child = joint.find("child").get("link")
            np.testing.assert_allclose(poses[child][0], np.add([1.0, 2.0, 0.5], xyz), atol=1e-6)
            children += 1
        assert children >= 4
        # The posed mesh follows the base: it sits around the base position.
        assert np.all(mesh.bounds[0] < [1.0, 2.0, 0.5]) and np.all(mesh.bounds[1] > [1.0, 2.0, 0.5])


def test_closed_robot_raises() -> None:
    r = Robot()
    r.close()
    with pytest.raises(RuntimeError, match="closed"):
        r.link_pose("trunk")


def test_base_with_inertial_offset() -> None:
    """a1's trunk has its centre of mass off the link origin: poses must use the URDF frames."""
    with Robot(Path(pybullet_data.getDataPath()) / "a1/a1.urdf") as a1:
        yaw = 0.6
        a1.set_configuration((1.0, 2.0, 0.5), (0, 0, np.sin(yaw / 2), np.cos(yaw / 2)))
        position, rotation = a1.link_pose("FR_hip")
        base_rotation = axis_angle_matrix((0, 0, 1), yaw)
        # URDF: FR_hip_joint origin xyz="0.183 -0.047 0" in the trunk frame.
        np.testing.assert_allclose(
            position, [1.0, 2.0, 0.5] + base_rotation @ [0.183, -0.047, 0], atol=1e-6
        )
        # The trunk's collision box is centred on the trunk frame, not on its centre of mass.
        trunk = a1.link_meshes()["trunk"]
        np.testing.assert_allclose(trunk.bounds.mean(axis=0), 0.0, atol=1e-9)
        np.testing.assert_allclose(trunk.extents, [0.267, 0.194, 0.114], atol=1e-9)


def test_unloadable_urdf_names_the_file(tmp_path: Path) -> None:
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="x"><link name="a"><oops')
    missing_mesh = tmp_path / "missing_mesh.urdf"
    missing_mesh.write_text(
        '<robot name="x"><link name="a"><collision><geometry>'
        '<mesh filename="/nonexistent/m.stl"/></geometry></collision></link></robot>'
    )
    for path in (broken, missing_mesh):
        with pytest.raises(ValueError, match=f"cannot load URDF {path}"):
            Robot(path)
