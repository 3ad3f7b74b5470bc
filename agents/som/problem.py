"""Problem model of the budgeted multi-robot active perception problem ([S] §3).

All coordinates are planar world coordinates in metres (or any consistent length unit); speeds are
length per second and budgets are travel times in seconds, so a path's cost is its length divided by
the robot's speed.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import shapely
from shapely.geometry import Polygon

#: A point observes a region within this distance (world units) in a 1000-unit world; see
#: ``Problem.observe_tol``. The tolerance absorbs round-off of points projected onto a boundary.
OBSERVE_TOL = 1e-9


class PathMode(StrEnum):
    """Start/end condition of a robot's path."""

    CLOSED = "closed"  # free closed loop: the robot returns to wherever it starts
    OPEN = "open"  # free open path: start and end chosen by the planner
    FIXED_START = "fixed_start"  # open path from a given start, free end
    FIXED_START_END = "fixed_start_end"  # open path from a given start to a given end

    @property
    def closed(self) -> bool:
        return self is PathMode.CLOSED

    @property
    def n_fixed(self) -> int:
        """Number of fixed waypoints (0, 1 or 2) this mode pins to the path ends."""
        return {"closed": 0, "open": 0, "fixed_start": 1, "fixed_start_end": 2}[self.value]


def _point(value: object, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite (x, y) pair, got {value!r}")
    return arr


@dataclass(frozen=True)
class Robot:
    """One robot: travel speed (length/s), budget (s), start/end condition and fixed waypoints.

    ``start`` is required for ``fixed_start`` and ``fixed_start_end``; ``end`` only for
    ``fixed_start_end``; both must be ``None`` otherwise.
    """

    speed: float = 1.0
    budget: float = 800.0
    mode: PathMode = PathMode.CLOSED
    start: tuple[float, float] | None = None
    end: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "mode", PathMode(self.mode))
        except ValueError:
            allowed = ", ".join(m.value for m in PathMode)
            raise ValueError(f"Robot.mode must be one of {allowed}; got {self.mode!r}") from None
        if not (math.isfinite(self.speed) and self.speed > 0):
            raise ValueError(f"Robot.speed must be a finite number > 0, got {self.speed!r}")
        if not (math.isfinite(self.budget) and self.budget > 0):
            raise ValueError(f"Robot.budget must be a finite number > 0, got {self.budget!r}")
        needs_start = self.mode in (PathMode.FIXED_START, PathMode.FIXED_START_END)
        needs_end = self.mode is PathMode.FIXED_START_END
        for name, needed in (("start", needs_start), ("end", needs_end)):
            value = getattr(self, name)
            if needed and value is None:
                raise ValueError(f"Robot.{name} is required for mode {self.mode.value!r}")
            if not needed and value is not None:
                raise ValueError(f"Robot.{name} must be None for mode {self.mode.value!r}")
            if value is not None:
                object.__setattr__(self, name, tuple(float(v) for v in _point(value, name)))
        if needs_end:
            gap = math.dist(self.start, self.end) / self.speed  # type: ignore[arg-type]
            if gap > self.budget:
                raise ValueError(
                    f"Robot.budget {self.budget} is below the straight-line travel time {gap:.6g} "
                    "from start to end; the problem has no feasible path"
                )

    def fixed_points(self) -> np.ndarray:
        """Fixed waypoints as a (F, 2) array, F = mode.n_fixed, in path order."""
        pts = [p for p in (self.start, self.end) if p is not None]
        return np.asarray(pts, dtype=float).reshape(-1, 2)


