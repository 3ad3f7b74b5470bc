"""Symmetry: parent map and f_mult on a symmetric toy robot; mirrored sensors are mirror images."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from envs.robot import POSTURES, Robot
from placement.candidates import generate_candidates
from placement.config import CandidateConfig, load_config
from placement.symmetry import build_symmetry, identity_map, mirror_matrix, sensor_rotation


def test_sensor_rotation_is_yaw_pitch_roll_in_the_optical_frame() -> None:
    theta = np.random.default_rng(0).uniform(-1, 1, (5, 3))
    expected = Rotation.from_euler("YXZ", theta[:, ::-1]).as_matrix()
    np.testing.assert_allclose(sensor_rotation(theta), expected, atol=1e-12)


def corner_robot(tmp_path) -> Robot:
    """A trunk with four identical feet at (+-0.5, +-0.3, 0): symmetric about x = 0 and y = 0."""
    links, joints = [], []
    for name, x, y in (("a", 0.5, 0.3), ("b", 0.5, -0.3), ("c", -0.5, 0.3), ("d", -0.5, -0.3)):
        links.append(
            f'<link name="{name}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" '
            'iyy="1" iyz="0" izz="1"/></inertial><collision><geometry><box size="0.2 0.2 0.2"/>'
            "</geometry></collision></link>"
        )
        joints.append(
            f'<joint name="j{name}" type="fixed"><parent link="trunk"/><child link="{name}"/>'
            f'<origin xyz="{x} {y} 0"/></joint>'
        )
    path = tmp_path / "corners.urdf"
    path.write_text(
        '<?xml version="1.0"?><robot name="corners"><link name="trunk"><inertial>'
        '<mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
        '<collision><geometry><box size="0.4 0.2 0.2"/></geometry></collision></link>'
        + "".join(links + joints)
        + "</robot>"
    )
    return Robot(path)


def test_parent_map_and_multiplier_on_a_symmetric_toy(tmp_path) -> None:
    with corner_robot(tmp_path) as robot:
        config = CandidateConfig(spacing=1.0)  # one candidate per visible face
        candidates = generate_candidates(robot, config)
        symmetry = build_symmetry(robot, candidates, ("x", "y"))
    links = [c.link for c in candidates]
    # Trunk: +-x and +-y faces pair up, +z and -z are their own images; each corner face has its
    # three mirror images on the other corners.
    orbits = {}
    for k, p in enumerate(symmetry.parent):
        orbits.setdefault(int(p), []).append(k)
    sizes = sorted(len(o) for o in orbits.values())
    assert len(candidates) == 30 and symmetry.n_parents == 10
    assert sizes == [1, 1, 2, 2] + [4] * 6
    for orbit in orbits.values():
        if len(orbit) == 4:
            assert sorted(links[j] for j in orbit) == ["a", "b", "c", "d"]
            assert len({candidates[j].face[1] for j in orbit}) == 1  # mirrors keep the axis
    assert set(np.unique(symmetry.f_mult)) <= {-1.0, 1.0}
    np.testing.assert_array_equal(symmetry.f_mult[symmetry.parents], 1.0)


def test_identity_map_keeps_every_candidate() -> None:
    symmetry = identity_map(5)
    u = np.array([[True, False, True, False, True]])
    theta = np.arange(15.0).reshape(1, 5, 3)
    expanded_u, expanded_theta = symmetry.expand(u, theta)
    np.testing.assert_array_equal(expanded_u, u)
    np.testing.assert_array_equal(expanded_theta, theta)


@pytest.fixture(scope="module")
def shipped():
    config = load_config()
    with Robot() as robot:
        candidates = generate_candidates(robot, config.candidates)
        symmetry = build_symmetry(robot, candidates, config.symmetry_planes)
        zero = POSTURES["zero"]
        robot.set_configuration((0, 0, 0), (0, 0, 0, 1), zero.joint_angles)
        poses = [robot.link_pose(c.link) for c in candidates]
    return candidates, symmetry, poses


def test_shipped_robot_has_about_a_third_as_many_parents(shipped) -> None:
    candidates, symmetry, _ = shipped
    assert len(candidates) == 48
    assert symmetry.n_parents == 13


def test_mirrored_sensors_are_mirror_images(shipped) -> None:
    candidates, symmetry, poses = shipped
    rng = np.random.default_rng(1)
    theta_parents = rng.uniform(-1, 1, (1, symmetry.n_parents, 3))
    _, theta = symmetry.expand(np.ones((1, symmetry.n_parents), bool), theta_parents)
    frames = []
    positions = []
    for c, (origin, rotation), angles in zip(candidates, poses, theta[0], strict=True):
        frames.append(rotation @ c.base_rotation @ sensor_rotation(angles))
        positions.append(origin + rotation @ c.position)
    group = {
        name: m
        for name, m in (
            ("x", mirror_matrix("x")),
            ("y", mirror_matrix("y")),
            ("xy", mirror_matrix("x") @ mirror_matrix("y")),
        )
    }
    children = np.flatnonzero(symmetry.parent != np.arange(len(candidates)))
    assert len(children) == len(candidates) - symmetry.n_parents
    for j in children:
        k = symmetry.parent[j]
        matches = [
            m
            for m in group.values()
            if np.allclose(m @ positions[k], positions[j], atol=1e-6)
            and np.allclose(m @ frames[k][:, 2], frames[j][:, 2], atol=1e-9)
            and np.isclose(abs((m @ frames[k][:, 0]) @ frames[j][:, 0]), 1.0, atol=1e-9)
        ]
        assert matches, f"{candidates[j].name} is not a mirror image of {candidates[k].name}"
