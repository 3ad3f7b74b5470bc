"""Occupancy map: hand-computed metrics, sensor model, OctoMap cross-check, invariants, errors."""

from __future__ import annotations

import math

import numpy as np
import octomap
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, stats

from envs.occupancy import OccupancyMap
from envs.octomap_io import read_bt, to_octree, write_bt
from envs.sensor_model import (
    SensorModel,
    binary_entropy_bits,
    gaussian_inside_probability,
    log_odds_entropy_bits,
)


def _h(p: float) -> float:
    return -(p * math.log2(p) + (1 - p) * math.log2(1 - p))


def _sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


def _frustum_cloud(
    rng: np.random.Generator, origin: np.ndarray, n: int = 4000, near: float = 1.0, far: float = 3.0
) -> np.ndarray:
    """Random endpoints inside a forward-looking (+x) cone of half-angle ~30°."""
    d = np.column_stack([np.ones(n), rng.uniform(-0.6, 0.6, n), rng.uniform(-0.4, 0.4, n)])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return origin + d * rng.uniform(near, far, n)[:, None]


# ------------------------------------------------------------------------ sensor model
def test_binary_entropy_reference_values() -> None:
    assert binary_entropy_bits(0.5) == pytest.approx(1.0)
    assert binary_entropy_bits(0.0) == 0.0 and binary_entropy_bits(1.0) == 0.0
    for p in (0.1192, 0.3, 0.4, 0.7, 0.971):
        assert binary_entropy_bits(p) == pytest.approx(_h(p), rel=1e-12)
        assert log_odds_entropy_bits(math.log(p / (1 - p))) == pytest.approx(_h(p), rel=1e-12)
    assert log_odds_entropy_bits(0.0) == pytest.approx(1.0)


@pytest.mark.parametrize("distance", [0.2, 1.0, 2.0, 2.7, 3.5, 4.0])
def test_gaussian_endpoint_probability_matches_numerical_integral(distance: float) -> None:
    res, lam = 0.05, 0.005
    sigma = lam * distance**2
    integral, _ = integrate.quad(
        lambda x: stats.norm.pdf(x, loc=distance, scale=sigma),
        distance - res / 2,
        distance + res / 2,
    )
    assert gaussian_inside_probability(distance, res, lam) == pytest.approx(integral, abs=1e-9)
    model = SensorModel(resolution=res, axial_noise_coefficient=lam)
    assert model.hit_probability(distance) == pytest.approx(min(0.5 + 0.5 * integral, 0.971))