@dataclass(frozen=True)
class Node:
    """A node to observe: a viewpoint region and a reward >= 0.

    ``polygon`` is either a simple polygon (V, 2), V >= 3, or a single point, given as (1, 2) or
    (2,) and stored as (1, 2): a point region is observed only by a waypoint on it (or, with
    ``Credit.PATH``, by a path through it). Vertices are world coordinates. A polygon vertex
    exactly equal to the one before it (cyclically, so an explicitly closed ring's repeated first
    vertex too) is dropped, so the stored ring has no zero-length edges; at least 3 distinct
    vertices must remain. A zero reward (a depot or waypoint kept in the data) is allowed: such a
    node adds nothing to a plan's reward and the planners never steer towards it.
    """

    polygon: np.ndarray
    reward: float = 1.0

    def __post_init__(self) -> None:
        verts = np.asarray(self.polygon, dtype=float)
        if verts.shape == (2,):
            verts = verts.reshape(1, 2)
        is_point = verts.shape == (1, 2)
        if not is_point and (verts.ndim != 2 or verts.shape[1] != 2 or verts.shape[0] < 3):
            raise ValueError(
                "Node.polygon must be a point (1, 2) or a (V, 2) vertex array with V >= 3, got "
                f"shape {verts.shape}"
            )
        if not np.all(np.isfinite(verts)):
            raise ValueError("Node.polygon vertices must be finite")
        if not is_point:
            verts = _simple_ring(verts)
        if not (math.isfinite(self.reward) and self.reward >= 0):
            raise ValueError(f"Node.reward must be a finite number >= 0, got {self.reward!r}")
        verts = np.ascontiguousarray(verts)
        verts.setflags(write=False)
        object.__setattr__(self, "polygon", verts)
        object.__setattr__(self, "reward", float(self.reward))

    @classmethod
    def point(cls, x: float, y: float, reward: float = 1.0) -> Node:
        """A point region at (x, y)."""
        return cls(np.array([[x, y]], dtype=float), reward)

    @property
    def is_point(self) -> bool:
        return self.polygon.shape[0] == 1

    def interior_point(self) -> np.ndarray:
        """A point inside the region: the point itself for a point region, else the area centroid
        when it is inside, else shapely's representative point (for non-convex regions whose
        centroid falls outside)."""
        if self.is_point:
            return self.polygon[0].copy()
        poly = Polygon(self.polygon)
        c = poly.centroid
        if not poly.contains(c):
            c = poly.representative_point()
        return np.array([c.x, c.y])


def _simple_ring(verts: np.ndarray) -> np.ndarray:
    """Drop repeated consecutive vertices and check the ring is a simple polygon of area > 0."""
    # Zero-length edges have no normal, and the kernels divide by edge lengths (the inward
    # nudge), so repeated vertices are removed here. Comparing each vertex with its successor
    # keeps the first of a run, so a closed ring keeps its original first vertex.
    distinct = np.any(verts != np.roll(verts, -1, axis=0), axis=1)
    verts = verts[distinct]
    if verts.shape[0] < 3:
        raise ValueError(
            f"Node.polygon needs at least 3 distinct vertices, got {verts.shape[0]} after "
            "dropping repeated consecutive ones (give a point region as a single vertex)"
        )
    if not shapely.LinearRing(verts).is_simple:
        raise ValueError("Node.polygon must be a simple polygon (its edges self-intersect)")
    if Polygon(verts).area <= 0:
        raise ValueError("Node.polygon has zero area")
    return verts


class Credit(StrEnum):
    """Which part of a path observes a region."""

    WAYPOINTS = "waypoints"  # a waypoint inside the region ([S])
    PATH = "path"  # any point of the path: a segment passing through a region collects it too


#: Margin added on each side of the data's bounding box when bounds are inferred, as a fraction
#: of its larger side.
BOUNDS_MARGIN = 0.05


