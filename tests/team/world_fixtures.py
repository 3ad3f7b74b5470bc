"""A tiny team world for fast tests: one generated scene of 3 objects in a 16 x 16 m world, a
coarse survey lidar and a cheap deterministic region model."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from envs.outdoor import generate_scene
from envs.team import PRIMARY, Region, ScenePlacement, TeamConfig


class BoxRegions:
    """One 2 x 2 m square region beside every occupied 3 m cell of object points (z > 0.2);
    reward 1 + (cell index mod 3). A stand-in for the point-cloud pipeline."""

    def regions(self, points: NDArray[np.float64]) -> tuple[Region, ...]:
        obj = points[points[:, 2] > 0.2]
        if len(obj) == 0:
            return ()
        cells, counts = np.unique(
            np.floor(obj[:, :2] / 3.0).astype(int), axis=0, return_counts=True
        )
        out = []
        for (cx, cy), n in zip(cells, counts, strict=True):
            if n < 20:
                continue
            x0, y0 = 3.0 * cx - 2.0, 3.0 * cy
            square = np.array([[x0, y0], [x0 + 2, y0], [x0 + 2, y0 + 2], [x0, y0 + 2]], float)
            out.append(Region(square, 1.0 + (cx * 7 + cy) % 3, PRIMARY))
        return tuple(out)


def tiny_config(tmp_dir, **overrides) -> TeamConfig:
    scene = generate_scene(3, seed=4, size=12.0, margin=2.0, name="tiny")
    path = scene.save(tmp_dir / "tiny.json")
    kw = dict(
        layout=(ScenePlacement(str(path), (2.0, 2.0)),),
        width=16.0,
        height=16.0,
        starts=((1.0, 1.0), (1.0, 8.0), (1.0, 15.0)),
        budget=8.0,
        long_range=6.0,
        close_range=2.0,
        density="high",
        perception_interval=3,
        max_regions=64,
        map_cell=2.0,
        survey_beams=4,
        survey_azimuth_step=2.0,
        ground_spacing=1.0,
        region_model="test_boxes",
    )
    kw.update(overrides)
    return TeamConfig(**kw)
