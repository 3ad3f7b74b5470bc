"""Keyframes naming every joint, paths and mesh terrain."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from envs.motion.keyframes import build_keyframes
from envs.motion.path import Path
from envs.motion.terrain import MeshTerrain, stairs

JOINTS = ("a", "b", "c")


def _frame(t, **angles):
    return {
        "time": t,
        "base_position": [0, 0, 0.4],
        "base_quaternion": [0, 0, 0, 1],
        "joint_angles": angles,
    }


def test_keyframes_in_joint_order():
    frames = build_keyframes(JOINTS, [_frame(0, c=3, a=1, b=2), _frame(1.0, a=0, b=0, c=0)])
    np.testing.assert_array_equal(frames.joint_angles, [[1, 2, 3], [0, 0, 0]])
    assert frames.base_quaternions.shape == (2, 4)


def test_partial_keyframe_is_an_error_naming_the_missing_joints():
    with pytest.raises(ValueError, match=r"keyframes\[1\]\.joint_angles names only 2 of 3.*'c'"):
        build_keyframes(JOINTS, [_frame(0, a=1, b=2, c=3), _frame(1, a=1, b=2)])


@pytest.mark.parametrize(
    ("frame", "match"),
    [
        (_frame(0, a=1, b=2, c=3, d=4), r"unknown joints \['d'\]"),
        (_frame(0, a=1, b=2, c=3) | {"yaw": 0.0}, r"keyframes\[0\]\.yaw: unknown key"),
        (_frame(0, a=1, b=2, c=3) | {"base_quaternion": [0, 0, 0, 2]}, "unit norm"),
        (_frame(0, a=1, b=None, c=3), r"joint_angles\['b'\]"),
        (_frame(0.5, a=1, b=2, c=3), "start at 0"),
    ],
)
def test_bad_keyframes(frame, match):
    with pytest.raises(ValueError, match=match):
        build_keyframes(JOINTS, [frame])


def test_path_arc_turns_by_the_given_angle():
    path = Path.arc((0.0, 0.0), 0.0, math.pi / 2, math.pi / 2, pieces=64)  # radius 1
    np.testing.assert_allclose(path.waypoints[-1], (1.0, 1.0), atol=1e-12)
    assert path.heading(path.length * 0.5) == pytest.approx(math.pi / 4, abs=0.01)


def test_path_rejects_repeated_waypoints():
    with pytest.raises(ValueError, match=r"waypoints\[1\] repeats"):
        Path(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]))


def _box(extents, centre):
    return trimesh.creation.box(extents, trimesh.transformations.translation_matrix(centre))


def test_mesh_terrain_matches_the_height_function_of_the_same_stairs():
    rise, run, start = 0.1, 0.3, 0.5
    boxes = [
        trimesh.creation.box(
            (4.0, 2.0, 0.1), trimesh.transformations.translation_matrix((0, 0, -0.05))
        )
    ]
    for i in range(3):
        h = rise * (i + 1)
        centre = (start + run * (i + 0.5), 0.0, h / 2)
        boxes.append(
            trimesh.creation.box((run, 2.0, h), trimesh.transformations.translation_matrix(centre))
        )
    beam = trimesh.creation.box(
        (0.2, 2.0, 0.05), trimesh.transformations.translation_matrix((0.2, 0, 1.0))
    )
    mesh = trimesh.util.concatenate([*boxes, beam])
    xy = np.column_stack([np.linspace(-1.0, 1.35, 55) + 0.013, np.zeros(55)])
    expected = stairs(start, rise, run, 3).height(xy)
    np.testing.assert_allclose(MeshTerrain(mesh, ceiling=0.8).height(xy), expected, atol=1e-9)
    assert MeshTerrain(mesh).height([[0.2, 0.0]])[0] == pytest.approx(1.025)  # the beam's top
    with pytest.raises(ValueError, match="no ground below"):
        MeshTerrain(mesh).height([[9.0, 0.0]])


def test_keyframe_trajectory_interpolates_named_joints():
    from envs.scenes.scene_motion import keyframe_trajectory

    frames = [_frame(0, a=0.0, b=1.0, c=2.0), _frame(2.0, c=4.0, b=3.0, a=2.0)]
    trajectory = keyframe_trajectory(JOINTS, frames)
    np.testing.assert_allclose(trajectory.at(1.0).joint_angles, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="missing"):
        keyframe_trajectory(JOINTS, [_frame(0, a=0.0)])
