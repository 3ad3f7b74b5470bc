"""Scheduler kernels: A-ExpJ and pixel sampling, the orientation prior, the expected entropy
loss of a voxel and the information of a ray."""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np
import pytest
from scipy import stats

import envs  # noqa: F401
from agents.info_gain import rays_information
from agents.sampling import OrientationPrior, a_expj_sample, sample_pixel_sets
from agents.voxel_loss import expected_entropy_loss, known_voxel_loss, loss_tables
from envs.occupancy import OccupancyMap
from envs.sensor_model import SensorModel


def _exact_pair_probabilities(w: np.ndarray) -> dict[tuple[int, int], float]:
    """P(unordered pair) for two successive draws without replacement, ∝ weight."""
    total = w.sum()
    return {
        (i, j): w[i] / total * w[j] / (total - w[i]) + w[j] / total * w[i] / (total - w[j])
        for i, j in combinations(range(len(w)), 2)
    }


def test_a_expj_matches_weighted_sampling_without_replacement() -> None:
    weights = np.array([5.0, 1.0, 2.0, 0.5, 3.0, 1.5])
    rng = np.random.default_rng(0)
    draws = 20_000
    counts: dict[tuple[int, int], int] = {}
    for _ in range(draws):
        pair = tuple(sorted(a_expj_sample(weights, 2, rng)))
        counts[pair] = counts.get(pair, 0) + 1
    expected = _exact_pair_probabilities(weights)
    observed = np.array([counts.get(p, 0) for p in expected])
    _, p_value = stats.chisquare(observed, np.array(list(expected.values())) * draws)
    assert p_value > 1e-3


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1e12, 1e17])
def test_a_expj_draws_do_not_depend_on_the_weights_scale(scale: float) -> None:
    # Proportional sampling is scale-free, and so are A-ExpJ's key order and jumps: the same
    # seed must give the same draws (with u^(1/w) itself the keys under- or overflow).
    weights = np.array([5.0, 1.0, 2.0, 0.5, 3.0, 1.5, 1e-3])
    base, scaled = np.random.default_rng(1), np.random.default_rng(1)
    for _ in range(200):
        expected = a_expj_sample(weights, 3, base)
        np.testing.assert_array_equal(a_expj_sample(weights * scale, 3, scaled), expected)


def test_pixel_sets_are_uniform_subsets_without_replacement() -> None:
    # Every 2-subset of 6 pixels equally likely (chi-square), rows distinct and independent.
    draws = 30_000
    sets = sample_pixel_sets(6, 2 / 6, draws, np.random.default_rng(1))
    assert sets.shape == (draws, 2) and np.all(sets[:, 0] != sets[:, 1])
    pairs = np.sort(sets, axis=1)
    observed = np.bincount(pairs[:, 0] * 6 + pairs[:, 1], minlength=36)
    observed = observed[[i * 6 + j for i, j in combinations(range(6), 2)]]
    _, p_value = stats.chisquare(observed)
    assert p_value > 1e-3
    big = sample_pixel_sets(38_304, 0.01, 3, np.random.default_rng(2))
    assert big.shape == (3, 383) and all(len(set(row)) == 383 for row in big)
    assert big.min() >= 0 and big.max() < 38_304
    with pytest.raises(ValueError, match="pixel fraction"):
        sample_pixel_sets(10, 0.0, 1, np.random.default_rng(0))


def test_a_expj_rejects_bad_arguments() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="positive"):
        a_expj_sample([1.0, 0.0], 1, rng)
    with pytest.raises(ValueError, match="m must be"):
        a_expj_sample([1.0, 2.0], 3, rng)


def test_orientation_prior_weights_favour_cameras_facing_it() -> None:
    rng = np.random.default_rng(1)
    directions = OrientationPrior.named("ground").sample_directions(rng)
    axes = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    w = OrientationPrior.camera_weights(directions, axes)
    assert w[0] > w[1] > w[2] > 0


def _eel(log_odds: float, distance: float = 1.0) -> float:
    model = SensorModel()
    return expected_entropy_loss(
        log_odds,
        distance,
        model.resolution,
        model.axial_noise_coefficient,
        True,
        model.fixed_hit_probability,
        model.free_log_odds,
        model.clamp_min_log_odds,
        model.clamp_max_log_odds,
        model.clamp_max,
    )


