"""End to end on pybullet_data robots: description -> candidates -> NSGA-II -> design -> env.

The drafted description is edited as a user would (a coarser candidate grid), a few NSGA-II
generations run, the smallest design of the front is written, and the scheduling environment
loads that design's robot from it and runs an episode with ``ours`` and ``round_robin`` and the
Gymnasium checker. aliengo runs in the default suite (small settings); mini_cheetah (~200 k
collision triangles) is slow-marked.
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pybullet_data
import pytest
import yaml
from gymnasium.utils.env_checker import check_env

import envs  # noqa: F401  (registers the environments)
from agents.episodes import AgentSpec, RunSpec, run_episode
from envs.design import load_design, save_design
from envs.robot import Robot
from envs.robots.draft import draft_description, draft_yaml
from envs.robots.posing import standing_pose
from placement.optimize import RunSettings
from placement.pipeline import design_from_solution
from placement.runs import RunSpec as PlacementRun
from placement.runs import execute, load_run
from placement.select import pareto_indices

DATA = Path(pybullet_data.getDataPath())


def describe(urdf: str, folder: Path, spacing: float) -> Path:
    path = folder / "robot" / "robot.yaml"
    path.parent.mkdir()
    text = draft_yaml(draft_description(DATA / urdf, path))
    data = yaml.safe_load(text) | {"candidate_spacing": spacing}
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def standing_scene(description: Path, folder: Path) -> Path:
    """A ground plate and a box ahead of the robot standing in its reference posture."""
    with Robot(description) as robot:
        posture = robot.require_description().reference_posture
        position, quaternion, angles = standing_pose(robot, posture)
    assert np.allclose(quaternion, [0, 0, 0, 1])  # z-up robots: a yaw-only scene holds them
    scene = {
        "schema_version": 1,
        "name": "box_ahead",
        "description": "a box ahead of the robot",
        "geometry": [
            {"kind": "box", "size": [6.0, 6.0, 0.1], "position": [0.0, 0.0, -0.05],
             "label": "ground"},
            {"kind": "box", "size": [0.4, 1.0, 0.6], "position": [1.2, 0.0, 0.3], "label": "box"},
        ],
        "robot": {"base_position": position.tolist(), "base_yaw": 0.0, "posture": angles},
    }  # fmt: skip
    path = folder / "scene.json"
    path.write_text(json.dumps(scene))
    return path


def end_to_end(urdf: str, folder: Path, spacing: float, pop: int, generations: int) -> None:
    description = describe(urdf, folder, spacing)
    run = PlacementRun(RunSettings(pop, generations, 1, 50), robot=str(description))
    execute(run, folder / "run", resume=False, progress=False)
    spec, info, populations = load_run(folder / "run")
    assert info["robot"]["digest"] and info["n_candidates"] > 0
    assert info["symmetry_report"] and info["symmetry_report"][0]["matched"] > 0
    front = pareto_indices(populations["f"])
    front = front[populations["f"][front, 0] > 0]
    pipeline = spec.pipeline()
    try:
        design = design_from_solution(pipeline, populations["x"][front[0]], "e2e", {})
    finally:
        pipeline.close()
    (folder / "designs").mkdir()
    design_path = save_design(design, folder / "designs" / "design.json")
    assert json.loads(design_path.read_text())["robot_description"] == "../robot/robot.yaml"
    env_kwargs = {
        "scene": str(standing_scene(description, folder)),
        "design": str(design_path),
        "episode_length": 3,
        "image_scale": 0.25,
        "map_size": 6.0,
        "resolution": 0.1,
    }
    for agent in ("ours", "round_robin"):
        result = run_episode(
            RunSpec(AgentSpec(agent, agent), "ManySensor/LadderScan-v0", 0, env_kwargs)
        )
        assert len(result.cameras) == 3
    env = gym.make("ManySensor/LadderScan-v0", **env_kwargs)
    try:
        assert env.unwrapped.n_cameras == load_design(design_path).n_sensors
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_aliengo_end_to_end(tmp_path: Path) -> None:
    end_to_end("aliengo/aliengo.urdf", tmp_path, spacing=0.12, pop=12, generations=3)


@pytest.mark.slow
def test_mini_cheetah_end_to_end(tmp_path: Path) -> None:
    end_to_end("mini_cheetah/mini_cheetah.urdf", tmp_path, spacing=0.08, pop=20, generations=5)
