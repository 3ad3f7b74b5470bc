"""Each physical check fires on a crafted bad scene; joints are checked against the robot."""

from __future__ import annotations

import copy
import json
import re
import warnings

import numpy as np
import pytest

from envs.design import load_design
from envs.rig import CameraRig, default_design_path
from envs.robot import POSTURES
from envs.scenes import load_scene
from envs.scenes.checks import MAX_SPEED, check_scene, inside_depth
from envs.scenes.geometry import Primitive
from envs.scheduling import SensorSchedulingEnv

STAND = POSTURES["stand"]
JOINTS = tuple(sorted(STAND.joint_angles))
HEIGHT = STAND.base_height
FAST = {"image_scale": 0.3, "resolution": 0.1, "map_size": 6.0}


def _walk(speed: float = 0.25, duration: float = 8.0, cyclic: bool = False) -> dict:
    """A scene walking along +x at ``speed`` m/s for ``duration`` s over an open floor."""
    angles = [STAND.joint_angles[j] for j in JOINTS]
    return {
        "schema_version": 1,
        "name": "walk",
        "geometry": [
            {"kind": "box", "size": [60, 60, 0.1], "position": [0, 0, -0.05], "label": "ground"},
            {"kind": "box", "size": [0.3, 0.3, 0.3], "position": [3, 2, 0.15], "label": "crate"},
        ],
        "trajectory": {
            "cyclic": cyclic,
            "joint_names": list(JOINTS),
            "keyframes": [
                {
                    "time": t,
                    "base_position": [speed * t, 0.0, HEIGHT],
                    "base_quaternion": [0, 0, 0, 1],
                    "joint_angles": angles,
                }
                for t in (0.0, duration / 2, duration)
            ],
        },
    }


def _load(tmp_path, data):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    return path, load_scene(path)


def _messages(findings, severity):
    return [str(f) for f in findings if f.severity == severity]


def test_inside_depth_matches_sampling_for_a_turned_box_and_cylinder() -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, (4000, 3))
    for primitive in (
        Primitive("box", (0.8, 0.4, 0.6), (0.1, -0.1, 0.0), (0.3, -0.5, 1.0), "b"),
        Primitive("cylinder", (0.3, 0.9), (0.0, 0.2, 0.1), (1.2, 0.1, 0.0), "c"),
    ):
        inside = primitive.mesh().contains(points)  # trimesh's ray test, an independent one
        depth = inside_depth(primitive, points)
        near_surface = np.abs(depth) < 1e-2  # the 32-gon cylinder differs there
        assert np.array_equal((depth > 0)[~near_surface], inside[~near_surface])


def test_a_plausible_scene_has_no_findings(tmp_path) -> None:
    _, scene = _load(tmp_path, _walk())
    assert check_scene(scene, map_size=15.0, episode_duration=8.0) == []


def test_too_fast_motion_is_an_error_naming_the_keyframe(tmp_path) -> None:
    _, scene = _load(tmp_path, _walk(speed=25.0, duration=0.4))
    (error,) = _messages(check_scene(scene), "error")
    assert "keyframes[1]" in error and "25 m/s" in error and f"at most {MAX_SPEED}" in error


def test_a_cyclic_trajectory_that_does_not_close_is_an_error(tmp_path) -> None:
    _, scene = _load(tmp_path, _walk(cyclic=True))
    assert any("scene.trajectory.cyclic" in m for m in _messages(check_scene(scene), "error"))


def test_a_base_buried_in_a_box_is_an_error(tmp_path) -> None:
    data = _walk()
    data["geometry"].append(
        {"kind": "box", "size": [1, 1, 1], "position": [1.0, 0, 0.5], "label": "rock"}
    )
    _, scene = _load(tmp_path, data)
    (error,) = _messages(check_scene(scene), "error")
    assert "base is" in error and "geometry[2] (a box labelled 'rock')" in error
    # The base (x = t/4 m) enters the rock's face x = 0.5 m at t = 2 s: the first sample past
    # the 1 cm contact tolerance is reported.
    first = float(re.search(r"at t = ([0-9.]+) s", error).group(1))
    assert 2.0 < first < 2.0 + 0.25


def test_leaving_the_map_is_an_error(tmp_path) -> None:
    _, scene = _load(tmp_path, _walk(speed=2.5, duration=40.0))  # 100 m
    errors = _messages(check_scene(scene, map_size=15.0), "error")
    assert any("leaves the mapped 15 m cube" in m for m in errors)
    assert check_scene(scene, map_size=250.0) == []


def test_short_and_long_trajectories_warn_saying_which(tmp_path) -> None:
    _, scene = _load(tmp_path, _walk(duration=8.0))
    (short,) = _messages(check_scene(scene, episode_duration=10.0), "warning")
    assert "shorter than the episode" in short and "last 2 s" in short
    (long,) = _messages(check_scene(scene, episode_duration=2.0), "warning")
    assert "much longer than the episode" in long and "first 2 s of its 8 s" in long
    assert check_scene(scene, episode_duration=5.0) == []


def test_a_camera_inside_geometry_is_an_error_from_the_env(tmp_path) -> None:
    """A 6 cm cube around one camera's optical centre: the base is clear, that camera is not."""
    data = _walk(speed=0.0)
    _, scene = _load(tmp_path, data)
    rig = CameraRig(load_design(default_design_path()))
    try:
        scene.apply(rig.robot, 0.0)
        centre = rig.camera_poses()[0][7]
    finally:
        rig.close()
    cube = {"kind": "box", "size": [0.06] * 3, "position": centre.tolist(), "label": "cube"}
    data["geometry"].append(cube)
    path, scene = _load(tmp_path, data)
    with pytest.raises(ValueError, match=r"scene\.json: error: .*camera 7's optical centre is "):
        SensorSchedulingEnv(scene=str(path), episode_length=80, **FAST)


def test_the_env_warns_about_a_short_trajectory(tmp_path) -> None:
    path, _ = _load(tmp_path, _walk(duration=1.0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = SensorSchedulingEnv(scene=str(path), episode_length=20, **FAST)
        env.close()
    assert any("shorter than the episode" in str(w.message) for w in caught)


def test_an_unknown_joint_names_file_and_field(tmp_path) -> None:
    data = _walk()
    data["trajectory"]["joint_names"][3] = "FL_hip_rol"
    path, _ = _load(tmp_path, data)
    with pytest.raises(
        ValueError, match=r"scene\.json: scene\.trajectory\.joint_names\[3\]: the robot has no"
    ):
        load_scene(path, robot_joints=JOINTS)
    with pytest.raises(ValueError, match=r"joint_names\[3\]: the robot has no joint 'FL_hip_rol'"):
        SensorSchedulingEnv(scene=str(path), **FAST)
    static = {k: v for k, v in copy.deepcopy(data).items() if k != "trajectory"}
    static["robot"] = {
        "base_position": [0, 0, HEIGHT],
        "base_yaw": 0.0,
        "posture": {"FL_knee": 0.3},
    }
    path, _ = _load(tmp_path, static)
    with pytest.raises(ValueError, match=r"scene\.robot\.posture\['FL_knee'\]: the robot has no"):
        load_scene(path, robot_joints=JOINTS)