def test_gaussian_hit_probability_weakens_with_range_but_stays_occupied() -> None:
    p = SensorModel().hit_probability(np.linspace(0.1, 4.0, 50))
    assert np.all(p > 0.5) and np.all(p <= 0.971)
    assert np.all(np.diff(p) <= 1e-15)
    # At the 4 m range limit one hit is weaker than OctoMap's constant p_hit = 0.7.
    assert p[-1] < 0.7


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("resolution", -0.05),
        ("resolution", float("nan")),
        ("endpoint_model", "beam"),
        ("free_probability", 0.6),
        ("clamp_max", 1.2),
        ("occupied_threshold", 0.4),
        ("occupied_threshold", 0.98),  # above clamp_max = 0.971: no voxel would ever count
        ("axial_noise_coefficient", float("inf")),
        ("axial_noise_coefficient", -0.1),
        ("resolution", "0.05"),
        ("free_probability", True),
    ],
)
def test_bad_sensor_model_settings_name_the_field(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        SensorModel(**{field: value})


# ---------------------------------------------------------------- hand-computed metrics
def test_single_ray_on_a_tiny_grid_gives_hand_computed_metrics() -> None:
    model = SensorModel(resolution=0.1, endpoint_model="fixed")
    grid = OccupancyMap(center=(0.0, 0.0, 0.0), size=0.5, sensor_model=model)
    assert grid.shape == (5, 5, 5) and grid.entropy == 125.0
    # From the centre of voxel (0, 2, 2) to the centre of voxel (3, 2, 2): 3 free, 1 hit.
    origin = grid.index_to_world([[0, 2, 2]])[0]
    end = grid.index_to_world([[3, 2, 2]])[0]
    result = grid.insert_point_cloud(origin, end[None])
    assert (result.n_free_updates, result.n_hit_updates) == (3, 1)
    expected = 121 * 1.0 + 3 * _h(0.4) + _h(0.7)
    assert grid.entropy == pytest.approx(expected, rel=1e-9)
    assert grid.recompute_metrics()[0] == pytest.approx(expected, rel=1e-9)
    assert grid.surface_count == 1  # P = 0.7 = P_occ counts as surface
    probs = grid.probabilities()
    assert probs[3, 2, 2] == pytest.approx(0.7, abs=1e-6)
    np.testing.assert_allclose(probs[0:3, 2, 2], 0.4, atol=1e-6)


@pytest.mark.parametrize("distance", [2.0, 3.0, 4.2])
def test_gaussian_hit_uses_the_range_of_the_endpoint_voxels_centre(distance: float) -> None:
    """SPEC §3: the endpoint voxel gets logit(0.5 + 0.5·P_in) with P_in the normal mass of the
    voxel, σ = λ·d², d the range of that voxel's centre (not of the point inside it)."""
    model = SensorModel(resolution=0.05)
    grid = OccupancyMap(center=(0.0, 0.0, 0.0), size=10.0, sensor_model=model)
    origin = grid.index_to_world([[10, 100, 100]])[0]
    point = origin + [distance + 0.013, 0.011, -0.007]  # off the voxel centre
    grid.insert_point_cloud(origin, point[None])
    index = grid.world_to_index(point[None])[0]
    centre = grid.index_to_world(index[None])[0]
    d = float(np.linalg.norm(centre - origin))
    sigma = model.axial_noise_coefficient * d * d
    inside = stats.norm.cdf(0.025, scale=sigma) - stats.norm.cdf(-0.025, scale=sigma)
    p = min(0.5 + 0.5 * inside, model.clamp_max)
    assert grid.log_odds[tuple(index)] == pytest.approx(math.log(p / (1 - p)), abs=2e-6)


def test_repeated_updates_clamp_at_octomap_thresholds() -> None:
    model = SensorModel(resolution=0.1, endpoint_model="fixed")
    grid = OccupancyMap(size=1.0, sensor_model=model)
    origin = grid.index_to_world([[0, 5, 5]])[0]
    end = grid.index_to_world([[8, 5, 5]])[0]
    for _ in range(30):
        grid.insert_point_cloud(origin, end[None])
    probs = grid.probabilities()
    assert probs[8, 5, 5] == pytest.approx(0.971, abs=1e-5)
    assert probs[3, 5, 5] == pytest.approx(0.1192, abs=1e-5)
    entropy, surface = grid.recompute_metrics()
    assert grid.entropy == pytest.approx(entropy, rel=1e-9) and grid.surface_count == surface


def test_each_voxel_updated_once_per_cloud_and_hits_win() -> None:
    model = SensorModel(resolution=0.1, endpoint_model="fixed")
    grid = OccupancyMap(size=1.0, sensor_model=model)
    origin = grid.index_to_world([[0, 5, 5]])[0]
    near = grid.index_to_world([[4, 5, 5]])[0]
    far = grid.index_to_world([[8, 5, 5]])[0]
    # Ten points in the same end voxel and one ray passing through it further on.
    cloud = np.vstack([np.repeat(near[None], 10, axis=0) + 0.01, far[None]])
    result = grid.insert_point_cloud(origin, cloud)
    probs = grid.probabilities()
    assert probs[4, 5, 5] == pytest.approx(0.7, abs=1e-6)  # one hit, not ten; not freed
    assert probs[2, 5, 5] == pytest.approx(0.4, abs=1e-6)  # one free update, not eleven
    assert result.n_hit_updates == 2 and result.n_free_updates == 7


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), gaussian=st.booleans())
def test_incremental_metrics_equal_recomputation(seed: int, gaussian: bool) -> None:
    rng = np.random.default_rng(seed)
    model = SensorModel(resolution=0.1, endpoint_model="gaussian" if gaussian else "fixed")
    grid = OccupancyMap(size=3.0, sensor_model=model)
    before_entropy = grid.entropy
    for _ in range(3):
        origin = rng.uniform(-1.4, 1.4, 3)
        cloud = origin + rng.normal(size=(300, 3)) * rng.uniform(0.2, 3.0)
        result = grid.insert_point_cloud(origin, cloud)
        assert result.entropy_change == pytest.approx(grid.entropy - before_entropy, abs=1e-6)
        before_entropy = grid.entropy
    entropy, surface = grid.recompute_metrics()
    assert grid.entropy == pytest.approx(entropy, abs=1e-6)
    assert grid.surface_count == surface
    # The touched blocks are exactly the 4^3 blocks holding an updated voxel (30^3 voxels:
    # the last block per axis is partial).
    known = np.argwhere(grid.known_mask()) // 4
    expected = np.zeros(grid.touched_blocks.shape, dtype=bool)
    expected[tuple(known.T)] = True
    np.testing.assert_array_equal(grid.touched_blocks.astype(bool), expected)
    grid.reset()
    assert not grid.touched_blocks.any() and grid.entropy == grid.n_voxels


