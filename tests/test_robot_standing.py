"""A y-up robot (pybullet_data's laikago: base y up, z forward) stands on its feet in a scene.

Both ways a scene can stand a described robot: the static ``robot`` entry that
``python -m envs.robots stand`` prints (base quaternion + joint map), and a ``motion`` stance
generated at load time by IK; at t = 0 every foot's contact point is within 1 cm of the ground.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from envs.robot import Robot
from envs.robots.__main__ import main as robots_main
from envs.robots.description import load_description
from envs.scenes.scene import load_scene

GROUND = {"kind": "box", "size": [6, 6, 0.1], "position": [0, 0, -0.05], "label": "ground"}


@pytest.fixture(scope="module")
def laikago(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("laikago") / "laikago.yaml"
    robots_main(["describe", "pybullet_data:laikago/laikago_toes.urdf", "--output", str(path)])
    assert load_description(path).up_axis == "+y"
    return path


def feet_heights(description, scene) -> np.ndarray:
    with Robot(description) as robot:
        scene.apply(robot, 0.0)
        heights = []
        for limb in description.limbs:
            origin, rotation = robot.link_pose(limb.end_effector)
            heights.append((origin + rotation @ np.array(limb.contact_point))[2])
        lowest = robot.collision_vertices()[:, 2].min()
    return np.array(heights), lowest


def write_scene(folder: Path, body: dict) -> Path:
    path = folder / "scene.json"
    scene = {"schema_version": 1, "name": "stand", "description": "", "geometry": [GROUND]}
    path.write_text(json.dumps(scene | body))
    return path


def test_static_entry_stands_a_y_up_robot(laikago: Path, tmp_path: Path, capsys) -> None:
    robots_main(["stand", str(laikago)])
    entry = json.loads(capsys.readouterr().out)
    assert not np.allclose(entry["base_quaternion"], [0, 0, 0, 1])  # the base is turned up
    description = load_description(laikago)
    with Robot(description) as robot:
        joints = robot.joint_names
    scene = load_scene(write_scene(tmp_path, {"robot": entry}), joints, description)
    heights, lowest = feet_heights(description, scene)
    assert np.all(np.abs(heights) < 0.01) and lowest == pytest.approx(0.0, abs=1e-6)


def test_generated_stance_stands_a_y_up_robot(laikago: Path, tmp_path: Path) -> None:
    description = load_description(laikago)
    motion = {"motion": {"gait": "stand", "position": [0.0, 0.0], "heading": 0.0}}
    scene = load_scene(write_scene(tmp_path, motion), None, description)
    heights, lowest = feet_heights(description, scene)
    assert np.all(np.abs(heights) < 0.01), heights
    assert lowest > -0.01
