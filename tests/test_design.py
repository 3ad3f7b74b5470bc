"""Design files: round trip, validation errors naming the field, the shipped design and rig."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from envs.design import Design, load_design, save_design
from envs.raycast import RayScene
from envs.rig import CameraRig, default_design_path
from envs.robot import Robot
from envs.scenes import load_scene
from placement.baselines import evaluate_designs
from placement.candidates import generate_candidates
from placement.config import load_config
from placement.handmade import handmade_design, optical_rotation
from placement.tasks import load_task


@pytest.fixture(scope="module")
def shipped() -> Design:
    return load_design(default_design_path())


def test_shipped_design_round_trips(tmp_path, shipped: Design) -> None:
    assert shipped.n_sensors == 20
    path = save_design(shipped, tmp_path / "design.json")
    again = load_design(path)
    assert again == shipped


def test_shipped_design_is_the_optimised_20_sensor_design(shipped: Design) -> None:
    # It names the run that made it, sits on candidate mounts, and its recorded coverage is what
    # the placement pipeline measures now: 100 % contact coverage on every optimisation task.
    assert shipped.name == "nsga2-20" and "--seed" in shipped.metadata["command"]
    config = load_config()
    with Robot() as robot:
        candidates = generate_candidates(robot, config.candidates)
        tasks = [load_task(name) for name in config.optimisation_tasks]
        (result,) = evaluate_designs(robot, [shipped], tasks, config)
    mounts = {(c.link, tuple(np.round(c.position, 9))) for c in candidates}
    for sensor in shipped.sensors:
        assert (sensor.link, tuple(np.round(sensor.position, 9))) in mounts
    assert result.sphere[0] == pytest.approx(shipped.metadata["sphere_coverage"], abs=1e-12)
    assert result.task[0] == 1.0
    assert np.all(result.task_per_task[0, 1:] == 1.0) and np.isnan(result.task_per_task[0, 0])


def test_handmade_generator_still_builds_twenty_cameras() -> None:
    design = handmade_design()
    assert design.n_sensors == 20 and design.name == "handmade-20"


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.update(schema_version=2), "schema_version must be 1"),
        (lambda d: d.update(sensors=[]), "at least one sensor"),
        (lambda d: d["sensors"][3].update(position=[0, 0]), r"sensors\[3\].position"),
        (lambda d: d["sensors"][0].update(quaternion=[0, 0, 0, 2]), r"sensors\[0\].quaternion"),
        (lambda d: d["sensors"][1].pop("link"), r"sensors\[1\].link"),
        (lambda d: d["sensors"][1].update(name=d["sensors"][0]["name"]), "unique"),
        (lambda d: d["intrinsics"].update(width=-3), "width"),
        (lambda d: d["intrinsics"].update(colour=True), "intrinsics"),
    ],
)
def test_malformed_design_names_the_field(tmp_path, shipped: Design, mutate, message: str) -> None:
    data = copy.deepcopy(shipped.to_dict())
    mutate(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=message):
        load_design(path)


def test_not_json_is_a_clear_error(tmp_path) -> None:
    path = tmp_path / "broken.json"
    path.write_text("{ not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_design(path)


def test_unknown_link_lists_valid_links(shipped: Design) -> None:
    data = shipped.to_dict()
    data["sensors"][0]["link"] = "antenna"
    with pytest.raises(ValueError, match="unknown link 'antenna'.*trunk"):
        CameraRig(Design.from_dict(data))


@pytest.mark.parametrize("direction", [(1, 0, 0), (0.3, -0.5, -0.8), (0, 0, -1), (0, 0, 1)])
def test_optical_rotation_looks_along_direction(direction) -> None:
    r = optical_rotation(direction)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    d = np.asarray(direction, float)
    np.testing.assert_allclose(r[:, 2], d / np.linalg.norm(d), atol=1e-12)
    assert r[2, 1] <= 1e-12  # image y (down) never points up


def test_rig_cameras_follow_their_links_and_render() -> None:
    scene = load_scene("demo_stairs")
    rig = CameraRig()
    try:
        scene.apply(rig.robot)
        positions, rotations = rig.camera_poses()
        assert positions.shape == (20, 3) and rotations.shape == (20, 3, 3)
        for k, sensor in enumerate(rig.design.sensors):
            link_position, link_rotation = rig.robot.link_pose(sensor.link)
            np.testing.assert_allclose(
                positions[k], link_position + link_rotation @ sensor.position, atol=1e-12
            )
            np.testing.assert_allclose(rotations[k], link_rotation @ sensor.rotation, atol=1e-12)
        # The camera looking most steeply down sees the ground plane z = 0 except where the
        # robot is in the way.
        k = int(np.argmin(rotations[:, 2, 2]))
        assert rotations[k, 2, 2] < -0.5
        ground = scene.primitives[scene.labels().index("ground")].mesh()
        frame = rig.render(k, RayScene(ground, rig.robot), noise=False)
        points = frame.points_world
        on_ground = np.abs(points[:, 2]) < 1e-6
        assert len(points) > 10_000 and on_ground.mean() > 0.5
        robot_mesh, _ = rig.robot.collision_mesh()
        low, high = robot_mesh.bounds
        assert np.all((points[~on_ground] >= low - 0.01) & (points[~on_ground] <= high + 0.01))
    finally:
        rig.close()
