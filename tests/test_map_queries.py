"""Map queries behind the observations: block entropies and ray summaries vs. NumPy references."""

from __future__ import annotations

import numpy as np
import pytest

from envs.map_queries import block_mean_entropy, ray_entropy_summary
from envs.occupancy import OccupancyMap
from envs.sensor_model import SensorModel, log_odds_entropy_bits


def _random_map(seed: int) -> OccupancyMap:
    rng = np.random.default_rng(seed)
    grid = OccupancyMap(size=2.0, sensor_model=SensorModel(resolution=0.1))
    for _ in range(4):
        origin = rng.uniform(-0.9, 0.9, 3)
        grid.insert_point_cloud(origin, origin + rng.normal(size=(300, 3)))
    return grid


@pytest.mark.parametrize("stride", [1, 2, 3])
def test_block_entropy_matches_numpy(stride: int) -> None:
    grid = _random_map(0)
    entropy = log_odds_entropy_bits(grid.log_odds.astype(np.float64))
    # Box of 4 x 4 x 2 cells of 5 voxels centred on the origin, partly outside the map.
    result = block_mean_entropy(grid, (0.3, -0.2, 0.0), (4, 4, 2), (2.0, 2.0, 1.0), stride)
    padded = np.pad(entropy, 10, constant_values=1.0)  # outside the map counts as unknown
    first = np.floor(((0.3, -0.2, 0.0) - np.array([1.0, 1.0, 0.5]) - grid.grid_origin) / 0.1)
    first = first.astype(int) + 10
    expected = np.empty((4, 4, 2))
    for c in np.ndindex(4, 4, 2):
        lo = first + np.array(c) * 5
        block = padded[lo[0] : lo[0] + 5, lo[1] : lo[1] + 5, lo[2] : lo[2] + 5]
        expected[c] = block[::stride, ::stride, ::stride].mean()
    np.testing.assert_allclose(result, expected, rtol=1e-9)


def test_ray_summary_stops_at_the_first_occupied_voxel() -> None:
    grid = OccupancyMap(size=2.0, sensor_model=SensorModel(resolution=0.1, endpoint_model="fixed"))
    origin = np.array([-0.95, 0.05, 0.05])
    for _ in range(3):
        grid.insert_point_cloud(origin, [[0.35, 0.05, 0.05]])
    entropy, unknown, count = ray_entropy_summary(grid, origin[None], [[0.95, 0.05, 0.05]])
    line = log_odds_entropy_bits(grid.log_odds[:, 10, 10].astype(np.float64))
    assert count[0] == 14  # voxels 0 … 13, the occupied one included
    assert entropy[0] == pytest.approx(line[:14].mean())
    assert unknown[0] == 0.0
    entropy, unknown, count = ray_entropy_summary(grid, [[-0.95, 0.55, 0.05]], [[0.95, 0.55, 0.05]])
    assert count[0] == 20 and entropy[0] == pytest.approx(1.0) and unknown[0] == 1.0
    with pytest.raises(ValueError, match="same shape"):
        ray_entropy_summary(grid, np.zeros((2, 3)), np.zeros((3, 3)))


def test_ray_summary_stops_at_a_voxel_exactly_at_the_occupied_threshold() -> None:
    """P ≥ P_occ counts as occupied: one fixed-model hit gives P = 0.7 = P_occ exactly."""
    grid = OccupancyMap(size=2.0, sensor_model=SensorModel(resolution=0.1, endpoint_model="fixed"))
    origin = np.array([-0.95, 0.05, 0.05])
    grid.insert_point_cloud(origin, [[0.35, 0.05, 0.05]])
    assert grid.probabilities()[13, 10, 10] == pytest.approx(0.7, abs=1e-6)
    _, _, count = ray_entropy_summary(grid, origin[None], [[0.95, 0.05, 0.05]])
    assert count[0] == 14  # voxels 0 … 13, the one at P_occ included


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"stride": 1.5}, "stride must be an integer >= 1"),
        ({"stride": 0}, "stride must be an integer >= 1"),
        ({"stride": True}, "stride must be an integer >= 1"),
        ({"cells": (2.7, 2, 2)}, "cells must be 3 positive integers"),
        ({"cells": (0, 2, 2)}, "cells must be 3 positive integers"),
        ({"cells": (2, 2)}, "cells must be 3 positive integers"),
        ({"extent": (1.0, float("nan"), 1.0)}, "extent contains NaN"),
        ({"extent": (1.0, -1.0, 1.0)}, "extent must be 3 sizes > 0"),
        ({"extent": (1.0, 1.0)}, r"extent must have shape \(3\)"),
        ({"center": (0.0, float("nan"), 0.0)}, "center contains NaN"),
    ],
)
def test_block_mean_entropy_refuses_bad_arguments(kwargs: dict, message: str) -> None:
    grid = OccupancyMap(size=2.0, sensor_model=SensorModel(resolution=0.1))
    args = {"center": (0.0, 0.0, 0.0), "cells": (2, 2, 2), "extent": (1.0, 1.0, 1.0), **kwargs}
    with pytest.raises(ValueError, match=message):
        block_mean_entropy(grid, **args)


def test_ray_entropy_summary_refuses_bad_rays() -> None:
    grid = OccupancyMap(size=2.0, sensor_model=SensorModel(resolution=0.1))
    with pytest.raises(ValueError, match=r"starts must have shape \(N, 3\)"):
        ray_entropy_summary(grid, np.zeros((2, 6)), np.ones((2, 6)))
    with pytest.raises(ValueError, match="starts contains NaN"):
        ray_entropy_summary(grid, [[np.nan, 0.0, 0.0]], [[0.5, 0.0, 0.0]])
    with pytest.raises(ValueError, match="ends contains NaN or infinite"):
        ray_entropy_summary(grid, [[0.0, 0.0, 0.0]], [[np.inf, 0.0, 0.0]])
