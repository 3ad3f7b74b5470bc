"""Probabilistic roadmap with vertices sampled inside the viewpoint regions (Dec-MCTS baseline,
[S] §6.3). Obstacle-free world, so edges are straight segments between near vertices."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from agents.som.geometry import NumbaGeometry, Regions
from agents.som.problem import Problem


@dataclass(frozen=True)
class Roadmap:
    """``points`` (V, 2) world coordinates; ``neighbours[v]`` vertex ids adjacent to v with
    ``lengths[v]`` the matching edge lengths; ``coverage`` (V, N) which regions each vertex lies
    in. Vertices 0..n_starts-1 are the robots' fixed starts."""

    points: np.ndarray
    neighbours: tuple[np.ndarray, ...]
    lengths: tuple[np.ndarray, ...]
    coverage: np.ndarray
    n_starts: int


def sample_in_polygon(
    rng: np.random.Generator, polygon: np.ndarray, regions: NumbaGeometry, k: int
) -> np.ndarray:
    """A uniform random point inside region k (rejection sampling in its bounding box)."""
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    while True:
        p = rng.uniform(lo, hi, size=(16, 2))
        inside = regions.coverage(p)[:, k]
        if inside.any():
            return p[np.argmax(inside)]


def build_roadmap(problem: Problem, n_vertices: int, seed: int, k_neighbours: int = 10) -> Roadmap:
    """``n_vertices`` vertices, each in a region picked uniformly at random, plus one vertex per
    fixed start; each vertex is joined to its ``k_neighbours`` nearest (symmetrised)."""
    if n_vertices < 1:
        raise ValueError(f"n_vertices must be >= 1, got {n_vertices}")
    if k_neighbours < 1:
        raise ValueError(f"k_neighbours must be >= 1, got {k_neighbours}")
    starts = [r.start for r in problem.robots]
    if any(s is None for s in starts):
        raise ValueError("the roadmap planner needs a fixed start for every robot")
    rng = np.random.default_rng(seed)
    geo = NumbaGeometry(Regions.from_polygons(problem.polygons), problem.observe_tol)
    picks = rng.integers(problem.n_nodes, size=n_vertices)
    samples = [sample_in_polygon(rng, problem.nodes[k].polygon, geo, k) for k in picks]
    points = np.vstack([np.asarray(starts, dtype=float), np.asarray(samples)])
    kk = min(k_neighbours + 1, points.shape[0])
    _, idx = cKDTree(points).query(points, k=kk)
    idx = np.asarray(idx).reshape(points.shape[0], kk)
    adj: list[set[int]] = [set() for _ in range(points.shape[0])]
    for v, row in enumerate(idx):
        for u in row[1:]:
            adj[v].add(int(u))
            adj[int(u)].add(v)
    neighbours = tuple(np.array(sorted(a), dtype=np.int64) for a in adj)
    lengths = tuple(np.hypot(*(points[nb] - points[v]).T) for v, nb in enumerate(neighbours))
    return Roadmap(points, neighbours, lengths, geo.coverage(points), len(starts))
