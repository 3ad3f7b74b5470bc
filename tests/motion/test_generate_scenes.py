"""envs.scenes.generate: the shipped scenes as stored, and the same scenes for other robots."""

from __future__ import annotations

import json

import numpy as np
import pytest

from envs.motion.model import MotionModel
from envs.scenes import generate
from envs.scenes.scene import Scene, scene_path
from tests.motion.robots import aliengo


@pytest.mark.parametrize("name", ["ladder_scan", "surprise_valve", "stair_climb"])
def test_shipped_generators_reproduce_the_stored_scenes(name):
    stored = Scene.from_dict(json.loads(scene_path(name).read_text()))
    assert getattr(generate, name)().to_dict() == stored.to_dict()


def test_write_scene_leaves_an_equal_stored_file_alone(tmp_path):
    target = tmp_path / "ladder_scan.json"
    legacy = json.loads(scene_path("ladder_scan").read_text())  # base_yaw spelling
    target.write_text(json.dumps(legacy))
    before = target.read_bytes()
    generate.write_scene(generate.ladder_scan(), tmp_path)
    assert target.read_bytes() == before


def test_ladder_scan_for_another_robot_waves_one_leg_on_three_feet():
    model = MotionModel(aliengo())
    try:
        scene = generate.ladder_scan(model)
        assert scene.trajectory.cyclic
        lowest = []
        for t in np.linspace(0.0, scene.trajectory.duration, 13):
            scene.apply(model.robot, t)
            lowest.append([model.foot_lowest(limb) for limb in model.limbs])
    finally:
        model.close()
    lowest = np.array(lowest)
    waving = np.argmax(lowest.max(axis=0))
    assert model.limbs[waving] == "FR"
    others = np.delete(lowest, waving, axis=1)
    assert np.all(np.abs(others) <= 0.01)
    assert lowest[:, waving].max() > 0.1


@pytest.mark.slow
def test_cli_writes_all_three_scenes_for_a_described_robot(tmp_path):
    description = tmp_path / "aliengo.json"
    description.write_text(json.dumps(aliengo().content()))
    generate.main(["--robot", str(description), "--out", str(tmp_path / "out")])
    for name in ("ladder_scan", "surprise_valve", "stair_climb"):
        scene = Scene.from_dict(json.loads((tmp_path / "out" / f"{name}.json").read_text()))
        assert scene.trajectory.joint_names[0] == "FR_hip_joint"
