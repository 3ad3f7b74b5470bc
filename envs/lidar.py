"""Simulated spinning lidar (Velodyne-like) cast against a triangle mesh with Embree.

The sensor spins about its vertical axis: ``beams`` lasers at elevations evenly spread over
``[elevation_min, elevation_max]`` (degrees), fired every ``azimuth_step`` degrees over a full
turn; each return within ``[min_range, max_range]`` (m) becomes a point whose range carries zero-
mean Gaussian noise of ``range_noise`` m. Rays that hit nothing in range give no point. Each point
keeps the label of the triangle it hit (the object index of :meth:`envs.outdoor.OutdoorScene.mesh`,
-1 for the ground), so segmentation can be scored against the truth.

Rays are traced by :class:`envs.embree_mesh.EmbreeMesh` (the back end of :mod:`envs.raycast`),
split over the process's cores. A ray that starts inside a solid does not see that solid, so
scan positions must lie outside every object (:func:`envs.outdoor.survey_path` keeps clear).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray
from tqdm import tqdm

from envs.embree_mesh import EmbreeMesh
from envs.point_cloud import PointCloud
from envs.raycast import prepare_rays
from envs.threads import available_cores, chunk_bounds, run_chunks

__all__ = ["LidarConfig", "SpinningLidar"]


@dataclass(frozen=True)
class LidarConfig:
    """Spinning lidar parameters (degrees, metres). Defaults: a 32-beam Velodyne-like sensor with
    a ±15° vertical field, 0.2° azimuth steps, 0.5-100 m range, 2 cm range noise, mounted 1 m
    above the ground."""

    beams: int = 32
    elevation_min: float = -15.0
    elevation_max: float = 15.0
    azimuth_step: float = 0.2
    min_range: float = 0.5
    max_range: float = 100.0
    range_noise: float = 0.02
    height: float = 1.0

    def __post_init__(self) -> None:
        checks = [
            ("beams", 1 <= self.beams <= 128, "in 1..128"),
            (
                "elevation_min",
                -90 <= self.elevation_min < self.elevation_max,
                "in [-90, elevation_max)",
            ),
            ("elevation_max", self.elevation_max <= 90, "<= 90"),
            ("azimuth_step", 0 < self.azimuth_step <= 45, "in (0, 45]"),
            ("min_range", 0 <= self.min_range < self.max_range, "in [0, max_range)"),
            ("max_range", np.isfinite(self.max_range), "finite"),
            ("range_noise", 0 <= self.range_noise < np.inf, "finite and >= 0"),
            ("height", np.isfinite(self.height), "finite"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(
                    f"LidarConfig.{name} must be {allowed}, got {getattr(self, name)!r}"
                )

    @property
    def rays_per_scan(self) -> int:
        return self.beams * int(round(360.0 / self.azimuth_step))

    def directions(self) -> NDArray[np.float64]:
        """Unit ray directions (beams * azimuths, 3) in the sensor frame (= world axes)."""
        n_az = int(round(360.0 / self.azimuth_step))
        elev = np.radians(np.linspace(self.elevation_min, self.elevation_max, self.beams))
        az = np.radians(np.arange(n_az) * 360.0 / n_az)
        e, a = np.meshgrid(elev, az, indexing="ij")
        return np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], -1).reshape(
            -1, 3
        )


class SpinningLidar:
    """A spinning lidar over a static mesh whose faces carry integer labels (F,)."""

    MIN_RAYS_PER_THREAD = 8192

    def __init__(
        self,
        mesh: trimesh.Trimesh,
        face_labels: ArrayLike,
        config: LidarConfig | None = None,
        threads: int | None = None,
    ) -> None:
        self.config = config or LidarConfig()
        labels = np.ascontiguousarray(face_labels, dtype=np.int64)
        if labels.shape != (len(mesh.faces),):
            raise ValueError(
                f"face_labels must have shape ({len(mesh.faces)},), got {labels.shape}"
            )
        self._labels = labels
        self._mesh = EmbreeMesh(np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64))
        self._directions = self.config.directions()
        self.threads = available_cores() if threads is None else max(1, int(threads))

    def scan(self, position: ArrayLike, seed: int, scan_index: int = 0) -> PointCloud:
        """One full turn from the ground position ``(x, y)`` (the sensor at ``config.height``)
        or a 3-D sensor origin ``(x, y, z)``; range noise drawn from ``seed``."""
        cfg = self.config
        pos = np.asarray(position, dtype=np.float64)
        if pos.shape == (2,):
            pos = np.array([pos[0], pos[1], cfg.height])
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise ValueError(f"position must be finite (x, y) or (x, y, z), got {position!r}")
        dirs = self._directions
        origins = np.broadcast_to(pos, dirs.shape)
        distance = np.full(len(dirs), np.inf)
        label = np.full(len(dirs), -1, dtype=np.int64)

        def trace(lo: int, hi: int) -> None:
            rays = prepare_rays(origins[lo:hi], dirs[lo:hi], cfg.max_range, 1e-4)
            self._mesh.keep_closer(rays, self._labels, distance[lo:hi], label[lo:hi], 1e-4)

        run_chunks(trace, chunk_bounds(len(dirs), self.threads, self.MIN_RAYS_PER_THREAD))
        keep = np.isfinite(distance) & (distance >= cfg.min_range)
        rng = np.random.default_rng(seed)
        r = distance[keep] + rng.normal(0.0, cfg.range_noise, size=int(keep.sum()))
        points = pos + dirs[keep] * r[:, None]
        return PointCloud(points, label[keep], np.full(len(r), scan_index))

    def survey(self, positions: ArrayLike, seed: int, progress: bool = False) -> PointCloud:
        """Scans from every ground position (M, 2) along a path, fused in the world frame; scan
        i draws its noise from ``(seed, i)``. Warns (``RuntimeWarning``) when no ray hit."""
        pts = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
        if len(pts) == 0:
            raise ValueError("survey needs at least one scan position")
        scans = [
            self.scan(p, seed=np.random.SeedSequence([seed, i]).generate_state(1)[0], scan_index=i)
            for i, p in enumerate(tqdm(pts, desc="lidar", unit="scan", disable=not progress))
        ]
        cloud = PointCloud.concatenate(scans)
        if len(cloud) == 0:
            warnings.warn(
                f"lidar survey of {len(pts)} scans returned no points (nothing within "
                f"{self.config.max_range} m?)",
                RuntimeWarning,
                stacklevel=2,
            )
        return cloud
