"""Inputs: config and task files validated with errors naming the field; candidates; tasks."""

from __future__ import annotations

import json

import numpy as np
import pytest

from envs.camera import DepthCameraIntrinsics
from envs.design import load_design, save_design
from envs.raycast import RayScene
from envs.robot import POSTURES, Robot
from placement.baselines import BASELINES, baseline_design
from placement.candidates import generate_candidates, sensor_spacing
from placement.config import DEFAULT_CONFIG_PATH, CandidateConfig, ManualCandidate, load_config
from placement.motion import sole_offsets, solve_limb
from placement.tasks import effector_points, load_task, moving_effectors

TASK_SIZES = {
    "wheeled": 1,
    "manipulation": 2,
    "crawl": 2,
    "ladder": 5,
    "manipulation_long": 34,
    "crawl_long": 200,
    "quadruped_plane": 35,
    "quadruped_stairs": 118,
    "quadruped_step": 41,
    "biped_to_quadruped": 14,
}


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.update(sphere_points=0), "sphere_points must be >= 1"),
        (lambda d: d.update(alpha="big"), "alpha must be"),
        (lambda d: d.update(symmetry_planes=["w"]), "symmetry_planes entries must be one of"),
        (lambda d: d["angle_bounds_deg"].update(pitch=[70, 10]), "angle_bounds_deg.pitch"),
        (lambda d: d["candidates"]["excluded_faces"].append({"link": "trunk", "face": "up"}),
         r"excluded_faces\[4\].face must be one of"),
        (lambda d: d["candidates"]["manual"][0].update(normal=[0, 0, 0]), r"manual\[0\].normal"),
        (lambda d: d["candidates"].update(spacing=-1), "candidates.spacing"),
        (lambda d: d["end_effectors"][2].pop("point"), r"end_effectors\[2\].point"),
        (lambda d: d.update(colour="red"), "unknown config fields"),
        (lambda d: d.update(angle_bounds=[[0, 0], [-1, 1], [0, 0]]),
         "angle_bounds is not a config field.*angle_bounds_deg"),
        (lambda d: d["candidates"].update(exclude_links=["trunk"]),
         r"unknown candidates fields \['exclude_links'\]; allowed: .*'excluded_links'"),
        (lambda d: d["candidates"].update(spacing=True), "candidates.spacing must be a positive"),
        (lambda d: d["candidates"].update(clearance=False), "candidates.clearance must be"),
        (lambda d: d.update(reference_posture=5), r"reference_posture must be one of \['crawl'"),
        (lambda d: d.update(reference_posture="sit"), "reference_posture must be one of"),
        (lambda d: d["end_effectors"][1].update(name="FL"),
         r"end_effectors\[1\].name 'FL' repeats"),
    ],
)  # fmt: skip
def test_malformed_config_names_the_field(tmp_path, mutate, message: str) -> None:
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    mutate(data)
    path = tmp_path / "config.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=message):
        load_config(path)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.update(schema_version=3), "schema_version must be 1"),
        (lambda d: d["configurations"][1].update(contacts=[True]), r"configurations\[1\].contacts"),
        (lambda d: d["configurations"][0]["joint_angles"].pop(), r"\[0\].joint_angles"),
        (lambda d: d["configurations"][2].update(base_quaternion=[0, 0, 0, 3]), "unit norm"),
        (lambda d: d.update(configurations=[]), "non-empty list"),
    ],
)  # fmt: skip
def test_malformed_task_names_the_field(tmp_path, mutate, message: str) -> None:
    data = json.loads(json.dumps(load_task("ladder").to_dict()))
    mutate(data)
    path = tmp_path / "task.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=message):
        load_task(path)
    with pytest.raises(ValueError, match="unknown task 'stroll'.*ladder"):
        load_task("stroll")


def test_documented_angle_bounds_deg_load_as_radians(tmp_path) -> None:
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["angle_bounds_deg"] = {"roll": [5, 5], "pitch": [-100, 120], "yaw": [-180, 180]}
    data["reference_posture"] = "stand"
    path = tmp_path / "config.json"
    path.write_text(json.dumps(data))
    config = load_config(path)
    expected = np.radians([[5, 5], [-100, 120], [-180, 180]])
    np.testing.assert_allclose(config.angle_bounds, expected, atol=1e-15)
    assert config.reference_posture == "stand"


@pytest.mark.parametrize(
    ("candidates", "message"),
    [
        (CandidateConfig(manual=(ManualCandidate("trunk", (0.0, 5.0, 0.0), (1, 0, 0)),)),
         r"manual\[0\] on link 'trunk'.*misses the link.*Links: \['trunk'"),
        (CandidateConfig(excluded_links=("*_hip_rol_link",)),
         r"excluded_links pattern '\*_hip_rol_link' matches no link; links: \['trunk'"),
        (CandidateConfig(excluded_faces=(("trunc", "-z"),)),
         r"excluded_faces pattern 'trunc' matches no link; links: \['trunk'"),
    ],
)  # fmt: skip
def test_candidates_that_would_vanish_are_clear_errors(candidates, message: str) -> None:
    with Robot() as robot, pytest.raises(ValueError, match=message):
        generate_candidates(robot, candidates)


def test_unknown_links_are_clear_errors() -> None:
    config = load_config().candidates
    bad = CandidateConfig(manual=(ManualCandidate("tail", (0, 0, 0), (0, 0, 1)),))
    with Robot() as robot:
        with pytest.raises(ValueError, match="unknown link 'tail'.*trunk"):
            generate_candidates(robot, bad)
        candidates = generate_candidates(robot, config)
    assert len(candidates) == 48


