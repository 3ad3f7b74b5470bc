"""Parameters of the point-cloud perception model ([S] §6.1), validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PerceptionConfig:
    """Point-cloud processing parameters (metres, radians).

    Ground removal: RANSAC plane fit on ``ransac_sample`` random points, ``ransac_iterations``
    hypotheses, inlier band and removal height ``ground_threshold``.
    Segmentation: voxel grid ``voxel`` for downsampling; Euclidean clustering joins voxel
    centroids closer than ``cluster_tolerance``; clusters of fewer than ``min_object_points``
    raw points are dropped; each object is split into ``n_parts`` parts by k-means.
    Viewpoint regions ([S] §6.1): occlusion vectors steeper than ``vertical_limit`` are dropped;
    the largest window of horizontal angles holding fewer than ``occluded_fraction`` of the rest
    is found and its middle third is the viewing angle; the region spans ``range_min`` to
    ``range_max`` from the part centroid. Occlusion vectors join up to ``max_part_points`` points
    of the part to up to ``max_other_points`` points of the object's other parts (seeded
    subsamples, which bound the cost per part).
    Rewards: ESF-like descriptor with ``esf_samples`` random point triples, ``esf_bins`` bins per
    histogram, distances binned up to ``esf_max_distance`` and an occupancy grid of
    ``esf_voxel``; rewards sum to ``reward_per_object`` per object before rounding.
    ``reward_temperature`` divides the summed Mahalanobis distance inside the exponential
    (``None``: the number of other parts, i.e. the mean distance; 1 is [S]'s literal sum, see
    :mod:`agents.som.perception.rewards`).
    ``seed`` seeds every random choice.

    ``ground_threshold`` 4 cm is twice the default lidar's range noise: at 6 cm the removed band
    took up to 5.2 % of a table's returns (its feet) on the shipped scenes, while at 4 cm the
    ground points it leaves form only clusters too small to keep (measured on the shipped and a
    16-beam scan: same objects, no ground return in any object).
    """

    ground_threshold: float = 0.04
    ransac_iterations: int = 100
    ransac_sample: int = 5000
    voxel: float = 0.05
    cluster_tolerance: float = 0.5
    min_object_points: int = 100
    n_parts: int = 5
    vertical_limit: float = math.pi / 8
    occluded_fraction: float = 0.1
    range_min: float = 1.0
    range_max: float = 4.0
    max_part_points: int = 64
    max_other_points: int = 256
    esf_samples: int = 2000
    esf_bins: int = 32
    esf_max_distance: float = 3.0
    esf_voxel: float = 0.1
    reward_per_object: float = 10.0
    reward_temperature: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        positive = (
            "ground_threshold",
            "voxel",
            "cluster_tolerance",
            "esf_max_distance",
            "esf_voxel",
            "reward_per_object",
            "range_max",
        )
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"PerceptionConfig.{name} must be finite and > 0, got {value!r}")
        counts = {
            "ransac_iterations": 1,
            "ransac_sample": 3,
            "min_object_points": 1,
            "n_parts": 1,
            "max_part_points": 1,
            "max_other_points": 1,
            "esf_samples": 1,
            "esf_bins": 2,
        }
        for name, low in counts.items():
            value = getattr(self, name)
            if not isinstance(value, int) or value < low:
                raise ValueError(
                    f"PerceptionConfig.{name} must be an integer >= {low}, got {value!r}"
                )
        checks = [
            ("vertical_limit", 0 < self.vertical_limit <= math.pi / 2, "in (0, pi/2]"),
            ("occluded_fraction", 0 < self.occluded_fraction <= 1, "in (0, 1]"),
            ("range_min", 0 <= self.range_min < self.range_max, "in [0, range_max)"),
            (
                "reward_temperature",
                self.reward_temperature is None or 0 < self.reward_temperature < math.inf,
                "None or finite and > 0",
            ),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(
                    f"PerceptionConfig.{name} must be {allowed}, got {getattr(self, name)!r}"
                )