def test_expected_entropy_loss_vanishes_when_certain_and_peaks_above_half() -> None:
    model = SensorModel()
    assert _eel(math.inf) == 0.0 and _eel(-math.inf) == 0.0  # P = 1 and P = 0
    assert _eel(60.0) == pytest.approx(0.0, abs=1e-12)
    assert _eel(-60.0) == pytest.approx(0.0, abs=1e-12)
    # At the clamping threshold an occupied voxel expects a hit that the clamp absorbs.
    assert _eel(model.clamp_max_log_odds) == pytest.approx(0.0, abs=1e-12)
    # An unknown voxel near the camera promises more than well-known ones. (Eq. 13 peaks above
    # P = 0.5 here, where the Gaussian hit update outweighs the free update.)
    for p in (0.13, 0.2, 0.95):
        assert _eel(0.0, distance=1.0) > abs(_eel(math.log(p / (1 - p)), distance=1.0))
    # The issue expects the largest loss near P = 0.5; eq. 13 puts it above (see
    # agents/SCHEDULING_RESULTS.md): at 1 m near P = 0.72, with twice the loss at 0.5.
    grid = np.linspace(0.02, 0.98, 97)
    losses = [_eel(math.log(p / (1 - p)), distance=1.0) for p in grid]
    assert 0.65 < grid[int(np.argmax(losses))] < 0.8
    assert max(losses) > 1.9 * _eel(0.0, distance=1.0)
    assert _eel(0.0, distance=0.5) > _eel(0.0, distance=3.5) > 0  # weaker far away


def test_tabulated_loss_matches_the_direct_formula_inside_and_beyond_the_clamps() -> None:
    model = SensorModel()
    tables = loss_tables(model)
    for distance in (0.7, 2.5, 4.2):
        row = int(distance / tables.table_step)
        d_row = (row + 0.5) * tables.table_step  # the range that the table row stands for
        for log_odds in (-60.0, -3.0, model.clamp_min_log_odds, -0.4, 0.0, 0.9, 3.0, 5.0, 60.0):
            assert known_voxel_loss(log_odds, tables.hit_log_odds[row], tables) == pytest.approx(
                _eel(log_odds, d_row), abs=1e-7
            ), (distance, log_odds)


def test_self_occluded_voxels_contribute_nothing() -> None:
    grid = OccupancyMap(size=4.0, sensor_model=SensorModel(resolution=0.1))
    starts = np.zeros((3, 3))
    ends = np.array([[1.5, 0.0, 0.0], [0.0, 1.5, 0.0], [0.0, 0.0, 1.5]])
    open_sums, counts = rays_information(grid, starts, ends, "expected_entropy_loss")
    hidden_sums, hidden_counts = rays_information(
        grid, starts, ends, "expected_entropy_loss", np.array([np.inf, 0.0, 0.75])
    )
    assert np.all(open_sums > 0) and np.array_equal(counts, hidden_counts)
    assert hidden_sums[0] == pytest.approx(open_sums[0])
    assert hidden_sums[1] == 0.0
    assert 0 < hidden_sums[2] < open_sums[2]


def test_rays_stop_at_the_first_occupied_voxel() -> None:
    grid = OccupancyMap(size=4.0, sensor_model=SensorModel(resolution=0.1, endpoint_model="fixed"))
    for _ in range(3):
        grid.insert_point_cloud((0.0, 0.0, 0.0), [[1.05, 0.05, 0.05]])
    sums, counts = rays_information(
        grid, np.array([[0.05, 0.05, 0.05]]), np.array([[1.95, 0.05, 0.05]]), "entropy"
    )
    assert counts[0] == 11  # x = 0.05 … 1.05 m, the occupied voxel included
    full, full_counts = rays_information(
        grid, np.array([[0.05, 0.05, 0.05]]), np.array([[1.95, 0.05, 0.05]]), "occlusion_aware"
    )
    assert full_counts[0] == 20  # volumetric metrics see through to x = 1.95 m
