"""Base paths on the ground plane: a polyline of world (x, y) waypoints and its heading.

The base moves along the polyline at constant speed; its heading is the direction of the chord
from ``s - w`` to ``s + w`` of arc length (``w`` = ``turn_window``), so it equals a segment's
direction away from corners and turns smoothly through each corner over ``2 w`` of path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class Path:
    """Polyline of waypoints (K, 2) in world x, y (m), K >= 2, consecutive points distinct."""

    waypoints: NDArray[np.float64]
    turn_window: float = 0.25
    _arc: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        points = np.asarray(self.waypoints, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 2:
            raise ValueError(f"waypoints must be a list of at least two [x, y], got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise ValueError("waypoints must be finite")
        lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
        if np.any(lengths < 1e-6):
            raise ValueError(f"waypoints[{int(np.argmin(lengths)) + 1}] repeats the one before")
        if not (np.isfinite(self.turn_window) and self.turn_window > 0):
            raise ValueError(f"turn_window must be > 0 m, got {self.turn_window!r}")
        object.__setattr__(self, "waypoints", points)
        object.__setattr__(self, "_arc", np.concatenate([[0.0], np.cumsum(lengths)]))

    @classmethod
    def arc(
        cls, start: ArrayLike, heading: float, length: float, turn: float, pieces: int = 16
    ) -> Path:
        """A circular arc from ``start`` (2,) at ``heading`` (rad) turning by ``turn`` (rad,
        left positive) over ``length`` (m); ``turn = 0`` is a straight line."""
        if not (length > 0 and math.isfinite(length)):
            raise ValueError(f"length must be > 0 m, got {length!r}")
        s = np.linspace(0.0, length, pieces + 1)
        if abs(turn) < 1e-9:
            steps = np.column_stack([np.cos(heading) * s, np.sin(heading) * s])
        else:
            radius = length / turn
            angle = heading + turn * s / length
            steps = radius * np.column_stack(
                [np.sin(angle) - math.sin(heading), math.cos(heading) - np.cos(angle)]
            )
        return cls(np.asarray(start, dtype=np.float64) + steps)

    @property
    def length(self) -> float:
        return float(self._arc[-1])

    def point(self, s: ArrayLike) -> NDArray[np.float64]:
        """World (x, y) at arc lengths ``s`` (clipped to the path): shape ``s.shape + (2,)``."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        return np.stack([np.interp(s, self._arc, self.waypoints[:, k]) for k in range(2)], axis=-1)

    def heading(self, s: float) -> float:
        """Heading (rad, from world +x, counter-clockwise) at arc length ``s``."""
        w = min(self.turn_window, 0.5 * self.length)
        ahead = self.point(min(s + w, self.length))
        behind = self.point(max(s - w, 0.0))
        if s + w > self.length:  # near the end: a chord of full width keeps the last heading
            behind = self.point(self.length - 2 * w)
        elif s - w < 0:
            ahead = self.point(2 * w)
        d = ahead - behind
        return math.atan2(d[1], d[0])
