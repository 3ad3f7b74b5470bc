"""Coverage: closed-form cases on toy robots, the shipped tasks' task points, naive cross-check."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from envs.camera import DepthCameraIntrinsics
from envs.robot import Robot
from placement.config import EndEffector, PlacementConfig, load_config
from placement.coverage import CoverageModel, Mount, sphere_directions
from placement.fov import angular_extent
from placement.pipeline import build, candidate_mounts
from placement.reference import naive_sphere_coverage, naive_task_coverage
from placement.tasks import Configuration, Task

LOOK_X = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # optical z -> world +x


def toy_robot(tmp_path, boxes: list[tuple[tuple[float, ...], tuple[float, ...]]]) -> Robot:
    """A one-link robot whose link holds ``boxes`` (centre, size); no boxes: no geometry."""
    shapes = "".join(
        f'<collision><origin xyz="{" ".join(map(str, c))}"/>'
        f'<geometry><box size="{" ".join(map(str, s))}"/></geometry></collision>'
        for c, s in boxes
    )
    path = tmp_path / "toy.urdf"
    path.write_text(
        '<?xml version="1.0"?><robot name="toy"><link name="base"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
        f"{shapes}</link></robot>"
    )
    return Robot(path)


def still_task() -> Task:
    return Task("still", "toy", (), (), (Configuration((0, 0, 0), (0, 0, 0, 1), (), ()),))


def one_sensor_coverage(robot: Robot, config: PlacementConfig) -> float:
    mount = Mount("base", np.zeros(3), LOOK_X)
    model = CoverageModel(robot, [mount], [still_task()], config)
    result = model.evaluate(np.ones((1, 1), bool), np.zeros((1, 1, 3)))
    assert np.isnan(result.task[0]) and np.isnan(result.task_per_task[0, 0])  # no task points
    return float(result.sphere[0])


def test_single_sensor_matches_the_solid_angle_of_its_pyramid(tmp_path) -> None:
    config = PlacementConfig(sphere_points=40_000, sphere_seed=3)
    k = DepthCameraIntrinsics()
    a, b = k.fov_horizontal / 2, k.fov_vertical / 2
    expected = 4 * math.asin(math.sin(a) * math.sin(b)) / (4 * math.pi)
    with toy_robot(tmp_path, []) as robot:
        measured = one_sensor_coverage(robot, config)
    sigma = math.sqrt(expected * (1 - expected) / config.sphere_points)
    assert abs(measured - expected) < 4 * sigma


def test_a_box_blocking_half_the_view_halves_the_coverage(tmp_path) -> None:
    config = PlacementConfig(sphere_points=20_000, sphere_seed=5)
    with toy_robot(tmp_path, []) as robot:
        free = one_sensor_coverage(robot, config)
    # The box fills x in [0.5, 1.5] for world y < 0: it hides exactly the right half of the image.
    with toy_robot(tmp_path, [((1.0, -1.5, 0.0), (1.0, 3.0, 6.0))]) as robot:
        blocked = one_sensor_coverage(robot, config)
    d = sphere_directions(config.sphere_points, config.sphere_seed)
    k = DepthCameraIntrinsics()
    in_view = (
        (d[:, 0] > 0)
        & (np.abs(d[:, 1]) <= math.tan(k.fov_horizontal / 2) * d[:, 0])
        & (np.abs(d[:, 2]) <= math.tan(k.fov_vertical / 2) * d[:, 0])
    )
    assert free == pytest.approx(in_view.mean())
    assert blocked == pytest.approx((in_view & (d[:, 1] > 0)).mean())
    assert blocked == pytest.approx(free / 2, abs=0.01)


def test_rotating_a_sensor_within_bounds_only_moves_its_view(tmp_path) -> None:
    config = PlacementConfig(sphere_points=20_000)
    with toy_robot(tmp_path, []) as robot:
        model = CoverageModel(robot, [Mount("base", np.zeros(3), LOOK_X)], [still_task()], config)
        theta = np.zeros((3, 1, 3))
        theta[1, 0, 1], theta[2, 0, 2] = math.radians(60), math.radians(-10)
        result = model.evaluate(np.ones((3, 1), bool), theta)
        with pytest.raises(ValueError, match="pitch must lie in"):
            model.evaluate(np.ones((1, 1), bool), np.full((1, 1, 3), [0.0, 2.0, 0.0]))
    assert np.allclose(result.sphere, result.sphere[0], atol=0.01)


@pytest.fixture(scope="module")
def shipped():
    pipeline = build(replace(load_config(), sphere_points=300))
    yield pipeline
    pipeline.close()


def test_optimisation_tasks_have_nine_task_points(shipped) -> None:
    # [P] Table 2: 0 (wheeled), 1 (manipulation), 4 (crawl), 4 (ladder) contact points.
    counts = np.bincount(shipped.model.point_task, minlength=4)
    assert counts.tolist() == [0, 1, 4, 4]
    result = shipped.model.evaluate(
        np.ones((1, shipped.model.n_mounts), bool), np.zeros((1, shipped.model.n_mounts, 3))
    )
    assert np.isnan(result.task_per_task[0, 0])
    assert result.task[0] == pytest.approx(result.task_seen[0].mean())


# Degrees (roll, pitch, yaw): the shipped bounds; a fixed and a free roll (no angular windows);
# pitch past 90 degrees minus half the vertical FOV (points behind the sensor come into reach);
# and full turns, where the windows wrap around +-180 degrees.
BOUNDS_DEG = [
    ((0, 0), (-65, 65), (-10, 10)),
    ((10, 10), (-65, 65), (-10, 10)),
    ((-180, 180), (-90, 90), (-30, 30)),
    ((0, 0), (-120, 120), (-30, 30)),
    ((0, 0), (-180, 180), (-180, 180)),
    ((0, 0), (150, 180), (-180, -120)),
    ((-5, 20), (-180, -150), (120, 180)),
]


@pytest.mark.parametrize("bounds_deg", BOUNDS_DEG)
def test_vectorised_model_equals_naive_ray_casting(shipped, bounds_deg) -> None:
    bounds = tuple((math.radians(low), math.radians(high)) for low, high in bounds_deg)
    config = replace(shipped.config, angle_bounds=bounds)
    mounts = candidate_mounts(shipped.candidates)
    model = CoverageModel(shipped.robot, mounts, shipped.tasks, config)
    rng = np.random.default_rng(4)
    n = 4
    active = rng.random((n, len(mounts))) < 0.5
    theta = np.stack([rng.uniform(low, high, (n, len(mounts))) for low, high in bounds], axis=-1)
    result = model.evaluate(active, theta)
    naive = naive_sphere_coverage(shipped.robot, mounts, shipped.tasks, config, active, theta)
    np.testing.assert_allclose(result.sphere_per_config, naive, atol=1e-12)
    naive_task = naive_task_coverage(shipped.robot, mounts, shipped.tasks, config, active, theta)
    np.testing.assert_array_equal(result.task_seen, naive_task)


def test_decoded_designs_equal_naive_ray_casting(shipped) -> None:
    rng = np.random.default_rng(4)
    x = rng.uniform(shipped.problem.xl, shipped.problem.xu, (3, shipped.problem.n_var))
    active, theta = shipped.problem.decode(x)
    result = shipped.model.evaluate(active, theta)
    mounts = candidate_mounts(shipped.candidates)
    args = (shipped.robot, mounts, shipped.tasks, shipped.config, active, theta)
    np.testing.assert_allclose(result.sphere_per_config, naive_sphere_coverage(*args), atol=1e-12)
    np.testing.assert_array_equal(result.task_seen, naive_task_coverage(*args))


@pytest.mark.parametrize("bounds_deg", BOUNDS_DEG)
def test_angular_extent_matches_a_dense_yaw_sweep(bounds_deg) -> None:
    # psi = atan2(y, z) after undoing yaw a: brute force over a fine grid of a in the bounds.
    bounds = tuple((math.radians(low), math.radians(high)) for low, high in bounds_deg)
    vectors = np.random.default_rng(2).normal(size=(500, 3))
    low, high = angular_extent(vectors, bounds)
    yaw = np.linspace(*bounds[2], 20_001)
    z = vectors[:, 2, None] * np.cos(yaw) + vectors[:, 0, None] * np.sin(yaw)
    psi = np.arctan2(vectors[:, 1, None], z)
    assert np.all(low <= psi.min(axis=1) + 1e-12) and np.all(high >= psi.max(axis=1) - 1e-12)
    np.testing.assert_allclose(low, psi.min(axis=1), atol=1e-6)
    np.testing.assert_allclose(high, psi.max(axis=1), atol=1e-6)


@pytest.mark.parametrize(
    ("depth_below_surface", "height", "seen"),
    [(0.0, 1.0, True), (0.02, 1.0, True), (0.05, 1.0, False), (0.0, 4.5, False)],
)
def test_task_point_self_hits_within_tolerance_and_range(
    tmp_path, depth_below_surface: float, height: float, seen: bool
) -> None:
    # A box whose top is z = 0; the end-effector point lies that far below the top, the sensor
    # looks straight down from ``height``: hits on the point's own link within 3 cm do not
    # occlude, and the point must be within the 4 m depth range.
    point = (0.0, 0.0, -depth_below_surface)
    config = PlacementConfig(sphere_points=10, end_effectors=(EndEffector("ee", "base", point),))
    lifts = Task(
        "lift",
        "toy",
        (),
        ("ee",),
        (
            Configuration((0, 0, 0), (0, 0, 0, 1), (), (True,)),
            Configuration((0, 0, 0.0), (0, 0, 0, 1), (), (False,)),
        ),
    )
    down = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    with toy_robot(tmp_path, [((0.0, 0.0, -0.1), (0.2, 0.2, 0.2))]) as robot:
        mount = Mount("base", np.array([0.0, 0.0, height]), down)
        model = CoverageModel(robot, [mount], [lifts], config)
        result = model.evaluate(np.ones((1, 1), bool), np.zeros((1, 1, 3)))
    assert model.n_task_points == 1
    assert result.task[0] == (1.0 if seen else 0.0)


def test_a_task_point_is_hidden_by_another_link_however_close() -> None:
    """A ray to a task point may end on the point's own link within the tolerance (the point
    lies on that surface); any other link in the way hides it, however near the point."""
    from types import SimpleNamespace

    from envs.raycast import RayHits
    from placement.coverage import _task_rows

    points = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 0.0]])
    links = np.array([3, 3, 3, 3])  # every point lies on link 3
    # Hits: own link 1 cm short (seen), another link 1 cm short (hidden), own link half-way
    # (hidden: the surface in between is not the point's), no hit (seen).
    length = np.linalg.norm(points, axis=1)
    hits = RayHits(
        np.array([length[0] - 0.01, length[1] - 0.01, 0.5, np.inf]),
        np.array([True, True, True, False]),
        np.array([3, 4, 3, -1]),
    )
    scene = SimpleNamespace(first_hit=lambda origins, directions, limit: hits)
    rows = _task_rows(scene, np.zeros((1, 3)), np.eye(3)[None], points, links, 10, 0.03)
    ((local, index),) = rows
    np.testing.assert_array_equal(index, [10, 13])
    np.testing.assert_allclose(local, points[[0, 3]])
