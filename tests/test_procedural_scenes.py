"""Procedural scene families: determinism, disjoint splits, collision-free motion, the env."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import trimesh
from gymnasium.utils.env_checker import check_env
from hypothesis import given
from hypothesis import strategies as st

import envs  # noqa: F401  (registers the environments)
from envs.robot import Robot
from envs.scenes import load_scene
from envs.scenes.geometry import Primitive
from envs.scenes.procedural import (
    FAMILIES,
    SEEDS_PER_SPLIT,
    draw_scene,
    generator,
    scene_file,
    scene_seed,
    scene_text,
)
from envs.scenes.procedural.collision import CollisionChecker, signed_distances
from envs.scenes.procedural.paths import lipschitz_envelope, support_height

FAST = {"resolution": 0.2, "image_scale": 0.1, "episode_length": 3}


@pytest.fixture(scope="module", autouse=True)
def scene_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A private scene cache, so the tests neither read nor fill the user's."""
    folder = tmp_path_factory.mktemp("scene_cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("MANY_SENSOR_SCENE_CACHE", str(folder))
        yield folder


@pytest.fixture(scope="module")
def robot() -> Iterator[Robot]:
    with Robot() as r:
        yield r


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_same_seed_same_scene_byte_for_byte_and_cached(family: str) -> None:
    path = scene_file(family, "train", 7)
    assert scene_text(draw_scene(family, "train", 7)) == path.read_text()
    assert scene_file(family, "train", 7) == path  # the cache answers, nothing regenerated


def test_other_seed_or_split_gives_another_scene() -> None:
    first = scene_text(draw_scene("reveal", "train", 7))
    assert scene_text(draw_scene("reveal", "train", 8)) != first
    assert scene_text(draw_scene("reveal", "test", 7)) != first


def test_scene_cache_is_keyed_by_content(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    monkeypatch.setenv("MANY_SENSOR_SCENE_CACHE", str(tmp_path))
    easy, hard = scene_file("reveal", "train", 1, 0.0), scene_file("reveal", "train", 1, 1.0)
    assert easy != hard and easy.parent == tmp_path
    assert easy.read_text() != hard.read_text()

    def no_generation(*args: object) -> None:
        raise AssertionError("a cached scene was generated again")

    # A new process (empty memory cache) finds the file; the sweep does not regenerate.
    monkeypatch.setattr(generator, "draw_scene", no_generation)
    monkeypatch.setattr(generator, "_MEMORY", {})
    assert scene_file("reveal", "train", 1, 0.0) == easy
    with pytest.raises(AssertionError, match="generated again"):
        scene_file("reveal", "train", 2, 0.0)


@given(st.integers(0, SEEDS_PER_SPLIT - 1), st.integers(0, SEEDS_PER_SPLIT - 1))
def test_train_and_test_scene_seeds_never_overlap(train: int, test: int) -> None:
    assert scene_seed("train", train) != scene_seed("test", test)
    assert 0 <= scene_seed("train", train) < SEEDS_PER_SPLIT <= scene_seed("test", test)
    assert scene_seed("test", test) < 2 * SEEDS_PER_SPLIT


@pytest.mark.parametrize("bad", [-1, SEEDS_PER_SPLIT, 1.5, True, "3"])
def test_scene_seed_outside_its_range_is_an_error(bad: object) -> None:
    with pytest.raises(ValueError, match="seed"):
        scene_seed("train", bad)  # type: ignore[arg-type]


def test_bad_family_split_difficulty_name_the_field() -> None:
    with pytest.raises(ValueError, match="family must be one of"):
        draw_scene("volcano", "train", 0)
    with pytest.raises(ValueError, match="split must be one of"):
        draw_scene("ladder", "validation", 0)
    with pytest.raises(ValueError, match="difficulty"):
        draw_scene("ladder", "train", 0, difficulty=1.5)


def _mesh_depth(solid: Primitive, points: np.ndarray) -> np.ndarray:
    """Independent reference: depth (m) of points inside a solid's convex triangle mesh, from
    its face planes (positive inside, negative outside; exact inside the mesh)."""
    mesh = solid.mesh()
    offsets = np.einsum("fi,fi->f", mesh.face_normals, mesh.triangles[:, 0])
    return np.min(offsets[None] - points @ mesh.face_normals.T, axis=1)


def _inside_any_solid(primitives: tuple[Primitive, ...], points: np.ndarray) -> np.ndarray:
    """Points more than the checker's tolerance inside a solid's mesh (contact does not count)."""
    inside = np.zeros(len(points), dtype=bool)
    for p in primitives:
        low, high = p.mesh().bounds
        near = np.all((points > low) & (points < high), axis=1)
        if near.any():
            candidates = np.flatnonzero(near)
            inside[candidates[_mesh_depth(p, points[candidates]) > 0.006]] = True
    return inside


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_trajectory_is_collision_free_against_an_independent_check(
    family: str, robot: Robot
) -> None:
    scene = draw_scene(family, "test", 2)
    mesh_points = []
    for name, mesh in robot.link_meshes().items():
        if not mesh.is_empty:
            mesh_points.append((name, trimesh.sample.sample_surface(mesh, 150, seed=1)[0]))
    for t in np.linspace(0.0, scene.trajectory.duration, 9):
        scene.apply(robot, float(t))
        poses = robot.link_poses()
        points = np.vstack([p @ poses[n][1].T + poses[n][0] for n, p in mesh_points])
        assert not _inside_any_solid(scene.primitives, points).any(), (family, t)


def test_checker_finds_a_solid_through_the_robot(robot: Robot) -> None:
    scene = load_scene("surprise_valve")
    checker = CollisionChecker(robot)
    times = np.arange(0.0, 2.0, 0.1)
    assert checker.first_collision(scene.primitives, scene.trajectory, times) is None
    c = scene.trajectory.at(1.0)
    beam = Primitive("box", (0.04, 3.0, 0.04), tuple(c.base_position), (0, 0, 0), "beam")
    found = checker.first_collision((*scene.primitives, beam), scene.trajectory, times)
    assert found is not None and found.label == "beam" and found.time <= 1.0
    pebble = Primitive("box", (0.05, 0.05, 0.05), tuple(c.base_position), (0, 0, 0), "pebble")
    found = checker.first_collision((*scene.primitives, pebble), scene.trajectory, times)
    assert found is not None and found.label == "pebble"  # wholly inside the trunk


@given(
    st.sampled_from(["box", "cylinder"]),
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
    st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3),
)
def test_signed_distance_sign_matches_mesh_containment(
    kind: str, point: list[float], rpy: list[float]
) -> None:
    dims = (0.6, 0.3, 0.4) if kind == "box" else (0.3, 0.5)
    solid = Primitive(kind, dims, (0.1, -0.2, 0.05), tuple(rpy), "s")
    p = np.array([point])
    distance = signed_distances([solid], p)[0, 0]
    depth = _mesh_depth(solid, p)[0]
    if kind == "box" or abs(distance) > 0.01:  # the cylinder mesh is a 32-gon
        assert (distance < 0) == (depth > 0)
        if depth > 0:  # inside, the face-plane depth is the exact distance to the surface
            assert -distance == pytest.approx(depth, abs=1e-9 if kind == "box" else 0.005)


def test_support_height_never_below_a_solid_and_envelope_bounds_slope() -> None:
    rng = np.random.default_rng(0)
    solids = [
        Primitive(
            "box",
            tuple(rng.uniform(0.1, 0.5, 3)),
            (*rng.uniform(-1, 1, 2), 0.1),
            (0, 0, float(rng.uniform(0, 3))),
            "b",
        )
        for _ in range(10)
    ]
    points = np.column_stack([rng.uniform(-1.5, 1.5, (4000, 2)), np.zeros(4000)])
    height = support_height(solids)(points[:, :2])
    for s in solids:
        local = signed_distances([s], np.column_stack([points[:, :2], np.full(4000, 0.1)]))[0]
        under = local < 0
        assert np.all(height[under] >= s.position[2] + s.dimensions[2] / 2 - 1e-12)
    values = rng.uniform(0, 1, 50)
    envelope = lipschitz_envelope(values, 0.05, 0.25)
    assert np.all(envelope >= values) and np.all(np.abs(np.diff(envelope)) <= 0.25 * 0.05 + 1e-12)


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_check_env_passes_on_every_family(family: str) -> None:
    env = gym.make("ManySensor/Procedural-v0", family=family, split="test", scene_seed=0, **FAST)
    try:
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_reset_seed_draws_the_scene_of_its_split() -> None:
    env = gym.make("ManySensor/Procedural-v0", family="reveal", split="test", **FAST)
    try:
        _, info = env.reset(seed=4)
        assert info["scene"] == "reveal_test_4"
        geometry = env.unwrapped.model.scene.primitives
        _, info = env.reset(seed=5)
        assert info["scene"] == "reveal_test_5"
        first, info = env.reset(seed=4)
        assert env.unwrapped.model.scene.primitives == geometry
        again, _ = env.reset(seed=4)
        for key in first:
            np.testing.assert_array_equal(first[key], again[key])
    finally:
        env.close()
    with pytest.raises(ValueError, match="drop 'scene'"):
        gym.make("ManySensor/Procedural-v0", scene="ladder_scan")
    with pytest.raises(ValueError, match="family must be one of"):
        gym.make("ManySensor/Procedural-v0", family="volcano")
