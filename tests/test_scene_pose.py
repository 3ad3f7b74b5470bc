"""Scene files: full base pose (quaternions, legacy yaw, slerp) and strict keys at every level."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from envs.scenes import load_scene
from envs.scenes.scene import Scene
from envs.scenes.trajectory import Trajectory

TILTED = Rotation.from_euler("xyz", [0.3, -0.2, 1.1]).as_quat()
SCENE = {
    "schema_version": 1,
    "name": "walk",
    "description": "a short tilted walk",
    "geometry": [
        {"kind": "box", "size": [4.0, 4.0, 0.1], "position": [0, 0, -0.05], "label": "ground"},
        {"kind": "cylinder", "radius": 0.1, "height": 0.5, "position": [2, 0, 0.25], "label": "v"},
    ],
    "trajectory": {
        "cyclic": False,
        "joint_names": ["a", "b"],
        "keyframes": [
            {"time": 0.0, "base_position": [0, 0, 0.4], "base_yaw": 0.0, "joint_angles": [0, 0]},
            {
                "time": 1.0,
                "base_position": [1, 0, 0.4],
                "base_quaternion": list(TILTED),
                "joint_angles": [1, -1],
            },
            {"time": 2.0, "base_position": [1, 1, 0.4], "base_yaw": 2.5, "joint_angles": [0, 0]},
            {"time": 3.0, "base_position": [1, 2, 0.4], "base_yaw": -2.5, "joint_angles": [0, 0]},
        ],
    },
    "object_of_interest": "v",
}


def _load(tmp_path, data) -> Scene:
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    return load_scene(path)


def _same_rotation(q, r) -> None:
    assert abs(abs(float(np.dot(q, r))) - 1.0) < 1e-9, (q, r)


def test_keyframe_orientations_slerp_like_scipy(tmp_path) -> None:
    trajectory = _load(tmp_path, SCENE).trajectory
    quats = trajectory.base_quaternions
    np.testing.assert_allclose(quats[0], [0, 0, 0, 1])
    _same_rotation(quats[1], TILTED)
    np.testing.assert_allclose(quats[2], [0, 0, np.sin(1.25), np.cos(1.25)])
    reference = Slerp(trajectory.times, Rotation.from_quat(quats))
    for time in np.linspace(0.0, 3.0, 31):
        _same_rotation(trajectory.at(float(time)).base_quaternion, reference(time).as_quat())


def test_yaw_through_pi_turns_the_short_way(tmp_path) -> None:
    """2.5 rad to −2.5 rad is 1.28 rad the short way (through π), not 5 rad back through 0."""
    trajectory = _load(tmp_path, SCENE).trajectory
    yaw = Rotation.from_quat(trajectory.at(2.5).base_quaternion).as_euler("xyz")[2]
    assert abs(abs(yaw) - np.pi) < 1e-9


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 0.1),
    st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 0.1),
    st.floats(0, 1),
)
def test_slerp_matches_scipy_on_random_rotations(a, b, w) -> None:
    qa, qb = np.array(a) / np.linalg.norm(a), np.array(b) / np.linalg.norm(b)
    trajectory = Trajectory.from_arrays(("j",), [0, 1], np.zeros((2, 3)), [qa, qb], [[0], [0]])
    got = trajectory.at(w).base_quaternion
    assert abs(np.linalg.norm(got) - 1) < 1e-9
    _same_rotation(got, Slerp([0, 1], Rotation.from_quat([qa, qb]))(w).as_quat())


def test_to_dict_round_trips_through_the_loader(tmp_path) -> None:
    scene = _load(tmp_path, SCENE)
    again = _load(tmp_path, scene.to_dict())
    assert again.to_dict() == scene.to_dict()
    for name in ("times", "base_positions", "base_quaternions", "joint_angles"):
        np.testing.assert_allclose(
            getattr(again.trajectory, name), getattr(scene.trajectory, name), atol=1e-9
        )
    keyframe = scene.to_dict()["trajectory"]["keyframes"][0]
    assert "base_quaternion" in keyframe and "base_yaw" not in keyframe


def test_from_arrays_validates_shapes_and_norms() -> None:
    good = dict(
        joint_names=("a",),
        times=[0.0, 1.0],
        base_positions=np.zeros((2, 3)),
        base_quaternions=[[0, 0, 0, 1], [0, 0, 1, 0]],
        joint_angles=[[0.0], [1.0]],
    )
    assert Trajectory.from_arrays(**good).base_quaternions.shape == (2, 4)
    with pytest.raises(ValueError, match=r"keyframes\[1\].base_quaternion must be a unit"):
        Trajectory.from_arrays(**{**good, "base_quaternions": [[0, 0, 0, 1], [0, 0, 2, 0]]})
    with pytest.raises(ValueError, match="base_quaternion: shape"):
        Trajectory.from_arrays(**{**good, "base_quaternions": [[0, 0, 1], [0, 0, 1]]})
    with pytest.raises(ValueError, match="base_position must be finite"):
        Trajectory.from_arrays(**{**good, "base_positions": [[0, 0, np.nan], [0, 0, 0]]})


def test_static_robot_accepts_a_quaternion_or_a_yaw(tmp_path) -> None:
    data = {k: v for k, v in SCENE.items() if k != "trajectory"}
    data["robot"] = {"base_position": [0, 0, 0.4], "base_quaternion": list(TILTED)}
    _same_rotation(_load(tmp_path, data).trajectory.base_quaternions[0], TILTED)
    data["robot"] = {"base_position": [0, 0, 0.4], "base_yaw": 1.0, "posture": "crawl"}
    q = _load(tmp_path, data).trajectory.base_quaternions[0]
    np.testing.assert_allclose(q, [0, 0, np.sin(0.5), np.cos(0.5)])


def _set(data, path, value):
    target = data
    for key in path[:-1]:
        target = target[key]
    if value is DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


DELETE = object()
KF = ("trajectory", "keyframes")


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        # Unknown keys (typos of real fields) at every level name their full path.
        (("rotation",), [0, 0, 0], r"scene\.rotation: unknown key"),
        (("objects_of_interest",), ["v"], r"scene\.objects_of_interest: unknown key"),
        (("trajectory", "loop"), True, r"scene\.trajectory\.loop: unknown key"),
        ((*KF, 3, "yaw"), 0.1, r"scene\.trajectory\.keyframes\[3\]\.yaw: unknown key"),
        ((*KF, 1, "orientation"), [0, 0, 0], r"keyframes\[1\]\.orientation: unknown key"),
        (("geometry", 0, "rotation"), [0, 0, 0], r"scene\.geometry\[0\]\.rotation: unknown key"),
        (("geometry", 0, "radius"), 0.1, r"scene\.geometry\[0\]\.radius: unknown key"),
        (("geometry", 1, "size"), [1, 1, 1], r"scene\.geometry\[1\]\.size: unknown key"),
        (("geometry", 1, "orientation"), [0, 0, 0], r"geometry\[1\]\.orientation: unknown key"),
        # Orientation: exactly one of the two fields, unit norm.
        ((*KF, 0, "base_quaternion"), [0, 0, 0, 1], r"keyframes\[0\]: give exactly one"),
        ((*KF, 1, "base_quaternion"), DELETE, r"keyframes\[1\]: give exactly one.*neither"),
        ((*KF, 1, "base_quaternion"), [0, 0, 0, 2], r"keyframes\[1\]\.base_quaternion must be a"),
        ((*KF, 1, "base_quaternion"), [0, 0, 1], r"keyframes\[1\]\.base_quaternion must be a"),
        ((*KF, 2, "base_yaw"), "north", r"keyframes\[2\]\.base_yaw must be a finite number"),
        ((*KF, 2, "base_yaw"), True, r"keyframes\[2\]\.base_yaw must be a finite number"),
        # Other keyframe and scene fields.
        ((*KF, 2, "time"), None, r"keyframes\[2\]\.time must be a finite number"),
        ((*KF, 2, "time"), DELETE, r"keyframes\[2\]: missing field 'time'"),
        ((*KF, 2, "base_position"), [0, 0], r"keyframes\[2\]\.base_position must be a list of 3"),
        ((*KF, 3, "joint_angles"), [0], r"keyframes\[3\]\.joint_angles must be a list of 2"),
        ((*KF, 3), [], r"keyframes\[3\] must be an object"),
        (("trajectory", "joint_names"), "a", r"scene\.trajectory\.joint_names must be a list"),
        (("trajectory", "keyframes"), [], r"scene\.trajectory\.keyframes must be a non-empty"),
        (("description",), 3, r"scene\.description must be a string"),
        (("name",), "", r"scene\.name must be a non-empty string"),
        (("name",), DELETE, r"scene: missing field 'name'"),
        (("geometry",), DELETE, r"scene: missing field 'geometry'"),
        (("object_of_interest",), "valve", r"scene\.object_of_interest 'valve' is not a"),
        (("geometry", 0, "label"), "", r"scene\.geometry\[0\]\.label must be a non-empty"),
        (("geometry", 0, "rpy"), [0, 0], r"scene\.geometry\[0\]\.rpy must be a list of 3"),
        (("geometry", 1, "height"), -1, r"scene\.geometry\[1\]\.height must be a positive"),
        (("geometry", 1, "height"), DELETE, r"scene\.geometry\[1\]: missing field 'height'"),
    ],
)
def test_bad_fields_name_their_path(tmp_path, path, value, message: str) -> None:
    data = _set(copy.deepcopy(SCENE), path, value)
    with pytest.raises(ValueError, match=message):
        _load(tmp_path, data)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("yaw", 0.5, r"scene\.robot\.yaw: unknown key"),
        ("orientation", [0, 0, 0], r"scene\.robot\.orientation: unknown key"),
        ("base_yaw", 0.5, r"scene\.robot: give exactly one.*both"),
        ("base_quaternion", [0.1, 0, 0, 1], r"scene\.robot\.base_quaternion must be a unit"),
    ],
)
def test_bad_robot_fields_name_their_path(tmp_path, key: str, value, message: str) -> None:
    data = {k: v for k, v in SCENE.items() if k != "trajectory"}
    data["robot"] = {"base_position": [0, 0, 0.4], "base_quaternion": [0, 0, 0, 1], key: value}
    with pytest.raises(ValueError, match=message):
        _load(tmp_path, data)
