"""Tests of the Embree ray caster against analytic shapes and against pybullet.rayTestBatch."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from envs.raycast import RayScene
from envs.raycast_pybullet import PyBulletRayScene
from envs.robot import POSTURES, Robot
from envs.threads import chunk_bounds, run_chunks

HALF = np.array([0.3, 0.5, 0.2])  # half extents of the analytic test box (m)


@pytest.fixture(scope="module")
def robot() -> Robot:
    with Robot() as r:
        posture = POSTURES["stand"]
        r.set_configuration((0, 0, posture.base_height), (0, 0, 0, 1), posture.joint_angles)
        yield r


def _box_scene() -> trimesh.Trimesh:
    ground = trimesh.creation.box(
        (8, 8, 0.1), trimesh.transformations.translation_matrix((0, 0, -0.05))
    )
    wall = trimesh.creation.box(
        (0.3, 2.0, 1.2), trimesh.transformations.translation_matrix((1.8, 0, 0.6))
    )
    step = trimesh.creation.box(
        (0.6, 0.6, 0.3), trimesh.transformations.translation_matrix((-1.6, 0.8, 0.15))
    )
    return trimesh.util.concatenate([ground, wall, step])


def _slab_distance(origins: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """Entry distance of rays into the axis-aligned box [-HALF, HALF]; inf if missed."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-HALF - origins) / unit
        t2 = (HALF - origins) / unit
    near = np.nanmax(np.minimum(t1, t2), axis=1)
    far = np.nanmin(np.maximum(t1, t2), axis=1)
    return np.where((near <= far) & (far > 0), near, np.inf)


def _random_rays(rng: np.random.Generator, n: int, radius: float) -> tuple[np.ndarray, np.ndarray]:
    origins = rng.normal(size=(n, 3))
    origins *= radius / np.linalg.norm(origins, axis=1, keepdims=True)
    return origins, rng.normal(scale=0.3, size=(n, 3)) - origins  # roughly towards the centre


def test_box_distances_are_exact() -> None:
    rng = np.random.default_rng(0)
    scene = RayScene(trimesh.creation.box(2 * HALF))
    origins, directions = _random_rays(rng, 5000, 2.0)
    directions *= rng.uniform(0.1, 10, (len(directions), 1))  # any length is accepted
    hits = scene.first_hit(origins, directions)
    expected = _slab_distance(
        origins, directions / np.linalg.norm(directions, axis=1, keepdims=True)
    )
    assert 0.2 < np.isfinite(expected).mean() < 0.9
    np.testing.assert_array_equal(hits.hit, np.isfinite(expected))
    np.testing.assert_allclose(hits.distance[hits.hit], expected[hits.hit], atol=1e-9)
    assert not hits.hit_robot.any() and np.all(hits.link_index == -1)


def test_sphere_distances_within_tessellation_error() -> None:
    radius = 0.7
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=radius)
    # Deepest gap between the sphere and its inscribed polyhedron, along the face normals.
    depth = radius - np.min(
        np.abs(np.einsum("ij,ij->i", sphere.face_normals, sphere.triangles[:, 0]))
    )
    rng = np.random.default_rng(1)
    origins, _ = _random_rays(rng, 4000, 3.0)
    targets = rng.normal(size=(len(origins), 3))
    targets *= rng.uniform(0, 0.5 * radius, (len(origins), 1)) / np.linalg.norm(
        targets, axis=1, keepdims=True
    )
    unit = targets - origins
    unit /= np.linalg.norm(unit, axis=1, keepdims=True)
    b = np.einsum("ij,ij->i", origins, unit)
    exact = -b - np.sqrt(b * b - (np.einsum("ij,ij->i", origins, origins) - radius**2))
    # Aiming within half a radius of the centre bounds the incidence angle, so the error along
    # the ray is at most depth / cos(incidence).
    cos_incidence = np.sqrt(1 - (np.linalg.norm(np.cross(origins, unit), axis=1) / radius) ** 2)
    hits = RayScene(sphere).first_hit(origins, unit)
    assert hits.hit.all()
    error = hits.distance - exact
    assert np.all(error >= -1e-9)  # the polyhedron is inside the sphere
    assert np.all(error <= depth / cos_incidence + 1e-9)


