"""Ground removal, voxel downsampling, Euclidean clustering and k-means parts ([S] §6.1).

Input clouds are world-frame points (N, 3) in metres with z up. The ground is the dominant
near-horizontal plane (RANSAC); objects are the connected components of the non-ground voxel
centroids under a distance threshold (region growing on a k-d tree); each object is
over-segmented into parts by k-means on its voxel centroids, so that dense near-sensor returns do
not pull the parts towards the robot's path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from agents.som.perception.cloud_kernels import (
    lloyd,
    radius_components,
    seed_distances,
    voxel_groups,
    voxel_keys,
    weighted_picks,
)
from agents.som.perception.config import PerceptionConfig
from envs.threads import available_cores, chunk_bounds, run_chunks

__all__ = [
    "Segmentation",
    "euclidean_clusters",
    "fit_ground_plane",
    "kmeans",
    "segment",
    "voxel_downsample",
]


def fit_ground_plane(
    points: NDArray[np.float64], threshold: float, iterations: int, sample: int, seed: int
) -> NDArray[np.float64]:
    """RANSAC plane (a, b, c, d) with unit normal, c > 0, a x + b y + c z + d = 0: the
    near-horizontal (normal within 30° of z) hypothesis with the most inliers within
    ``threshold`` among ``sample`` random points, refined by least squares on its inliers."""
    if len(points) < 3:
        raise ValueError(f"ground fitting needs at least 3 points, got {len(points)}")
    rng = np.random.default_rng(seed)
    # Drawn with replacement: a permutation of a million-point cloud costs more than the fit.
    sub = points[rng.integers(len(points), size=min(sample, len(points)))]
    tri = sub[rng.integers(len(sub), size=(iterations, 3))]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(normal, axis=1)
    ok = norm > 1e-12
    normal[ok] /= norm[ok, None]
    normal *= np.where(normal[:, 2:] < 0, -1.0, 1.0)
    ok &= normal[:, 2] > np.cos(np.radians(30))
    if not ok.any():
        raise ValueError("RANSAC found no near-horizontal ground plane")
    d = -np.einsum("ij,ij->i", normal, tri[:, 0])
    distance = sub @ normal[ok].T  # (sample, hypotheses); in place: the same numbers
    distance += d[ok]
    counts = np.count_nonzero(np.abs(distance, out=distance) < threshold, axis=0)
    best = np.flatnonzero(ok)[int(np.argmax(counts))]
    inliers = sub[np.abs(sub @ normal[best] + d[best]) < threshold]
    centre = inliers.mean(axis=0)
    n = np.linalg.svd(inliers - centre, full_matrices=False)[2][-1]
    n = n if n[2] > 0 else -n
    return np.array([*n, -float(n @ centre)])


def voxel_downsample(
    points: NDArray[np.float64], voxel: float
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Centroids (M, 3) of the occupied voxels of side ``voxel``, the raw-point count of each
    (M,) and each raw point's voxel index (N,); voxels in the order of their flat key (x
    slowest), each centroid summed in point order."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    keys = voxel_keys(points, voxel)
    # numpy's sort (vectorised) is the fastest here; ties need no order, equal keys are one voxel.
    return voxel_groups(points, keys, np.argsort(keys))


def euclidean_clusters(points: NDArray[np.float64], tolerance: float) -> NDArray[np.int64]:
    """Connected components of ``points`` (M, 3) joined when at most ``tolerance`` apart (region
    growing over a grid of cells of that size): component index per point (M,), numbered from
    0 in order of first appearance. The same components as the pairs of a k-d tree's
    ``query_pairs`` give, found without the (E, 2) pair array (half the time)."""
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    return radius_components(points, float(tolerance))


def kmeans(
    points: NDArray[np.float64], k: int, seed: int, iterations: int = 100
) -> NDArray[np.int64]:
    """Seeded k-means (greedy k-means++ start, Lloyd iterations to convergence): the cluster
    of each point (M,). With at most ``k`` points each point is its own cluster."""
    n = len(points)
    if n <= k:
        return np.arange(n, dtype=np.int64)
    points = np.ascontiguousarray(points, dtype=np.float64)
    rng = np.random.default_rng(seed)
    c = np.empty((k, 3))
    c[0] = points[rng.integers(n)]
    d2 = np.sum((points - c[0]) ** 2, axis=1)
    tries = 2 + int(np.log(k))  # greedy k-means++: the best of a few D^2-weighted draws
    for j in range(1, k):
        total = d2.sum()
        if total > 0:  # rng.choice(n, size=tries, p=d2 / total): the same draws and picks
            picks = weighted_picks(d2, total, rng.random(tries))
        else:
            picks = rng.integers(n, size=1)
        options = seed_distances(points, picks, d2)
        best = int(np.argmin(options.sum(axis=1)))
        c[j], d2 = points[picks[best]], options[best]
    return lloyd(points, c, iterations)


def label_rows(labels: NDArray[np.int64], n: int) -> list[NDArray[np.int64]]:
    """``[np.flatnonzero(labels == i) for i in range(n)]`` from one stable sort rather than n
    passes over ``labels`` (M,)."""
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(n + 1))
    return [order[bounds[i] : bounds[i + 1]] for i in range(n)]


@dataclass(frozen=True)
class Segmentation:
    """Segmented cloud.

    ``plane``: ground plane (a, b, c, d) (:func:`fit_ground_plane`); ``is_ground`` (N,) per raw
    point; ``points`` (M, 3) voxel centroids of the non-ground points with raw ``counts`` (M,);
    ``object_of`` (M,) object index or -1 (a dropped small cluster); ``part_of`` (M,) global part
    index or -1; ``part_object`` (P,) the object of each part; ``raw_object`` (N,) each raw
    point's object (-1 for ground and dropped points).
    """

    plane: NDArray[np.float64]
    is_ground: NDArray[np.bool_]
    points: NDArray[np.float64]
    counts: NDArray[np.int64]
    object_of: NDArray[np.int64]
    part_of: NDArray[np.int64]
    part_object: NDArray[np.int64]
    raw_object: NDArray[np.int64]

    @property
    def n_objects(self) -> int:
        return int(self.object_of.max()) + 1 if len(self.object_of) else 0

    @property
    def n_parts(self) -> int:
        return len(self.part_object)


def segment(points: NDArray[np.float64], config: PerceptionConfig) -> Segmentation:
    """Ground removal, downsampling, clustering and part split of a world cloud (N, 3)."""
    cfg = config
    plane = fit_ground_plane(
        points, cfg.ground_threshold, cfg.ransac_iterations, cfg.ransac_sample, cfg.seed
    )
    distance = points @ plane[:3]
    distance += plane[3]  # in place: one (N,) temporary fewer, the same sums
    is_ground = distance < cfg.ground_threshold
    rest = np.flatnonzero(~is_ground)
    raw_object = np.full(len(points), -1, dtype=np.int64)
    if len(rest) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Segmentation(
            plane, is_ground, np.zeros((0, 3)), empty, empty, empty, empty, raw_object
        )
    centroids, counts, inverse = voxel_downsample(points[rest], cfg.voxel)
    # Cluster a coarser copy (voxels of a quarter of the tolerance), which bounds the number of
    # neighbour pairs; the grouping moves by at most one coarse voxel diagonal (0.43 tolerance
    # at most, in practice far less since centroids sit on the surface).
    coarse, _, coarse_of = voxel_downsample(centroids, cfg.cluster_tolerance / 4)
    cluster = euclidean_clusters(coarse, cfg.cluster_tolerance)[coarse_of]
    sizes = np.bincount(cluster, weights=counts)
    keep = np.flatnonzero(sizes >= cfg.min_object_points)
    remap = np.full(len(sizes), -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    object_of = remap[cluster]
    part_of = np.full(len(centroids), -1, dtype=np.int64)
    members = label_rows(object_of, len(keep))
    labels: list = [None] * len(keep)

    def split(first: int, step: int) -> None:  # objects are independent (seeded each)
        for obj in range(first, len(keep), step):
            labels[obj] = kmeans(centroids[members[obj]], cfg.n_parts, seed=cfg.seed + obj)

    threads = len(chunk_bounds(len(keep), available_cores(), 2))
    run_chunks(split, [(t, threads) for t in range(threads)])
    part_object = []
    for obj in range(len(keep)):
        part_of[members[obj]] = len(part_object) + labels[obj]
        part_object += [obj] * (int(labels[obj].max()) + 1)
    raw_object[rest] = object_of[inverse]
    return Segmentation(
        plane,
        is_ground,
        centroids,
        counts,
        object_of,
        part_of,
        np.array(part_object, dtype=np.int64),
        raw_object,
    )