def test_fill_sets_a_uniform_belief_with_clamping_and_metrics() -> None:
    model = SensorModel(resolution=0.25)
    grid = OccupancyMap(size=1.0, sensor_model=model)
    grid.fill(10.0)  # above the clamp: stored at clamp_max
    assert np.all(grid.log_odds == np.float32(model.clamp_max_log_odds))
    assert grid.surface_count == grid.n_voxels and grid.touched_blocks.all()
    assert grid.entropy == pytest.approx(grid.n_voxels * _h(model.clamp_max), rel=1e-5)
    grid.fill(0.0)
    assert grid.entropy == grid.n_voxels and not grid.touched_blocks.any()
    with pytest.raises(ValueError, match="log_odds must be finite"):
        grid.fill(float("nan"))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_free_update_of_unknown_voxel_never_raises_entropy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    grid = OccupancyMap(size=2.0, sensor_model=SensorModel(resolution=0.1))
    origin = rng.uniform(-0.9, 0.9, 3)
    result = grid.insert_point_cloud(origin, origin + rng.normal(size=(200, 3)))
    assert result.entropy_change <= 0.0
    # One cloud into a fresh map: every updated voxel got exactly one free update (P = P_free)
    # or one hit (P > 0.5), and the entropy change is the sum of their changes from 1 bit.
    p = grid.probabilities()[grid.known_mask()]
    free, hit = p < 0.5, p > 0.5
    np.testing.assert_allclose(p[free], grid.sensor_model.free_probability, atol=1e-6)
    assert (free.sum(), hit.sum()) == (result.n_free_updates, result.n_hit_updates)
    assert np.all(free | hit)
    loss = np.sum(binary_entropy_bits(p) - 1.0)
    assert result.entropy_change == pytest.approx(loss, rel=1e-6, abs=1e-6)


# --------------------------------------------------------------------- grid boundaries
def test_points_outside_the_grid_only_free_the_inside_part() -> None:
    model = SensorModel(resolution=0.1, endpoint_model="fixed")
    grid = OccupancyMap(size=1.0, sensor_model=model)
    origin = grid.index_to_world([[2, 5, 5]])[0]
    far_outside = origin + np.array([[30.0, 0.0, 0.0], [0.0, -50.0, 0.0]])
    result = grid.insert_point_cloud(origin, far_outside)
    assert result.n_hit_updates == 0
    assert result.n_free_updates == 8 + 6 - 1  # x: voxels 2..9; y: 5..0, origin voxel shared
    assert grid.surface_count == 0


def test_cloud_entirely_outside_changes_nothing() -> None:
    grid = OccupancyMap(size=1.0, sensor_model=SensorModel(resolution=0.1))
    result = grid.insert_point_cloud((5.0, 5.0, 5.0), [[6.0, 6.0, 6.0], [7.0, 5.0, 5.0]])
    assert (result.n_free_updates, result.n_hit_updates) == (0, 0)
    assert grid.entropy == grid.n_voxels and not grid.known_mask().any()


