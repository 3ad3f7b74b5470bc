"""Design files: round trip, validation errors naming the field, the shipped design and rig."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from envs.raycast import RayScene
from envs.rig import CameraRig, default_design_path
from envs.scenes import load_scene
from placement.design import Design, load_design, save_design
from placement.handmade import handmade_design, optical_rotation


@pytest.fixture(scope="module")
def shipped() -> Design:
    return load_design(default_design_path())


def test_shipped_design_round_trips(tmp_path, shipped: Design) -> None:
    assert shipped.n_sensors == 20
    path = save_design(shipped, tmp_path / "design.json")
    again = load_design(path)
    assert again == shipped


def test_shipped_design_is_the_handmade_generator_output(shipped: Design) -> None:
    regenerated = handmade_design()
    assert [s.name for s in regenerated.sensors] == [s.name for s in shipped.sensors]
    for a, b in zip(regenerated.sensors, shipped.sensors, strict=True):
        assert a.link == b.link
        np.testing.assert_allclose(a.position, b.position, atol=1e-9)
        np.testing.assert_allclose(a.rotation, b.rotation, atol=1e-9)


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
        k = rig.names.index("trunk_left")
        trunk_position, _ = rig.robot.link_pose("trunk")
        assert positions[k, 1] > trunk_position[1] + 0.2  # mounted on the left face
        ground = scene.primitives[scene.labels().index("ground")].mesh()
        frame = rig.render(k, RayScene(ground, rig.robot), noise=False)
        # Looking left and 30° down from trunk height, it sees the ground plane z = 0 except
        # where the left legs are in the way.
        points = frame.points_world
        on_ground = np.abs(points[:, 2]) < 1e-6
        assert len(points) > 30_000 and on_ground.mean() > 0.85
        robot_mesh, _ = rig.robot.collision_mesh()
        low, high = robot_mesh.bounds
        assert np.all((points[~on_ground] >= low - 0.01) & (points[~on_ground] <= high + 0.01))
    finally:
        rig.close()
