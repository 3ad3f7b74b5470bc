"""Every user file naming a robot is strict: configs, designs, tasks; and the drafting command."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pybullet_data
import pytest
import yaml

from envs.design import Design, SensorMount, design_robot, load_design, save_design
from envs.robot import Robot
from envs.robots.description import SHIPPED_DESCRIPTION, load_description, shipped_description
from envs.robots.draft import draft_description, draft_yaml
from placement.cli import main as placement_main
from placement.config import DEFAULT_CONFIG_PATH, load_config
from placement.tasks import check_task, load_task, posture_task

DATA = Path(pybullet_data.getDataPath())


def shipped_config() -> dict:
    return json.loads(DEFAULT_CONFIG_PATH.read_text())


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.update(sphere_radius=float("inf")), "config.sphere_radius must be a finite"),
        (lambda d: d.update(alpha=float("nan")), "config.alpha must be a finite"),
        (lambda d: d.update(move_tolerance=float("-inf")), "config.move_tolerance"),
        (lambda d: d["candidates"]["manual"][2].update(link="FL_fot"),
         r"candidates.manual\[2\].link: unknown link 'FL_fot'"),
        (lambda d: d["end_effectors"][1].update(link="hand"),
         r"end_effectors\[1\].link: unknown link 'hand'"),
        (lambda d: d.update(robot="missing.yaml"), "robot description not found"),
    ],
)  # fmt: skip
def test_config_values_name_their_field(tmp_path, mutate, message) -> None:
    data = shipped_config()
    mutate(data)
    path = tmp_path / "config.json"
    path.write_text(json.dumps(data))  # inf and nan become Infinity and NaN, as a user writes
    with pytest.raises((ValueError, FileNotFoundError), match=message):
        load_config(path)


def copy_shipped_robot(folder: Path) -> Path:
    """The shipped URDF and description copied to ``folder`` (the description path)."""
    shutil.copy(SHIPPED_DESCRIPTION.with_name("warec_like.urdf"), folder / "warec_like.urdf")
    shutil.copy(SHIPPED_DESCRIPTION, folder / "warec_like.yaml")
    return folder / "warec_like.yaml"


def test_config_robot_field_is_relative_to_the_config_and_robot_argument_wins(tmp_path) -> None:
    (tmp_path / "robots").mkdir()
    description = copy_shipped_robot(tmp_path / "robots")
    path = tmp_path / "config.json"
    path.write_text(json.dumps(shipped_config() | {"robot": "robots/warec_like.yaml"}))
    assert load_config(path).robot == str(description.resolve())
    assert load_config(path, SHIPPED_DESCRIPTION).robot == str(SHIPPED_DESCRIPTION)
    # Without a config, everything comes from the description (posture tasks by default).
    config = load_config(robot=description)
    assert config.end_effectors[0].link == "FL_foot"
    assert config.optimisation_tasks == ("posture:zero", "posture:stand", "posture:crawl")
    assert config.self_hit_tolerance == shipped_description().contact_tolerance


def a_design(robot_description: str | None, digest: str | None) -> Design:
    sensor = SensorMount("s0", "trunk", (0.25, 0.0, 0.0), (0.5, 0.5, 0.5, 0.5))
    return Design("d", "warec_like", (sensor,), robot_description=robot_description,
                  robot_digest=digest)  # fmt: skip


def test_design_refers_to_its_robot_relatively_and_detects_an_edited_urdf(tmp_path) -> None:
    (tmp_path / "robot").mkdir()
    (tmp_path / "designs").mkdir()
    description = copy_shipped_robot(tmp_path / "robot")
    digest = load_description(description).digest()
    path = save_design(a_design(str(description), digest), tmp_path / "designs" / "d.json")
    stored = json.loads(path.read_text())
    assert stored["robot_description"] == "../robot/warec_like.yaml"
    loaded = load_design(path)
    assert design_robot(loaded).digest() == digest
    urdf = tmp_path / "robot" / "warec_like.urdf"
    urdf.write_text(urdf.read_text().replace('effort="300"', 'effort="301"', 1))
    with pytest.raises(ValueError, match="has changed since the design was made.*was edited"):
        design_robot(load_design(path))
    stored.pop("robot_digest")
    path.write_text(json.dumps(stored))
    with pytest.raises(ValueError, match="robot_digest: missing"):
        load_design(path)
    stored |= {"robot_digest": digest, "colour": "red"}
    path.write_text(json.dumps(stored))
    with pytest.raises(ValueError, match="colour: unknown key"):
        load_design(path)
    stored.pop("colour")
    stored["sensors"][0]["fov"] = 60
    path.write_text(json.dumps(stored))
    with pytest.raises(ValueError, match=r"sensors\[0\].fov: unknown key"):
        load_design(path)


def test_shipped_design_still_loads_with_the_shipped_robot() -> None:
    from envs.rig import CameraRig

    rig = CameraRig()
    try:
        assert rig.robot.description == shipped_description()
        assert rig.n_cameras == 20
    finally:
        rig.close()


def test_task_files_check_keys_robot_and_joints_by_name(tmp_path) -> None:
    data = load_task("ladder").to_dict()
    path = tmp_path / "task.json"
    path.write_text(json.dumps(data | {"speed": 1}))
    with pytest.raises(ValueError, match="speed: unknown key"):
        load_task(path)
    data["configurations"][1]["yaw"] = 0.0
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"configurations\[1\].yaw: unknown key"):
        load_task(path)
    config = load_config()
    task = load_task("ladder")
    with Robot() as robot:
        for names, message in (
            ((*task.joint_names[:3], "FL_knee", *task.joint_names[4:]), r"\[3\] 'FL_knee' is not"),
            (task.joint_names[:-1], "lacks the robot's joint 'RR_ankle_roll'"),
            ((task.joint_names[1], task.joint_names[0], *task.joint_names[2:]), "order differs"),
        ):
            renamed = type(task)(**{**task.__dict__, "joint_names": names})
            with pytest.raises(ValueError, match=message):
                check_task(renamed, robot, config.end_effectors)
        other = type(task)(**{**task.__dict__, "robot": "aliengo"})
        with pytest.raises(ValueError, match="is for robot 'aliengo', not the loaded 'warec_like'"):
            check_task(other, robot, config.end_effectors)
        stand = posture_task(robot, "stand", config.end_effectors)
    check_task(stand, Robot(), config.end_effectors)
    assert stand.configurations[0].base_position[2] == pytest.approx(0.410863, abs=1e-6)


def test_optimize_refuses_to_overwrite_a_checkpoint(tmp_path, capsys) -> None:
    (tmp_path / "checkpoint.pkl").write_bytes(b"old")
    with pytest.raises(SystemExit):
        placement_main(["optimize", "--out", str(tmp_path), "--generations", "1"])
    assert "pass --resume to continue it or --fresh" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        placement_main(["optimize", "--out", str(tmp_path), "--resume", "--fresh"])
    assert (tmp_path / "checkpoint.pkl").read_bytes() == b"old"


@pytest.mark.parametrize(
    ("urdf", "up", "forward", "planes", "feet"),
    [
        ("aliengo/aliengo.urdf", "+z", "+x", ["y"], "toe"),
        ("laikago/laikago_toes.urdf", "+y", "+z", ["y"], "toe"),
    ],
)
def test_describe_drafts_a_loadable_description(tmp_path, urdf, up, forward, planes, feet):
    draft = draft_description(DATA / urdf, tmp_path / "robot.yaml")
    assert (draft.up_axis, draft.forward_axis, draft.symmetry_planes) == (up, forward, planes)
    assert sorted(limb.name for limb in draft.limbs) == ["FL", "FR", "RL", "RR"]
    assert all(feet in limb.end_effector.lower() and len(limb.joints) == 3 for limb in draft.limbs)
    text = draft_yaml(draft)
    assert text.startswith("# Robot description DRAFTED") and "guessed" in text.lower()
    (tmp_path / "robot.yaml").write_text(text)
    description = load_description(tmp_path / "robot.yaml")
    assert yaml.safe_load(text)["urdf"] == "pybullet_data:" + urdf
    # Front limbs are in front, left limbs on the left, and each contact point is its foot's
    # lowest point when the robot stands level.
    from envs.robots.posing import standing_pose
    from envs.robots.urdf_tree import read_urdf_tree

    tree = read_urdf_tree(description.urdf)
    with Robot(description) as robot:
        standing_pose(robot, description.reference_posture)
        for limb in description.limbs:
            origin, rotation = robot.link_pose(limb.end_effector)
            contact = origin + rotation @ np.array(limb.contact_point)
            assert contact[2] < 0.002
            hip = robot.link_pose(tree.joint(limb.joints[0]).child)[0]
            assert (hip[0] > 0) == (limb.name[0] == "F") and (hip[1] > 0) == (limb.name[1] == "L")


def test_pick_by_count_at_most_takes_the_largest_fitting_count() -> None:
    from placement.select import pick_by_count

    f = np.array([[0, 0.0], [3, -0.3], [5, -0.5], [9, -0.8]])
    assert pick_by_count(f, 7, at_most=True) == 2
    assert pick_by_count(f, 5) == 2
    with pytest.raises(ValueError, match=r"available: \[0, 3, 5, 9\]"):
        pick_by_count(f, 7)


def test_stand_command_puts_a_y_up_robot_on_its_feet(tmp_path, capsys) -> None:
    from envs.robots.__main__ import main as robots_main

    path = tmp_path / "laikago.yaml"
    robots_main(["describe", "pybullet_data:laikago/laikago_toes.urdf", "--output", str(path)])
    capsys.readouterr()
    robots_main(["stand", str(path)])
    entry = json.loads(capsys.readouterr().out)
    description = load_description(path)
    with Robot(description) as robot:
        robot.set_configuration(entry["base_position"], entry["base_quaternion"], entry["posture"])
        assert robot.collision_vertices()[:, 2].min() == pytest.approx(0.0, abs=1e-6)
        for limb in description.limbs:  # every foot on the ground (the 1 cm)
            origin, rotation = robot.link_pose(limb.end_effector)
            assert abs((origin + rotation @ np.array(limb.contact_point))[2]) < 0.01
