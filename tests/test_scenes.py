"""Scene files: shipped scenes load, bad files name the bad field."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from envs.scenes import load_scene, shipped_scene_names

GOOD = {
    "schema_version": 1,
    "name": "tiny",
    "geometry": [
        {"kind": "box", "size": [1.0, 2.0, 0.5], "position": [0.0, 0.0, 0.25]},
        {
            "kind": "cylinder",
            "radius": 0.1,
            "height": 1.0,
            "position": [2, 0, 0.5],
            "label": "valve",
        },
    ],
    "robot": {
        "base_position": [0.0, 0.0, 0.4],
        "base_quaternion": [0, 0, 0, 1],
        "posture": "stand",
    },
}


def _write(tmp_path, data) -> str:
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    return str(path)


def test_shipped_scenes_load() -> None:
    assert "demo_stairs" in shipped_scene_names()
    for name in shipped_scene_names():
        scene = load_scene(name)
        mesh, owner = scene.mesh()
        assert mesh.is_watertight or len(scene.primitives) > 1
        assert len(owner) == len(mesh.faces)


def test_scene_geometry_has_the_right_bounds(tmp_path) -> None:
    scene = load_scene(_write(tmp_path, GOOD))
    mesh, owner = scene.mesh()
    np.testing.assert_allclose(mesh.bounds, [[-0.5, -1.0, 0.0], [2.1, 1.0, 1.0]], atol=1e-9)
    assert scene.labels() == ("box", "valve")
    assert set(owner) == {0, 1}


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("schema_version",), 7, "schema_version"),
        (("geometry", 0, "kind"), "sphere", r"geometry\[0\].kind"),
        (("geometry", 0, "size"), [1.0, -2.0, 0.5], r"geometry\[0\].size"),
        (("geometry", 1, "radius"), 0, r"geometry\[1\].radius"),
        (("geometry", 1, "position"), [0, 0], r"geometry\[1\].position"),
        (("robot", "posture"), "moonwalk", r"robot.posture"),
        (("robot", "base_position"), [0, "x", 1], r"robot.base_position"),
        # JSON's Infinity used to pass the "positive" check and break the mesh later.
        (("geometry", 1, "radius"), float("inf"), r"geometry\[1\].radius"),
        # A null angle raised TypeError, NaN was accepted until the robot was posed.
        (("robot", "posture"), {"FL_hip_roll": None}, r"robot.posture\['FL_hip_roll'\]"),
        (("robot", "posture"), {"FL_hip_roll": float("nan")}, r"robot.posture\['FL_hip_roll'\]"),
    ],
)
def test_bad_scene_files_name_the_field(tmp_path, path: tuple, value: object, message: str) -> None:
    data = copy.deepcopy(GOOD)
    target = data
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    with pytest.raises(ValueError, match=message):
        load_scene(_write(tmp_path, data))


def test_unknown_scene_name_lists_the_shipped_ones() -> None:
    with pytest.raises(ValueError, match="demo_stairs"):
        load_scene("no_such_scene")


@pytest.mark.parametrize("yaw", [np.pi / 2, -0.7, 3.0])
def test_a_yawed_base_turns_the_trunk_about_world_z(yaw: float) -> None:
    """A legacy yaw's quaternion turns about world z: the posed robot's trunk x axis points at
    (cos ψ, sin ψ, 0) (every shipped scene uses ψ = 0, so this is its only check)."""
    from envs.geometry import quaternion_to_matrix
    from envs.robot import Robot
    from envs.scenes.trajectory import Configuration
    from envs.scenes.validation import yaw_quaternion

    c = Configuration(np.array([0.5, -1.0, 0.4]), yaw_quaternion(yaw), np.zeros(28))
    np.testing.assert_allclose(
        quaternion_to_matrix(c.base_quaternion)[:, 0], [np.cos(yaw), np.sin(yaw), 0.0], atol=1e-12
    )
    with Robot() as robot:
        robot.set_configuration(c.base_position, c.base_quaternion, c.joint_angles)
        position, rotation = robot.link_pose(robot.link_names[0])
        np.testing.assert_allclose(position, c.base_position)
        np.testing.assert_allclose(rotation[:, 0], [np.cos(yaw), np.sin(yaw), 0.0], atol=1e-6)
        np.testing.assert_allclose(rotation[:, 2], [0.0, 0.0, 1.0], atol=1e-6)
        # A child link follows the turned trunk (its offset is turned by ψ about z; PyBullet
        # computes link poses in float32).
        child = robot.link_names[1]
        robot.set_configuration(c.base_position, (0, 0, 0, 1), c.joint_angles)
        level = robot.link_pose(child)[0] - c.base_position
        robot.set_configuration(c.base_position, c.base_quaternion, c.joint_angles)
        turned = robot.link_pose(child)[0] - c.base_position
        s, k = np.sin(yaw), np.cos(yaw)
        np.testing.assert_allclose(
            turned, [k * level[0] - s * level[1], s * level[0] + k * level[1], level[2]], atol=1e-6
        )
