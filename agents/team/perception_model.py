"""The [S] §6.1 point-cloud pipeline as the team world's region model, with a per-object cache.

The world asks for regions from the revealed cloud every re-planning round; most objects are
unchanged since the last round, so each object's parts (k-means split, viewing range, region
polygon and descriptor) are cached under the exact content of its voxel centroids, and only new
or grown objects are recomputed. Rewards (discriminability against every part of the cloud) are
recomputed each time, as the set of parts changes.
"""

from __future__ import annotations

import hashlib
import warnings

import numpy as np
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from agents.som.perception import PerceptionConfig, esf_descriptor, part_rewards, segment
from agents.som.perception.pipeline import part_view
from agents.som.perception.segmentation import kmeans
from envs.team.regions import PRIMARY, Region, register_region_model

__all__ = ["PipelineRegionModel"]

_Parts = tuple[tuple[NDArray[np.float64], ...], tuple[NDArray[np.float64], ...]]


class PipelineRegionModel:
    """Regions of the parts of the objects found by :func:`agents.som.perception.segment` in a
    cloud (N, 3); rewards as :func:`agents.som.perception.part_rewards`."""

    def __init__(self, seed: int = 0, config: PerceptionConfig | None = None) -> None:
        self.config = config or PerceptionConfig(seed=seed)
        self._cache: dict[bytes, _Parts] = {}

    def _object_parts(self, points: NDArray) -> _Parts:
        """Region polygons (V, 2) and descriptors (D,) of one object's parts (voxel centroids
        (K, 3)), cached on its content. The k-means split is seeded by the config alone (not
        by the object's index, as in :func:`segment`), so the result depends only on the
        points and a cached answer equals a recomputed one."""
        key = hashlib.blake2b(points.tobytes(), digest_size=16).digest()
        if key not in self._cache:
            cfg = self.config
            part_of = kmeans(points, cfg.n_parts, seed=cfg.seed)
            centre = points.mean(axis=0)[:2]
            polys, descs = [], []
            for p in np.unique(part_of):
                pts, others = points[part_of == p], points[part_of != p]
                outward = pts.mean(axis=0)[:2] - centre
                _, poly = part_view(pts, others, outward, cfg, seed=cfg.seed + int(p))
                polys.append(poly)
                descs.append(
                    esf_descriptor(
                        np.resize(pts, (max(3, len(pts)), 3)),
                        cfg.esf_samples,
                        cfg.esf_bins,
                        cfg.esf_max_distance,
                        cfg.esf_voxel,
                        cfg.seed,
                    )
                )
            self._cache[key] = (tuple(polys), tuple(descs))
        return self._cache[key]

    def regions(self, points: NDArray[np.float64]) -> tuple[Region, ...]:
        pts = np.asarray(points, dtype=np.float64)
        if len(pts) < 3:
            return ()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            seg = segment(pts, self.config)
        polys, descs, owner = [], [], []
        for obj in range(seg.n_objects):
            o_polys, o_descs = self._object_parts(seg.points[seg.object_of == obj])
            polys += o_polys
            descs += o_descs
            owner += [obj] * len(o_polys)
        if not polys:
            return ()
        # One BLAS thread: the metric's SVD of a (P, 320) matrix ran 10-40x slower on two
        # OpenBLAS threads than on one while the machine was loaded (measured, 2 cores).
        with threadpool_limits(limits=1, user_api="blas"):
            _, rewards = part_rewards(
                np.array(descs),
                np.array(owner),
                self.config.reward_per_object,
                self.config.reward_temperature,
            )
        return tuple(Region(p, float(w), PRIMARY) for p, w in zip(polys, rewards, strict=True))


register_region_model("pipeline", lambda seed: PipelineRegionModel(seed))