def test_max_distance_min_distance_and_update_robot(robot: Robot) -> None:
    scene = RayScene(None, robot)
    top = POSTURES["stand"].base_height + 0.11  # trunk top (m)
    origins = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 2.0], [0.0, 0.0, top]])
    down = np.array([[0.0, 0.0, -1.0]] * 3)
    hits = scene.first_hit(origins, down, max_distance=np.array([5.0, 0.5, 5.0]))
    assert hits.distance[0] == pytest.approx(2.0 - top, abs=1e-9)
    assert hits.hit_robot[0] and robot.link_names[hits.link_index[0]] == "trunk"
    assert not hits.hit[1] and hits.link_index[1] == -1
    # A ray leaving the trunk's top face does not hit it again; going in hits the far face.
    up = scene.first_hit(origins[2:], -down[2:])
    assert not up.hit[0]
    assert scene.first_hit(origins[2:], down[2:]).distance[0] == pytest.approx(0.22, abs=1e-9)
    # Segments ending on a surface are not blocked by it.
    end = np.array([[0.0, 0.0, top]])
    assert not scene.any_hit(origins[:1], end)[0]
    assert scene.any_hit(origins[:1], end - [0, 0, 0.05])[0]
    robot.set_configuration(base_position=(0.0, 0.0, 1.0))
    try:
        scene.update_robot()
        assert scene.first_hit(origins[:1], down[:1]).distance[0] == pytest.approx(0.89, abs=1e-9)
    finally:
        robot.set_configuration(base_position=(0.0, 0.0, POSTURES["stand"].base_height))


def test_agrees_with_pybullet(robot: Robot) -> None:
    static = _box_scene()
    ours = RayScene(static, robot)
    reference = PyBulletRayScene(static, robot)
    try:
        rng = np.random.default_rng(2)
        n = 20_000  # more than one rayTestBatch call
        origins = rng.uniform([-3, -3, 0.3], [3, 3, 2.5], (n, 3))
        outside = (
            (np.abs(origins[:, 0]) > 2.0) | (np.abs(origins[:, 1]) > 1.5) | (origins[:, 2] > 1.3)
        )
        origins = origins[outside]
        targets = rng.uniform([-1.2, -0.6, 0.0], [1.2, 0.6, 0.6], (len(origins), 3))
        a = ours.first_hit(origins, targets - origins)
        b = reference.first_hit(origins, targets - origins)
        assert np.mean(a.hit == b.hit) >= 0.99
        assert np.mean(a.hit_robot == b.hit_robot) >= 0.99
        both = a.hit & b.hit
        # Bullet's convex ray cast misses boxes within about a millimetre of an edge, so a few
        # rays reach the ground instead; all others agree to the cylinder tessellation.
        close = np.abs(a.distance[both] - b.distance[both]) < 3e-3
        assert close.mean() >= 0.99
        same_link = a.link_index[both & a.hit_robot] == b.link_index[both & a.hit_robot]
        assert same_link.mean() >= 0.98
        for target in ("all", "robot", "scene"):
            agree = ours.any_hit(origins, targets, target) == reference.any_hit(
                origins, targets, target
            )
            assert agree.mean() >= 0.99, target
            c = ours.first_hit(origins, targets - origins, target=target)
            d = reference.first_hit(origins, targets - origins, target=target)
            assert np.mean(c.hit == d.hit) >= 0.99 and np.mean(c.hit_robot == d.hit_robot) >= 0.99
        # A limit inside min_distance casts nothing (it used to cast backwards: -inf or NaN).
        short = reference.first_hit(origins[:50], targets[:50] - origins[:50], 0.5e-4)
        assert not short.hit.any() and np.all(short.distance == np.inf)
    finally:
        reference.close()


def test_pybullet_back_end_handles_exactly_16384_rays() -> None:
    reference = PyBulletRayScene(trimesh.creation.box((1, 1, 1)))
    try:
        n = 16_384
        origins = np.tile([0.0, 0.0, 3.0], (n, 1))
        hits = reference.first_hit(origins, np.tile([0.0, 0.0, -1.0], (n, 1)))
        np.testing.assert_allclose(hits.distance, 2.5, atol=1e-4)
    finally:
        reference.close()


def test_bad_inputs_raise() -> None:
    scene = RayScene(trimesh.creation.box((1, 1, 1)))
    ok = np.zeros((2, 3))
    up = np.array([[0.0, 0.0, 1.0]] * 2)
    with pytest.raises(ValueError, match="shape"):
        scene.first_hit(np.zeros((2, 2)), up)
    with pytest.raises(ValueError, match="shape"):
        scene.first_hit(ok, up[:1])
    with pytest.raises(ValueError, match="NaN"):
        scene.first_hit(np.array([[0, np.nan, 0], [0, 0, 0]]), up)
    with pytest.raises(ValueError, match="zero-length"):
        scene.first_hit(ok, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="max_distance"):
        scene.first_hit(ok, up, max_distance=-1.0)
    with pytest.raises(ValueError, match="max_distance"):
        scene.first_hit(ok, up, max_distance=np.array([1.0, np.nan]))
    with pytest.raises(ValueError, match="target"):
        scene.any_hit(ok, up, target="walls")
    with pytest.raises(ValueError, match="min_distance"):
        RayScene(None, None, min_distance=-1.0)


