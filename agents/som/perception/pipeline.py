"""From a world point cloud to SOM nodes: parts, viewpoint regions and rewards ([S] §6.1).

    seg -> parts (k-means) -> per part: occlusion angles -> viewing range -> region polygon
                                        ESF-like descriptor -> discriminability -> reward

:func:`perceive` runs it all on a cloud (N, 3) (world frame, metres, z up) and returns a
:class:`Perception` whose :meth:`Perception.problem` is a SOM :class:`agents.som.Problem` with
one node per part. Per-part work (occlusion angles, descriptors) runs in compiled kernels that
release the GIL, spread over the process's cores.
"""

from __future__ import annotations

import functools
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from threadpoolctl import ThreadpoolController

from agents.som.perception.config import PerceptionConfig
from agents.som.perception.descriptor import esf_descriptor
from agents.som.perception.regions import occluded_view, sector_polygon
from agents.som.perception.rewards import part_rewards
from agents.som.perception.segmentation import Segmentation, label_rows, segment
from agents.som.problem import Node, Problem, Robot
from envs.threads import available_cores, chunk_bounds, run_chunks

__all__ = ["Part", "Perception", "perceive", "part_view"]


@dataclass(frozen=True)
class Part:
    """One object part: its ``object`` index, voxel-centroid ``points`` (K, 3), ``centroid``
    (3,), viewing angles ``view`` = (lo, hi) radians (counter-clockwise from lo), viewpoint
    ``polygon`` (V, 2), ``descriptor`` (D,), unrounded ``raw_reward`` and integer ``reward``."""

    object: int
    points: NDArray[np.float64]
    centroid: NDArray[np.float64]
    view: tuple[float, float]
    polygon: NDArray[np.float64]
    descriptor: NDArray[np.float64]
    raw_reward: float
    reward: float


@dataclass(frozen=True)
class Perception:
    """The perceived scene: segmentation, parts in node order, and wall time (s) per stage."""

    config: PerceptionConfig
    segmentation: Segmentation
    parts: tuple[Part, ...]
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def n_objects(self) -> int:
        return self.segmentation.n_objects

    @property
    def total_reward(self) -> float:
        return float(sum(p.reward for p in self.parts))

    def nodes(self) -> tuple[Node, ...]:
        """One SOM node per part: its viewpoint region and rounded reward."""
        return tuple(Node(p.polygon, p.reward) for p in self.parts)

    def problem(
        self, robots: tuple[Robot, ...] | list[Robot], bounds: tuple[float, float, float, float]
    ) -> Problem:
        """The SOM problem of observing every part with ``robots`` in the world ``bounds``."""
        return Problem(tuple(robots), self.nodes(), bounds)


def _pick(n: int, cap: int, rng: np.random.Generator) -> NDArray[np.int64] | slice:
    """Rows of a seeded subsample of at most ``cap`` of ``n`` items (all of them: a slice)."""
    return slice(None) if n <= cap else rng.choice(n, cap, replace=False)


def _occluded_view(
    part: NDArray, points: NDArray, rows: NDArray, config: PerceptionConfig, seed: int
) -> tuple[float, float] | None:
    """:func:`occluded_view` of seeded subsamples of ``part`` (K, 3) and of the object's other
    points ``points[rows]``, drawn from ``points`` rather than from a copy of them."""
    rng = np.random.default_rng(seed)
    sub = part[_pick(len(part), config.max_part_points, rng)]
    others = points[rows[_pick(len(rows), config.max_other_points, rng)]]
    return occluded_view(sub, others, config.vertical_limit, config.occluded_fraction)


def _region(
    view: tuple[float, float] | None,
    outward: NDArray[np.float64],
    centroid: NDArray[np.float64],
    config: PerceptionConfig,
) -> tuple[tuple[float, float], NDArray[np.float64]]:
    if view is not None:
        lo, hi = view
    else:
        centre = float(np.arctan2(outward[1], outward[0]))
        lo, hi = centre - np.pi / 3, centre + np.pi / 3
    return (lo, hi), sector_polygon(centroid[:2], lo, hi, config.range_min, config.range_max)


