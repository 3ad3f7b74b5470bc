"""Tasks generated from a robot description (placement.robot_tasks, placement.task_library)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from envs.motion.model import MotionModel
from envs.robot import Robot
from placement.robot_tasks import build_robot_tasks
from placement.task_library import build_tasks, main
from placement.tasks import TASK_DIR, load_task, task_from_dict
from tests.motion.robots import aliengo


@pytest.fixture(scope="module")
def model():
    m = MotionModel(aliengo())
    yield m
    m.close()


def _foot_heights(model, configuration):
    configuration.apply(model.robot)
    return np.array([model.foot_lowest(limb) for limb in model.limbs])


def test_optimisation_tasks_stand_on_their_feet(model):
    tasks = {t.name: t for t in build_robot_tasks(model, ["wheeled", "manipulation", "crawl"])}
    assert [len(t.configurations) for t in tasks.values()] == [1, 2, 2]
    for task in tasks.values():
        assert task.joint_names == model.robot.joint_names
        assert task.end_effectors == model.limbs
        stored = json.loads(json.dumps(task.to_dict()))
        assert task_from_dict(stored).to_dict() == stored
        for configuration in task.configurations:
            heights = _foot_heights(model, configuration)
            down = np.array(configuration.contacts)
            assert np.all(np.abs(heights[down]) <= 0.002)  # the foot mesh touches down
            assert np.all(heights[~down] > 0.1)  # a lifted limb is well off the ground
    assert tasks["crawl"].cycle and tasks["crawl"].cycle_shift[0] > 0
    assert sum(not c for c in tasks["manipulation"].configurations[1].contacts) == 1


def test_ladder_feet_on_the_wall_one_limb_up_a_rung_per_step(model):
    (task,) = build_robot_tasks(model, ["ladder"])
    assert len(task.configurations) == 5
    wall = np.array([-1.0, 0.0, 0.0])  # the wall faces the belly, world -x
    feet, reach = [], []
    for configuration in task.configurations:
        configuration.apply(model.robot)
        feet.append(list(model.ik.contact_positions().values()))
        # Each foot's farthest point along +x: all on one vertical wall.
        reach.append([-model.foot_gap(limb, np.zeros(3), wall) for limb in model.limbs])
    np.testing.assert_allclose(reach, reach[0][0], atol=1e-3)
    # Exactly one limb climbs a rung per step (the others roll on their toes by millimetres).
    moved = np.linalg.norm(np.diff(np.array(feet), axis=0), axis=2)
    assert np.all((moved > 0.2).sum(axis=1) == 1) and np.all(np.sort(moved)[:, :-1] < 0.02)


def test_walk_tasks_swing_one_foot_per_event(model):
    (task,) = build_robot_tasks(model, ["quadruped_plane"])
    assert len(task.configurations) == 35
    contacts = np.array([c.contacts for c in task.configurations])
    assert contacts[0].all()
    assert np.all((~contacts[1::2]).sum(axis=1) == 1)  # mid-swing: one foot up
    assert contacts[2::2].all()  # landed: all down
    x = [c.base_position[0] for c in task.configurations]
    # The base sways back and forth over each support triangle but gains a stride per cycle
    # (8 configurations: a mid-swing and a landing per leg).
    assert np.all(np.diff(x[::8]) > 0.05) and x[-1] > 0.3


def test_unknown_task_is_an_error(model):
    with pytest.raises(ValueError, match="unknown tasks"):
        build_robot_tasks(model, ["biped_to_quadruped"])


def test_cli_writes_loadable_task_files(tmp_path):
    description = tmp_path / "aliengo.json"
    description.write_text(json.dumps(aliengo().content()))
    main(["--robot", str(description), "--out", str(tmp_path / "tasks"), "--tasks", "wheeled"])
    task = load_task(tmp_path / "tasks" / "wheeled.json")
    assert task.robot == "aliengo" and len(task.configurations) == 1


def test_cli_never_writes_generated_tasks_over_the_shipped_ones(tmp_path):
    with pytest.raises(SystemExit):
        main(["--robot", str(tmp_path / "robot.yaml")])


def test_shipped_generator_reproduces_the_stored_task_files():
    with Robot() as robot:
        for task in build_tasks(robot):
            stored = json.loads((TASK_DIR / f"{task.name}.json").read_text())
            assert json.loads(json.dumps(task.to_dict())) == stored, task.name
