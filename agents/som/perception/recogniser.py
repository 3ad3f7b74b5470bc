"""A simplified Bayesian object recogniser ([S] §6.1.1, after Patten et al. 2016) to validate
the reward model: the total recognition entropy of what a path observes.

A database holds, for every object of a scene, the descriptor of the object as the lidar sees it
from ``n_views`` viewpoints around it. An observation's likelihood over the objects is
exp(-d_j), d_j the smallest Mahalanobis distance from the observed descriptor to object j's
database views, normalised; observations of one object fuse by Bayes' rule from a uniform prior.
The objective is the classification entropy (nats) summed over all objects; an object a path
never observes keeps the prior's entropy ln J.

Observations along a path are held-out scans: the database is built from one set of lidar scans
and a path "observes" the object from another set taken at slightly moved viewpoints with fresh
noise. A path observes, for every path point within the sensing range of an object, the
database viewpoint of that object closest in bearing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.special import logsumexp
from tqdm import tqdm

from agents.som.perception.descriptor import esf_descriptor
from agents.som.perception.rewards import MahalanobisMetric
from envs.lidar import LidarConfig, SpinningLidar
from envs.outdoor.scene import OutdoorScene

__all__ = ["RecognitionDatabase", "Recogniser", "build_database", "path_samples"]


@dataclass(frozen=True)
class RecognitionDatabase:
    """``centres`` (J, 2) and ``radii`` (J,) of the objects (m); viewpoint bearings (V,)
    (radians, seen from the object); ``train`` and ``test`` descriptors (J, V, D): the database
    and the held-out observations from the same viewpoints."""

    centres: NDArray[np.float64]
    radii: NDArray[np.float64]
    bearings: NDArray[np.float64]
    train: NDArray[np.float64]
    test: NDArray[np.float64]

    @property
    def n_objects(self) -> int:
        return len(self.centres)


def _object_descriptor(cloud_points: NDArray, samples: int, seed: int) -> NDArray:
    pts = np.resize(cloud_points, (max(3, len(cloud_points)), 3))
    return esf_descriptor(pts, samples=samples, bins=32, max_distance=5.0, voxel=0.1, seed=seed)


def build_database(
    scene: OutdoorScene,
    n_views: int = 8,
    standoff: float = 2.0,
    jitter: float = 0.3,
    lidar: LidarConfig | None = None,
    samples: int = 4000,
    seed: int = 0,
    progress: bool = False,
) -> RecognitionDatabase:
    """Scan every object from ``n_views`` bearings at ``standoff`` m beyond its footprint
    (database), and again from positions moved by up to ``jitter`` m with other noise (held-out
    observations). Points are the object's own lidar returns (its ground-truth label): the
    recogniser is scored on classification, not segmentation."""
    lidar = lidar or LidarConfig(beams=16)
    mesh, labels = scene.mesh()
    sensor = SpinningLidar(mesh, labels, lidar)
    rng = np.random.default_rng(seed)
    bearings = 2 * np.pi * np.arange(n_views) / n_views
    centres = np.array([o.position for o in scene.objects])
    radii = np.array([o.radius for o in scene.objects])
    sets = np.zeros((2, len(centres), n_views, 10 * 32))
    jobs = [(j, v, s) for j in range(len(centres)) for v in range(n_views) for s in range(2)]
    for j, v, s in tqdm(jobs, desc="database scans", disable=not progress):
        dist = radii[j] + standoff
        pos = centres[j] + dist * np.array([np.cos(bearings[v]), np.sin(bearings[v])])
        if s == 1:
            pos = pos + rng.uniform(-jitter, jitter, size=2)
        cloud = sensor.scan(pos, seed=int(rng.integers(2**31)))
        own = cloud.points[cloud.labels == j]
        if len(own) < 3:  # hidden behind another object: no observation of its own shape
            own = np.tile(centres[j].tolist() + [0.5], (3, 1))
        sets[s, j, v] = _object_descriptor(own, samples, seed)
    return RecognitionDatabase(centres, radii, bearings, sets[0], sets[1])


class Recogniser:
    """Naive-Bayes recogniser over a :class:`RecognitionDatabase` (see the module docstring)."""

    def __init__(self, database: RecognitionDatabase) -> None:
        self.db = database
        j, v, d = database.train.shape
        self.metric = MahalanobisMetric(database.train.reshape(j * v, d))

    def log_likelihood(self, descriptors: NDArray[np.float64]) -> NDArray[np.float64]:
        """Normalised log-likelihoods (n, J) of descriptors (n, D) over the objects."""
        j, v, d = self.db.train.shape
        dist = self.metric.pairwise(descriptors, self.db.train.reshape(j * v, d))
        closest = dist.reshape(len(descriptors), j, v).min(axis=2)
        return -closest - logsumexp(-closest, axis=1, keepdims=True)

    def entropy(self, observed: list[set[int]]) -> float:
        """Total entropy (nats) over all objects when object j was observed from the held-out
        viewpoints ``observed[j]`` (each viewpoint once; none: the uniform prior)."""
        j = self.db.n_objects
        total = 0.0
        for obj, views in enumerate(observed):
            if not views:
                total += np.log(j)
                continue
            log_post = self.log_likelihood(self.db.test[obj, sorted(views)]).sum(axis=0)
            log_post -= logsumexp(log_post)
            post = np.exp(log_post)
            total += float(-(post * log_post).sum())
        return total

    def observed_views(
        self, points: NDArray[np.float64], range_min: float = 1.0, range_max: float = 4.0
    ) -> list[set[int]]:
        """Per object, the viewpoints closest in bearing to each path point (n, 2) lying between
        ``range_min`` and ``range_max`` m of the object's footprint."""
        db = self.db
        out: list[set[int]] = []
        for c, r in zip(db.centres, db.radii, strict=True):
            off = points - c
            dist = np.hypot(off[:, 0], off[:, 1]) - r
            near = (dist >= range_min) & (dist <= range_max)
            bearing = np.arctan2(off[near, 1], off[near, 0])
            gap = np.abs(np.angle(np.exp(1j * (bearing[:, None] - db.bearings[None]))))
            out.append({int(v) for v in np.argmin(gap, axis=1)} if near.any() else set())
        return out


def path_samples(path: NDArray[np.float64], closed: bool, step: float = 0.25) -> NDArray:
    """Points (n, 2) every ``step`` m along a path (M, 2) (closing it when ``closed``)."""
    pts = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if closed and len(pts) > 1:
        pts = np.vstack([pts, pts[:1]])
    if len(pts) < 2:
        return pts
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / step)))
        t = np.arange(1, n + 1)[:, None] / n
        out.append(a + t * (b - a))
    return np.vstack(out)
