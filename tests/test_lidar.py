import json

import numpy as np
import pytest
import trimesh

from envs.lidar import LidarConfig, SpinningLidar
from envs.outdoor import (
    GROUND,
    KINDS,
    OutdoorScene,
    generate_scene,
    load_outdoor_scene,
    shipped_outdoor_scenes,
)
from envs.point_cloud import UNKNOWN, PointCloud


def _wall_and_ground():
    """A 1 m thick wall whose near face is the plane x = 5 (label 3) and ground z = 0 (-1)."""
    wall = trimesh.creation.box(extents=(1.0, 40.0, 10.0))
    wall.apply_translation((5.5, 0.0, 5.0))
    ground = trimesh.creation.box(extents=(40.0, 40.0, 0.1))
    ground.apply_translation((0.0, 0.0, -0.05))
    mesh = trimesh.util.concatenate([wall, ground])
    labels = np.r_[np.full(len(wall.faces), 3), np.full(len(ground.faces), GROUND)]
    return mesh, labels


def test_noise_free_scan_matches_closed_form_ranges():
    mesh, labels = _wall_and_ground()
    cfg = LidarConfig(beams=8, azimuth_step=1.0, range_noise=0.0, height=1.0)
    cloud = SpinningLidar(mesh, labels, cfg).scan((0.0, 0.0), seed=0)
    dirs = cfg.directions()
    origin = np.array([0.0, 0.0, 1.0])

    def plane_hit(axis: int, value: float, inside) -> np.ndarray:
        """Distance along each ray to the plane x_axis = value where ``inside`` holds."""
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (value - origin[axis]) / dirs[:, axis]
        t = np.where(np.isfinite(t) & (t > 0), t, np.inf)
        hit = origin + dirs * np.where(np.isfinite(t), t, 0)[:, None]
        return np.where(inside(hit), t, np.inf)

    # Closed form: the wall face x = 5 (|y| <= 20, 0 <= z <= 10), the ground z = 0 (|x|, |y| <= 20).
    t_wall = plane_hit(0, 5.0, lambda h: (np.abs(h[:, 1]) <= 20) & (h[:, 2] >= 0) & (h[:, 2] <= 10))
    t_ground = plane_hit(2, 0.0, lambda h: (np.abs(h[:, 0]) <= 20) & (np.abs(h[:, 1]) <= 20))
    t = np.minimum(t_wall, t_ground)
    keep = np.isfinite(t) & (t >= cfg.min_range) & (t <= cfg.max_range)
    expected = origin + dirs[keep] * t[keep, None]
    assert len(cloud) == keep.sum()
    np.testing.assert_allclose(cloud.points, expected, atol=1e-6)
    want_label = np.where(t_wall[keep] < t_ground[keep], 3, GROUND)
    np.testing.assert_array_equal(cloud.labels, want_label)


def test_range_noise_has_the_configured_spread():
    mesh, labels = _wall_and_ground()
    cfg = LidarConfig(beams=16, azimuth_step=0.5, range_noise=0.05)
    sensor = SpinningLidar(mesh, labels, cfg)
    noisy = sensor.scan((0.0, 0.0), seed=1)
    wall = noisy.labels == 3
    # Distance from the sensor to the wall plane along each ray: error = noise * |cos|.
    err = noisy.points[wall, 0] - 5.0
    ray = noisy.points[wall] - [0, 0, 1]
    scaled = err / (ray[:, 0] / np.linalg.norm(ray, axis=1))
    assert abs(scaled.mean()) < 0.005 and abs(scaled.std() - 0.05) < 0.005
    again = sensor.scan((0.0, 0.0), seed=1)
    np.testing.assert_array_equal(again.points, noisy.points)  # seeded


def test_lidar_config_errors_name_the_field():
    with pytest.raises(ValueError, match="LidarConfig.beams"):
        LidarConfig(beams=0)
    with pytest.raises(ValueError, match="LidarConfig.elevation_min"):
        LidarConfig(elevation_min=20.0)
    assert LidarConfig().rays_per_scan == 32 * 1800


