"""Scheduling scenes: trajectories, and the properties each scenario is built to have."""

from __future__ import annotations

import json

import numpy as np
import pytest

from envs.scenes import load_scene
from envs.scenes.generate import ladder_scan, stair_climb, surprise_valve
from envs.scenes.trajectory import Trajectory
from envs.scheduling import SensorSchedulingEnv


def _points_in_box(points: np.ndarray, low, high) -> int:
    return int(np.sum(np.all((points >= low) & (points <= high), axis=1)))


def test_trajectory_interpolates_and_wraps() -> None:
    traj = Trajectory(
        ("a", "b"),
        np.array([0.0, 1.0, 2.0]),
        np.array([[0.0, 0, 0], [1.0, 0, 0], [1.0, 2.0, 0]]),
        np.array([[0.0, 0, 0, 1]] * 3),
        np.array([[0.0, 0.0], [1.0, -1.0], [0.0, 0.0]]),
        cyclic=True,
    )
    mid = traj.at(0.25)
    np.testing.assert_allclose(mid.base_position, [0.25, 0, 0])
    np.testing.assert_allclose(mid.joint_angles, [0.25, -0.25])
    np.testing.assert_allclose(traj.at(2.25).base_position, traj.at(0.25).base_position)
    held = Trajectory(*[getattr(traj, f) for f in traj.__dataclass_fields__][:-1], cyclic=False)
    np.testing.assert_allclose(held.at(7.0).base_position, [1.0, 2.0, 0.0])
    with pytest.raises(ValueError, match="time"):
        traj.at(-1.0)


def test_shipped_scene_files_match_the_generator() -> None:
    for make in (ladder_scan, surprise_valve, stair_climb):
        generated = make()
        expected = json.loads(json.dumps(generated.to_dict()))
        assert load_scene(generated.name).to_dict() == expected, generated.name


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda t: t["keyframes"][1].update(time=-1.0), "strictly increase"),
        (lambda t: t["keyframes"][0].pop("base_quaternion"), r"keyframes\[0\]: give exactly one"),
        (lambda t: t["keyframes"][2].update(joint_angles=[0.0]), "joint_angles"),
        (lambda t: t.update(cyclic="yes"), "cyclic"),
        # A repeated joint name used to load and silently keep only its last column.
        (lambda t: t["joint_names"].__setitem__(1, t["joint_names"][0]), "must be distinct"),
    ],
)
def test_bad_trajectory_fields_are_named(tmp_path, mutate, message: str) -> None:
    data = ladder_scan().to_dict()
    mutate(data["trajectory"])
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=message):
        load_scene(path)


def test_valve_is_hidden_at_the_start_and_visible_later() -> None:
    env = SensorSchedulingEnv(scene="surprise_valve", noise=False)
    model = env.model
    valve = model.scene.object_primitives("valve")
    low = np.min([p.mesh().bounds[0] for p in valve], axis=0) - 0.02
    high = np.max([p.mesh().bounds[1] for p in valve], axis=0) + 0.02
    try:
        seen = {}
        for time in (0.0, 9.0):
            model.move_to(time)
            frames = [model.acquire(k, None) for k in range(model.n_cameras)]
            seen[time] = sum(_points_in_box(f.points_world, low, high) for f in frames)
            if time == 9.0:
                for frame in frames:
                    model.insert(frame)
        assert seen[0.0] == 0 and seen[9.0] > 50
        assert model.object_seen_fraction() > 0.0
    finally:
        env.close()


def test_ladder_treads_are_seen_from_above_only_briefly() -> None:
    env = SensorSchedulingEnv(scene="ladder_scan", noise=False)
    model = env.model
    treads = [p for p in model.scene.object_primitives("ladder") if p.dimensions[0] < 0.3]
    top_heights = np.array([p.position[2] + p.dimensions[2] / 2 for p in treads])
    try:
        seeing, empty = [], []
        for time in np.arange(0.0, model.scene.trajectory.duration, 0.1):
            model.move_to(float(time))
            frames = [model.acquire(k, None) for k in range(model.n_cameras)]
            on_top = [
                np.any(np.abs(f.points_world[:, 2, None] - top_heights) < 1e-6) for f in frames
            ]
            seeing.append(any(on_top))
            empty.append([len(f.points_world) == 0 for f in frames])
        share_seeing = np.mean(seeing)
        assert 0.0 < share_seeing <= 0.35, share_seeing
        # Some cameras (facing up and away) return nothing for the whole cycle.
        assert np.any(np.all(empty, axis=0))
    finally:
        env.close()
