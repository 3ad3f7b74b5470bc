"""Building blocks of the procedural scene families: difficulty-scaled draws and solids.

Every family draws its parameters with :func:`draw`: a value between the family's "easy" and
"hard" ends at the requested difficulty, jittered by the scene's random generator, so the same
difficulty still gives varied scenes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.scenes.geometry import Primitive
from envs.scenes.trajectory import Trajectory

JITTER = 0.25  # share of the easy–hard span a draw may move either way
GROUND_THICKNESS = 0.1  # m
WALL_CELL = 0.2  # m: cells of the occupancy sketch walls are raised from


@dataclass(frozen=True)
class Draft:
    """What a family generates before the checks: solids, motion, object label, parameters."""

    primitives: tuple[Primitive, ...]
    trajectory: Trajectory
    object_of_interest: str
    parameters: dict[str, float]


def draw(rng: np.random.Generator, difficulty: float, easy: float, hard: float) -> float:
    """A value at ``difficulty`` ∈ [0, 1] between ``easy`` and ``hard``, jittered by ±JITTER of
    their span and kept within [min, max] of the two."""
    centre = easy + difficulty * (hard - easy)
    value = centre + rng.uniform(-JITTER, JITTER) * (hard - easy)
    return float(np.clip(value, min(easy, hard), max(easy, hard)))


def draw_count(rng: np.random.Generator, difficulty: float, easy: int, hard: int) -> int:
    """An integer :func:`draw` (rounded)."""
    return int(round(draw(rng, difficulty, easy, hard)))


def box(size: Sequence[float], position: Sequence[float], label: str, yaw: float = 0.0):
    """An upright box (m, rad)."""
    return Primitive(
        "box",
        tuple(float(s) for s in size),
        tuple(float(p) for p in position),
        (0.0, 0.0, float(yaw)),
        label,
    )


def ground(low: Sequence[float], high: Sequence[float]) -> Primitive:
    """Ground slab whose top is z = 0 over the (x, y) rectangle ``low`` – ``high`` (m)."""
    size = (high[0] - low[0], high[1] - low[1], GROUND_THICKNESS)
    centre = (0.5 * (low[0] + high[0]), 0.5 * (low[1] + high[1]), -0.5 * GROUND_THICKNESS)
    return box(size, centre, "ground")


def distance_to_path(points: NDArray[np.float64], path: NDArray[np.float64]) -> NDArray[np.float64]:
    """(M,) distance (m) from (x, y) points (M, 2) to the polyline ``path`` (N, 2)."""
    best = np.full(len(points), np.inf)
    for a, b in zip(path[:-1], path[1:], strict=True):
        ab = b - a
        s = np.clip((points - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - (a + s[:, None] * ab), axis=1))
    return best


def walls_around(free: NDArray[np.bool_], origin: Sequence[float], height: float, label: str):
    """Wall boxes (height m, from z = 0) on every cell of a sketch grid that is not free but
    touches a free cell (8-neighbourhood); ``free`` (nx, ny) has cells of WALL_CELL m from
    the world (x, y) ``origin`` of cell (0, 0)'s corner. Runs along x are merged into one box."""
    padded = np.pad(free, 1)
    near = np.zeros_like(padded)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            near |= np.roll(np.roll(padded, dx, axis=0), dy, axis=1)
    wall = (near & ~padded)[1:-1, 1:-1]
    walls = []
    for j in range(wall.shape[1]):
        column = np.concatenate([[False], wall[:, j], [False]]).astype(np.int8)
        starts = np.flatnonzero(np.diff(column) == 1)
        stops = np.flatnonzero(np.diff(column) == -1)
        for i0, i1 in zip(starts, stops, strict=True):
            x = origin[0] + WALL_CELL * 0.5 * (i0 + i1)
            y = origin[1] + WALL_CELL * (j + 0.5)
            walls.append(box((WALL_CELL * (i1 - i0), WALL_CELL, height), (x, y, height / 2), label))
    return walls


def free_sketch(
    path: NDArray[np.float64], half_width: float, margin: float
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """Sketch grid (cells WALL_CELL m) whose free cells lie within ``half_width`` of the polyline
    ``path`` (N, 2), with ``margin`` m of cells around; and the world (x, y) of its corner."""
    low = path.min(axis=0) - half_width - margin
    high = path.max(axis=0) + half_width + margin
    shape = np.ceil((high - low) / WALL_CELL).astype(int)
    ix, iy = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    centres = low + WALL_CELL * (np.column_stack([ix.ravel(), iy.ravel()]) + 0.5)
    free = (distance_to_path(centres, path) <= half_width).reshape(shape)
    return free, low