def test_threaded_batches_equal_one_thread(robot: Robot) -> None:
    # Large enough for several chunks; both queries, both targets, NaN detection in a late chunk.
    rng = np.random.default_rng(3)
    origins, directions = _random_rays(rng, 5 * RayScene.MIN_RAYS_PER_THREAD + 17, 2.5)
    limits = rng.uniform(0.5, 4.0, len(origins))
    one, many = (RayScene(_box_scene(), robot, threads=t) for t in (1, 3))
    for target in ("all", "robot", "scene"):
        a = one.first_hit(origins, directions, limits, target=target)
        b = many.first_hit(origins, directions, limits, target=target)
        np.testing.assert_array_equal(a.distance, b.distance)
        np.testing.assert_array_equal(a.link_index, b.link_index)
        ends = origins + directions
        np.testing.assert_array_equal(
            one.any_hit(origins, ends, target=target), many.any_hit(origins, ends, target=target)
        )
    assert np.isfinite(a.distance).any() and not np.isfinite(a.distance).all()
    bad = directions.copy()
    bad[-1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        many.first_hit(origins, bad)


def test_robot_pose_cache_returns_each_pose_exactly() -> None:
    rng = np.random.default_rng(4)
    origins, directions = _random_rays(rng, 3000, 1.5)
    with Robot() as r:
        cached = RayScene(None, r, robot_cache_size=2)
        poses = [POSTURES["stand"], POSTURES["crawl"], POSTURES["stand"]]
        for posture in poses:
            r.set_configuration((0, 0, posture.base_height), (0, 0, 0, 1), posture.joint_angles)
            cached.update_robot()
            fresh = RayScene(None, r, robot_cache_size=0)
            np.testing.assert_array_equal(
                cached.first_hit(origins, directions).distance,
                fresh.first_hit(origins, directions).distance,
            )
        assert len(cached._robot_cache) == 2
        r.set_configuration((0.1, 0, 0.5))  # a third pose evicts the oldest
        cached.update_robot()
        assert len(cached._robot_cache) == 2
    with pytest.raises(ValueError, match="robot_cache_size"):
        RayScene(robot_cache_size=-1)
    with pytest.raises(ValueError, match="threads"):
        RayScene(threads=0)


def test_chunk_bounds_cover_the_batch_in_order() -> None:
    assert chunk_bounds(10, 4, 100) == [(0, 10)]  # small batches stay whole
    assert chunk_bounds(0, 4, 100) == [(0, 0)]
    bounds = chunk_bounds(1001, 3, 100)
    assert bounds[0][0] == 0 and bounds[-1][1] == 1001 and len(bounds) == 3
    assert all(a[1] == b[0] for a, b in zip(bounds, bounds[1:], strict=False))
    assert run_chunks(lambda lo, hi: hi - lo, bounds) == [b - a for a, b in bounds]
    with pytest.raises(ZeroDivisionError):  # a worker's exception reaches the caller
        run_chunks(lambda lo, hi: 1 // (lo - lo), bounds)


def test_joint_scene_equals_the_nearer_of_robot_and_scene(robot: Robot) -> None:
    rng = np.random.default_rng(5)
    origins, directions = _random_rays(rng, 4000, 2.5)
    world = RayScene(_box_scene(), robot)
    both = world.first_hit(origins, directions, 6.0)
    alone = [world.first_hit(origins, directions, 6.0, target=t) for t in ("robot", "scene")]
    np.testing.assert_allclose(
        both.distance, np.minimum(alone[0].distance, alone[1].distance), rtol=0, atol=1e-9
    )
    robot_first = alone[0].distance < alone[1].distance
    np.testing.assert_array_equal(both.hit_robot, robot_first)
    np.testing.assert_array_equal(both.link_index[robot_first], alone[0].link_index[robot_first])
    assert robot_first.any() and (np.isfinite(alone[1].distance) & ~robot_first).any()
    ends = origins + 2.0 * directions
    np.testing.assert_array_equal(
        world.any_hit(origins, ends),
        world.any_hit(origins, ends, target="robot") | world.any_hit(origins, ends, target="scene"),
    )


def test_concurrent_callers_of_one_scene_get_their_own_answers(robot: Robot) -> None:
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(6)
    batches = [_random_rays(rng, 3 * RayScene.MIN_RAYS_PER_THREAD + k, 2.5) for k in range(6)]
    world = RayScene(_box_scene(), robot)
    expected = [world.first_hit(o, d).distance for o, d in batches]
    with ThreadPoolExecutor(3) as callers:
        got = list(callers.map(lambda b: world.first_hit(*b).distance, batches))
    for e, g in zip(expected, got, strict=True):
        np.testing.assert_array_equal(e, g)