def part_view(
    part: NDArray[np.float64],
    others: NDArray[np.float64],
    outward: NDArray[np.float64],
    config: PerceptionConfig,
    seed: int,
) -> tuple[tuple[float, float], NDArray[np.float64]]:
    """Viewing angles (lo, hi) and region polygon (V, 2) of a part (K, 3) given the object's
    other points (M, 3). ``outward`` (2,) is the direction used when no occlusion vector is left
    (the whole circle is free): the range is then centred on it (the object centroid to the part
    centroid, so the robot looks at the part from outside)."""
    view = _occluded_view(part, others, np.arange(len(others)), config, seed)
    return _region(view, outward, part.mean(axis=0), config)


@functools.cache
def _thread_pools() -> ThreadpoolController:
    """The process's BLAS and OpenMP pools, found once: ``threadpool_limits`` searches every
    loaded library again on each call (3 ms, 2 % of a perception)."""
    return ThreadpoolController()


def perceive(points: NDArray[np.float64], config: PerceptionConfig | None = None) -> Perception:
    """Segment a world cloud (N, 3) and build every part's region, descriptor and reward.

    Warns (``RuntimeWarning``) when no object is found. BLAS runs single-threaded inside:
    its matrices here are small, and on a busy machine multi-threaded OpenBLAS was measured
    10-100x slower on them (a 90 x 320 SVD: 3 ms on one thread, 70-370 ms on two).
    """
    with _thread_pools().limit(limits=1, user_api="blas"):
        return _perceive(np.asarray(points, dtype=np.float64), config or PerceptionConfig())


def _perceive(points: NDArray[np.float64], cfg: PerceptionConfig) -> Perception:
    t0 = time.perf_counter()
    seg = segment(points, cfg)
    t1 = time.perf_counter()
    if seg.n_parts == 0:
        warnings.warn("perception found no objects in the cloud", RuntimeWarning, stacklevel=3)
    part_pts = [seg.points[rows] for rows in label_rows(seg.part_of, seg.n_parts)]
    centroids = [pts.mean(axis=0) for pts in part_pts]
    in_object = label_rows(seg.object_of, seg.n_objects)
    obj_pts = [seg.points[i] for i in in_object]
    obj_part = [seg.part_of[i] for i in in_object]
    obj_centre = [pts.mean(axis=0)[:2] for pts in obj_pts]
    views: list = [None] * seg.n_parts
    descriptors = np.zeros((seg.n_parts, 10 * cfg.esf_bins))

    def work(first: int, step: int) -> None:
        # Interleaved, not contiguous: part costs follow object size, and one object's parts
        # are adjacent, so contiguous chunks leave one thread with the big objects.
        for p in range(first, seg.n_parts, step):
            obj, pts = int(seg.part_object[p]), part_pts[p]
            rows = np.flatnonzero(obj_part[obj] != p)
            view = _occluded_view(pts, obj_pts[obj], rows, cfg, cfg.seed + p)
            views[p] = _region(view, centroids[p][:2] - obj_centre[obj], centroids[p], cfg)
            # A part of 1-2 voxels still gets a descriptor (of its repeated points).
            descriptors[p] = esf_descriptor(
                pts if len(pts) >= 3 else np.resize(pts, (3, 3)),
                cfg.esf_samples,
                cfg.esf_bins,
                cfg.esf_max_distance,
                cfg.esf_voxel,
                cfg.seed,
            )

    threads = len(chunk_bounds(seg.n_parts, available_cores(), 1))
    run_chunks(work, [(t, threads) for t in range(threads)])
    t2 = time.perf_counter()
    raw, rounded = part_rewards(
        descriptors, seg.part_object, cfg.reward_per_object, cfg.reward_temperature
    )
    parts = tuple(
        Part(
            int(seg.part_object[p]),
            part_pts[p],
            centroids[p],
            views[p][0],
            views[p][1],
            descriptors[p],
            float(raw[p]),
            float(rounded[p]),
        )
        for p in range(seg.n_parts)
    )
    t3 = time.perf_counter()
    timings = {"segment_s": t1 - t0, "parts_s": t2 - t1, "rewards_s": t3 - t2, "total_s": t3 - t0}
    return Perception(cfg, seg, parts, timings)