def test_origin_outside_the_grid_enters_it() -> None:
    grid = OccupancyMap(size=1.0, sensor_model=SensorModel(resolution=0.1))
    result = grid.insert_point_cloud((-3.0, 0.05, 0.05), [[0.05, 0.05, 0.05]])
    assert result.n_hit_updates == 1 and result.n_free_updates == 5


# ----------------------------------------------------------------------------- errors
def test_nan_points_are_skipped_or_rejected() -> None:
    grid = OccupancyMap(size=1.0, sensor_model=SensorModel(resolution=0.1))
    cloud = np.array([[0.3, 0.0, 0.0], [np.nan, 0.0, 0.0], [0.0, np.inf, 0.0]])
    result = grid.insert_point_cloud((0.0, 0.0, 0.0), cloud)
    assert result.n_skipped == 2 and result.n_hit_updates == 1
    with pytest.raises(ValueError, match="2 of 3 rows with NaN or inf"):
        grid.insert_point_cloud((0.0, 0.0, 0.0), cloud, invalid_points="raise")
    with pytest.raises(ValueError, match="invalid_points"):
        grid.insert_point_cloud((0.0, 0.0, 0.0), cloud, invalid_points="ignore")


@pytest.mark.parametrize(
    ("origin", "points", "message"),
    [
        ((0.0, 0.0), np.zeros((3, 3)), "origin must have shape"),
        ((0.0, np.nan, 0.0), np.zeros((3, 3)), "origin must be finite"),
        ((0.0, 0.0, 0.0), np.zeros((3, 2)), r"points must have shape \(N, 3\)"),
        ((0.0, 0.0, 0.0), np.zeros(3), r"points must have shape \(N, 3\)"),
    ],
)
def test_bad_insert_arguments_raise(origin: tuple, points: np.ndarray, message: str) -> None:
    grid = OccupancyMap(size=1.0, sensor_model=SensorModel(resolution=0.1))
    with pytest.raises(ValueError, match=message):
        grid.insert_point_cloud(origin, points)


def test_empty_cloud_is_a_no_op() -> None:
    grid = OccupancyMap(size=1.0, sensor_model=SensorModel(resolution=0.1))
    result = grid.insert_point_cloud((0.0, 0.0, 0.0), np.empty((0, 3)))
    assert result.n_points == 0 and grid.entropy == grid.n_voxels


def test_bad_grid_size_raises() -> None:
    with pytest.raises(ValueError, match="size must be"):
        OccupancyMap(size=0.01, sensor_model=SensorModel(resolution=0.1))
    with pytest.raises(ValueError, match="voxels"):
        OccupancyMap(size=200.0, sensor_model=SensorModel(resolution=0.01))
    with pytest.raises(ValueError, match=r"size must be a number or 3 numbers \(m\)"):
        OccupancyMap(size=[1.0, 2.0])


# ------------------------------------------------------------------- OctoMap reference
def _octomap_occupied_in(grid: OccupancyMap, tree: octomap.OcTree) -> set[tuple[int, int, int]]:
    occupied_points, _ = tree.extractPointCloud()
    idx = grid.world_to_index(occupied_points)
    return {tuple(v) for v in idx[idx[:, 0] >= 0]}


def test_occupied_set_agrees_with_octomap() -> None:
    rng = np.random.default_rng(7)
    model = SensorModel(resolution=0.05, endpoint_model="fixed")
    grid = OccupancyMap(size=6.0, sensor_model=model)
    tree = octomap.OcTree(0.05)
    # A wall and random clutter seen from three origins, so free updates also erode hits.
    for origin in ([-2.0, 0.1, 0.2], [-1.5, -1.0, 0.0], [-2.2, 0.9, -0.3]):
        o = np.array(origin)
        cloud = _frustum_cloud(rng, o, n=5000, near=1.0, far=4.0)
        wall = rng.uniform(-1.0, 1.0, (3000, 3)) * [0.0, 1.5, 1.0] + [1.5, 0.0, 0.0]
        cloud = np.vstack([cloud, wall])
        grid.insert_point_cloud(o, cloud)
        tree.insertPointCloud(cloud, o, maxrange=-1.0)
    ours = {tuple(v) for v in np.argwhere(grid.probabilities() > 0.5)}
    theirs = _octomap_occupied_in(grid, tree)
    union = ours | theirs
    agreement = len(ours & theirs) / len(union)
    assert len(union) > 5000
    assert agreement >= 0.99, f"occupied sets agree on only {agreement:.4f} of {len(union)}"