@dataclass(frozen=True)
class Problem:
    """Robots, nodes, the world rectangle ``bounds = (xmin, ymin, xmax, ymax)`` and the credit rule.

    The world rectangle validates fixed waypoints and scales the extent-based defaults (the
    nudge, the initial radius, the observation tolerance); the regions may extend beyond it.
    ``bounds=None`` infers it from the data: the bounding box of every region vertex and fixed
    waypoint, grown by ``BOUNDS_MARGIN`` of its larger side on each side (by 1 unit when all the
    data is one point). ``credit`` says whether only waypoints or whole paths observe regions.
    """

    robots: tuple[Robot, ...]
    nodes: tuple[Node, ...]
    bounds: tuple[float, float, float, float] | None = None
    credit: Credit = Credit.WAYPOINTS

    def __post_init__(self) -> None:
        object.__setattr__(self, "robots", tuple(self.robots))
        object.__setattr__(self, "nodes", tuple(self.nodes))
        if not self.robots:
            raise ValueError("Problem.robots must contain at least one Robot")
        if not self.nodes:
            raise ValueError("Problem.nodes must contain at least one Node")
        for i, r in enumerate(self.robots):
            if not isinstance(r, Robot):
                raise TypeError(f"Problem.robots[{i}] must be a Robot, got {type(r).__name__}")
        for k, n in enumerate(self.nodes):
            if not isinstance(n, Node):
                raise TypeError(f"Problem.nodes[{k}] must be a Node, got {type(n).__name__}")
        try:
            object.__setattr__(self, "credit", Credit(self.credit))
        except ValueError:
            allowed = ", ".join(c.value for c in Credit)
            raise ValueError(
                f"Problem.credit must be one of {allowed}; got {self.credit!r}"
            ) from None
        if self.bounds is None:
            object.__setattr__(self, "bounds", self._inferred_bounds())
        try:
            xmin, ymin, xmax, ymax = (float(v) for v in self.bounds)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise ValueError(
                f"Problem.bounds must be 4 numbers (xmin, ymin, xmax, ymax), got {self.bounds!r}"
            ) from None
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(
                f"Problem.bounds must be (xmin, ymin, xmax, ymax) with max > min, got "
                f"{self.bounds!r}"
            )
        object.__setattr__(self, "bounds", (xmin, ymin, xmax, ymax))
        for i, r in enumerate(self.robots):
            for name in ("start", "end"):
                p = getattr(r, name)
                if p is not None and not (xmin <= p[0] <= xmax and ymin <= p[1] <= ymax):
                    raise ValueError(
                        f"Problem.robots[{i}].{name} {p} lies outside the world bounds "
                        f"{self.bounds}"
                    )
        if not np.any(self.rewards > 0):
            warnings.warn("every node reward is 0: every plan has reward 0", stacklevel=2)

    def _inferred_bounds(self) -> tuple[float, float, float, float]:
        pts = np.vstack([n.polygon for n in self.nodes] + [r.fixed_points() for r in self.robots])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        span = float(np.max(hi - lo))
        margin = BOUNDS_MARGIN * span if span > 0 else 1.0
        return (lo[0] - margin, lo[1] - margin, hi[0] + margin, hi[1] + margin)

    @property
    def n_robots(self) -> int:
        return len(self.robots)

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def rewards(self) -> np.ndarray:
        """Node rewards, shape (N,)."""
        return np.array([n.reward for n in self.nodes])

    @property
    def total_reward(self) -> float:
        """Sum of all node rewards (the reward of observing everything)."""
        return float(sum(n.reward for n in self.nodes))

    @property
    def polygons(self) -> list[np.ndarray]:
        return [n.polygon for n in self.nodes]

    @property
    def extent(self) -> float:
        """Largest side of the world rectangle."""
        b = self.bounds
        assert b is not None  # set in __post_init__
        return max(b[2] - b[0], b[3] - b[1])

    @property
    def observe_tol(self) -> float:
        """Distance (world units) within which a point observes a region: 1e-9 of a 1000-unit
        world, scaled with the extent so that scaled problems behave alike."""
        return OBSERVE_TOL * (self.extent / 1000.0)

    def with_nodes(self, nodes: tuple[Node, ...] | list[Node]) -> Problem:
        return Problem(self.robots, tuple(nodes), self.bounds, self.credit)

    def with_robots(self, robots: tuple[Robot, ...] | list[Robot]) -> Problem:
        return Problem(tuple(robots), self.nodes, self.bounds, self.credit)
