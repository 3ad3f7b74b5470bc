"""Viewpoint regions of the team world: what the perception makes of the revealed points, and
the exploration goals.

The environment does not segment point clouds itself (that model lives with the agents,
:mod:`agents.som.perception`); it asks a :class:`RegionModel`, chosen by name from a registry
that higher layers fill (``import agents.team`` registers ``"pipeline"``, [S] §6.1), or passed
as an object. The same model applied to the whole precomputed cloud gives the ground-truth
parts that the close-range sensor scores against.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "EXPLORATION",
    "PRIMARY",
    "Region",
    "RegionModel",
    "circle_polygon",
    "goal_grid",
    "make_region_model",
    "register_region_model",
]

PRIMARY = 0  # a viewpoint region of an object part
EXPLORATION = 1  # an exploration goal


@dataclass(frozen=True)
class Region:
    """A viewpoint region: simple polygon (V, 2) in world metres, reward > 0, ``kind``
    (:data:`PRIMARY` or :data:`EXPLORATION`) and a ``key`` (the goal index, or -1)."""

    polygon: NDArray[np.float64]
    reward: float
    kind: int = PRIMARY
    key: int = -1


class RegionModel(Protocol):
    """Viewpoint regions of the object parts found in a cloud (N, 3) (world frame, metres)."""

    def regions(self, points: NDArray[np.float64]) -> tuple[Region, ...]: ...


_MODELS: dict[str, Callable[[int], RegionModel]] = {}


def register_region_model(name: str, factory: Callable[[int], RegionModel]) -> None:
    """Register ``factory(seed) -> RegionModel`` under ``name`` (re-registering replaces)."""
    _MODELS[name] = factory


def make_region_model(name: str, seed: int) -> RegionModel:
    """The registered model ``name`` with ``seed``."""
    if name not in _MODELS:
        hint = " (import agents.team to register 'pipeline')" if name == "pipeline" else ""
        raise ValueError(
            f"TeamConfig.region_model: unknown region model {name!r}{hint}; registered: "
            f"{sorted(_MODELS)}"
        )
    return _MODELS[name](seed)


def circle_polygon(centre: NDArray[np.float64], radius: float, vertices: int) -> NDArray:
    """Regular polygon (V, 2) inscribed in the circle of ``radius`` about ``centre`` (2,)."""
    ang = 2 * np.pi * np.arange(vertices) / vertices
    return np.asarray(centre, dtype=np.float64)[:2] + radius * np.stack(
        [np.cos(ang), np.sin(ang)], axis=1
    )


def goal_grid(width: float, height: float, spacing: float) -> NDArray[np.float64]:
    """Centres (G, 2) of a uniform square grid of ``spacing`` m, inset by half a spacing."""
    xs = np.arange(spacing / 2, width, spacing)
    ys = np.arange(spacing / 2, height, spacing)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1)