@pytest.mark.parametrize("suffix", [".npz", ".ply"])
def test_point_cloud_files_round_trip(tmp_path, suffix):
    rng = np.random.default_rng(0)
    cloud = PointCloud(rng.normal(size=(50, 3)), rng.integers(-1, 5, 50), rng.integers(0, 3, 50))
    back = PointCloud.load(cloud.save(tmp_path / f"c{suffix}"))
    tol = 1e-6 if suffix == ".ply" else 0  # .ply stores float32
    np.testing.assert_allclose(back.points, cloud.points, atol=tol * 10)
    np.testing.assert_array_equal(back.labels, cloud.labels)
    np.testing.assert_array_equal(back.scans, cloud.scans)
    with pytest.raises(ValueError, match=".npz or .ply"):
        cloud.save(tmp_path / "c.xyz")
    assert (PointCloud.unlabelled(cloud.points).labels == UNKNOWN).all()


def test_generated_scene_is_seeded_without_overlap_and_round_trips(tmp_path):
    scene = generate_scene(10, seed=3, size=30.0)
    again = generate_scene(10, seed=3, size=30.0)
    other = generate_scene(10, seed=4, size=30.0)
    assert [o.to_dict() for o in scene.objects] == [o.to_dict() for o in again.objects]
    assert [o.position for o in scene.objects] != [o.position for o in other.objects]
    kinds = {o.kind for o in scene.objects}
    assert kinds <= set(KINDS) and len(kinds) >= 9  # every default kind before repeats
    for i, a in enumerate(scene.objects):
        for b in scene.objects[i + 1 :]:
            gap = np.hypot(*np.subtract(a.position, b.position)) - a.radius - b.radius
            assert gap >= 1.5 - 1e-9
    for x, y in scene.survey:  # the lidar never starts inside (or next to) an object
        for o in scene.objects:
            assert np.hypot(x - o.position[0], y - o.position[1]) > o.radius + 0.6
    path = scene.save(tmp_path / "s.json")
    back = OutdoorScene.from_dict(json.loads(path.read_text()))
    assert back.to_dict() == scene.to_dict()


def test_scene_file_errors_name_their_path(tmp_path):
    data = generate_scene(3, seed=0, size=20.0).to_dict()
    data["objects"][1]["colour"] = "red"
    with pytest.raises(ValueError, match=r"scene.objects\[1\].colour: unknown key"):
        OutdoorScene.from_dict(data)
    data = generate_scene(3, seed=0, size=20.0).to_dict()
    data["objects"][0]["geometry"][0]["mass"] = 1
    with pytest.raises(ValueError, match=r"scene.objects\[0\].geometry\[0\].mass: unknown key"):
        OutdoorScene.from_dict(data)
    data = generate_scene(3, seed=0, size=20.0).to_dict()
    data["objects"][2]["kind"] = "sofa"
    with pytest.raises(ValueError, match=r"scene.objects\[2\].kind must be one of"):
        OutdoorScene.from_dict(data)
    path = tmp_path / "bad.json"
    path.write_text("{}")
    with pytest.raises(ValueError, match="bad.json: scene.schema_version"):
        load_outdoor_scene(path)


def test_shipped_scenes_are_three_clutter_levels_of_one_scene():
    assert shipped_outdoor_scenes() == ("outdoor_high", "outdoor_low", "outdoor_medium")
    high = load_outdoor_scene("outdoor_high")
    counts = {n: len(load_outdoor_scene(n).objects) for n in shipped_outdoor_scenes()}
    assert counts == {"outdoor_high": 18, "outdoor_low": 12, "outdoor_medium": 15}
    low = load_outdoor_scene("outdoor_low")
    assert [o.to_dict() for o in low.objects] == [o.to_dict() for o in high.objects[:12]]
    assert high.size == 40.0
    mesh, labels = high.mesh()
    assert set(np.unique(labels)) == {GROUND, *range(18)}
    assert len(labels) == len(mesh.faces)


def test_generator_rejects_bad_sizes_and_keeps_the_name():
    for kw, field in (
        ({"size": -1.0}, "size"),
        ({"gap": float("nan")}, "gap"),
        ({"margin": 30.0}, "margin"),
    ):
        with pytest.raises(ValueError, match=field):
            generate_scene(3, 0, **kw)
    with pytest.raises(ValueError, match="kinds"):
        generate_scene(3, 0, kinds=("sofa",))
    assert generate_scene(2, 0, name="mine").name == "mine"


def test_survey_of_nothing_warns():
    mesh = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    mesh.apply_translation((0.0, 0.0, 500.0))
    sensor = SpinningLidar(mesh, np.zeros(len(mesh.faces)), LidarConfig(beams=2, azimuth_step=10.0))
    with pytest.warns(RuntimeWarning, match="no points"):
        assert len(sensor.survey([[0.0, 0.0]], seed=0)) == 0