def test_free_and_hit_counts_equal_octomap_on_one_cloud() -> None:
    rng = np.random.default_rng(3)
    model = SensorModel(resolution=0.05, endpoint_model="fixed")
    grid = OccupancyMap(size=8.0, sensor_model=model)
    origin = np.array([0.013, -0.021, 0.007])
    cloud = _frustum_cloud(rng, origin, n=6000, near=2.0, far=3.9)
    result = grid.insert_point_cloud(origin, cloud)
    tree = octomap.OcTree(0.05)
    tree.insertPointCloud(cloud, origin, maxrange=-1.0)
    occupied, free = tree.extractPointCloud()
    assert abs(result.n_hit_updates - len(occupied)) <= 0.001 * len(occupied)
    assert abs(result.n_free_updates - len(free)) <= 0.01 * len(free)


def test_bt_export_reads_back(tmp_path) -> None:
    rng = np.random.default_rng(11)
    grid = OccupancyMap(size=4.0, sensor_model=SensorModel(resolution=0.05))
    origin = np.array([-1.0, 0.0, 0.0])
    grid.insert_point_cloud(origin, _frustum_cloud(rng, origin, n=3000))
    path = write_bt(grid, tmp_path / "map.bt")
    tree = read_bt(path)
    assert tree.getResolution() == pytest.approx(0.05)
    known = np.argwhere(grid.known_mask())
    labels = tree.getLabels(grid.index_to_world(known))
    expected = (grid.log_odds[tuple(known.T)] > 0).astype(int)
    np.testing.assert_array_equal(labels, expected)
    unknown = grid.index_to_world(np.argwhere(~grid.known_mask())[:500])
    assert np.all(tree.getLabels(unknown) == -1)
    with pytest.raises(ValueError, match=".bt"):
        write_bt(grid, tmp_path / "map.ot")
    with pytest.raises(FileNotFoundError):
        read_bt(tmp_path / "missing.bt")


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_export_refuses_voxels_beyond_octomaps_keys(side: float) -> None:
    """OctoMap's 16-bit keys hold ±32768 voxels (±1638.4 m at 0.05 m); it drops voxels beyond
    without a word, so the export refuses them, and keeps every voxel up to the edge."""
    model = SensorModel(resolution=0.05)
    edge = OccupancyMap(center=(side * (1638.4 - 0.5), 0, 0), size=1.0, sensor_model=model)
    edge.fill(1.0)
    assert to_octree(edge).getNumLeafNodes() == edge.known_mask().sum() == 8000
    beyond = OccupancyMap(center=(side * (1638.4 - 0.45), 0, 0), size=1.0, sensor_model=model)
    beyond.fill(1.0)
    with pytest.raises(ValueError, match=r"holds only \[-1638.4, 1638.4\) m per axis"):
        to_octree(beyond)


def test_world_to_index_is_half_open_at_the_grid_faces() -> None:
    """The grid spans [low, high) per axis: the low face is inside, the high face outside."""
    grid = OccupancyMap(center=(0.3, -0.2, 0.1), size=(1.0, 2.0, 0.5))
    low, high = grid.bounds
    res = grid.resolution
    inside_top = high - 1e-9
    points = np.array([low, inside_top, high, high + 0.5 * res, low - 1e-9])
    idx = grid.world_to_index(points)
    np.testing.assert_array_equal(idx[0], [0, 0, 0])
    np.testing.assert_array_equal(idx[1], np.array(grid.shape) - 1)
    np.testing.assert_array_equal(idx[2:], -1)
    for axis in range(3):  # one face at a time
        point = (low + high) / 2
        point[axis] = high[axis]
        assert grid.world_to_index(point[None])[0, 0] == -1