def test_default_candidates_respect_the_designer_exclusions() -> None:
    config = load_config()
    with Robot() as robot:
        candidates = generate_candidates(robot, config.candidates)  # left at the reference
        scene = RayScene(None, robot)
        poses = [robot.link_pose(c.link) for c in candidates]
        links = [robot.link_index(c.link) for c in candidates]
    assert not any(c.link.endswith("hip_roll_link") for c in candidates)  # no shoulders
    assert not any(c.link == "trunk" and c.face == "-z" for c in candidates)  # no belly
    assert sum(c.face == "manual" for c in candidates) == 4  # one per foot
    # Each sits the clearance outside its own link's surface, facing out of it.
    origins = np.array([p + r @ c.position for c, (p, r) in zip(candidates, poses, strict=True)])
    inward = np.array([-(r @ c.normal) for c, (_, r) in zip(candidates, poses, strict=True)])
    hits = scene.first_hit(origins, inward)
    np.testing.assert_array_equal(hits.link_index, links)
    np.testing.assert_allclose(hits.distance, config.candidates.clearance, atol=1e-6)
    for c in candidates:
        np.testing.assert_allclose(c.base_rotation[:, 2], c.normal, atol=1e-12)
    assert sensor_spacing(DepthCameraIntrinsics()) == pytest.approx(np.hypot(0.034, 0.0085))


def test_limb_inverse_kinematics_reproduces_the_named_postures() -> None:
    with Robot() as robot:
        for name in ("stand", "crawl"):
            offsets = sole_offsets(robot, name)
            for limb, sole in offsets.items():
                angles = solve_limb(limb, sole)
                for joint, value in angles.items():
                    assert value == pytest.approx(POSTURES[name].joint_angles[joint], abs=1e-6)
    with pytest.raises(ValueError, match="out of reach"):
        solve_limb("FL", (3.0, 0.0, 0.0))


@pytest.mark.parametrize("name", sorted(TASK_SIZES))
def test_shipped_tasks_keep_planted_feet_still(name: str) -> None:
    task = load_task(name)
    config = load_config()
    assert len(task.configurations) == TASK_SIZES[name]
    with Robot() as robot:
        origins, _ = effector_points(task, robot, config.end_effectors)
    contacts = np.array([c.contacts for c in task.configurations])
    moving = moving_effectors(task, origins, config.move_tolerance)
    # An end-effector in contact at t and t + 1 stays put unless it is a task point (moved).
    steady = contacts[:-1] & contacts[1:] & ~moving[:-1]
    step = np.linalg.norm(np.diff(origins, axis=0), axis=2)
    assert np.all(step[steady] <= config.move_tolerance)
    # Neighbouring configurations differ in some end-effector's contact or position.
    changed = (contacts[:-1] != contacts[1:]) | (step > config.move_tolerance)
    assert np.all(changed.any(axis=1))


@pytest.mark.parametrize("name", BASELINES)
def test_baselines_are_valid_designs(name: str, tmp_path) -> None:
    design = baseline_design(name)
    again = load_design(save_design(design, tmp_path / "b.json"))
    assert again == design
    with Robot() as robot:
        design.check_links(robot.link_names)
    expected = {"robosimian": 8, "robosimian-dbl": 14, "spotmini": 4, "spotmini-new": 4}
    expected |= {"e2dr": 26, "e2dr-dbl": 52}
    assert design.n_sensors == expected[name]


@pytest.mark.parametrize(
    ("name", "elevations"),
    [
        ("robosimian", {0.0: 2, -45.0: 4, -90.0: 2}),
        ("robosimian-dbl", {0.0: 2, -45.0: 4, -90.0: 2, 45.0: 4, 90.0: 2}),
        ("spotmini", {0.0: 4}),
        ("spotmini-new", {0.0: 4}),
        ("e2dr", {0.0: 2, -67.5: 6, -22.5: 6, 22.5: 6, 67.5: 6}),
    ],
)
def test_baseline_cameras_look_where_documented(name: str, elevations: dict) -> None:
    """Each baseline camera's optical axis (trunk frame) at the documented elevations, and the
    horizontal ones of spotmini-new to the four sides."""
    axes = np.array([s.rotation[:, 2] for s in baseline_design(name).sensors])
    found = np.round(np.degrees(np.arcsin(np.clip(axes[:, 2], -1, 1))), 6)
    values, counts = np.unique(found, return_counts=True)
    assert dict(zip(values.tolist(), counts.tolist(), strict=True)) == elevations
    if name == "spotmini-new":
        yaws = np.round(np.degrees(np.arctan2(axes[:, 1], axes[:, 0])), 6)
        assert sorted(yaws.tolist()) == [-90.0, 0.0, 90.0, 180.0]


@pytest.mark.parametrize(
    ("normal", "x_axis"),
    [
        ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),  # dominant x: x along the link's y axis
        ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
        ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),  # dominant y: x along z
        ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
        ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)),  # dominant z: x along x (cyclically)
        ((0.0, 0.0, -1.0), (1.0, 0.0, 0.0)),
    ],
)
def test_face_frame_takes_the_next_link_axis_cyclically(normal, x_axis) -> None:
    """A face's base optical frame: z the outward normal, x the link axis after the normal's
    dominant one, y completing a right-handed frame. Pitch and yaw bounds differ, so which axis
    is x decides the search space."""
    from placement.candidates import face_frame

    frame = face_frame(np.array(normal))
    np.testing.assert_allclose(frame[:, 2], normal)
    np.testing.assert_allclose(frame[:, 0], x_axis)
    np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
    assert np.linalg.det(frame) == pytest.approx(1.0)
