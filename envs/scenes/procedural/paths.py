"""Robot motion for procedural scenes: the shipped crawl gait carried along a planar path.

:class:`PathWalk` turns the straight-line :class:`~envs.scenes.motion.CrawlGait` into a walk along
waypoints: the legs keep the gait's joint motion, while the base follows the polyline at
``speed``, turning in place at each waypoint (``turn_rate``) so a long robot needs no wide
corners. The base height follows the terrain conservatively: the posture's standing height above
the highest support under the robot's footprint, raised further where needed so the height
changes no faster than ``climb_rate`` (the lowest such curve, so the feet never sink into a
step; they may float above lower ground, as a kinematic gait does). The base stays level (yaw
only).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.assets.warec_like import POSTURES
from envs.scenes.geometry import Primitive
from envs.scenes.motion import JOINT_NAMES, CrawlGait
from envs.scenes.trajectory import Trajectory

SAMPLE_TIME = 0.05  # s between keyframes
# Half extents (x forward, y left; m) of each posture's footprint, from its collision mesh.
FOOTPRINT = {"stand": (1.1, 0.52), "crawl": (0.82, 0.7)}
SWING_MARGIN = 0.15  # m the swinging feet reach beyond the posture's footprint
FOOTPRINT_STEP = 0.05  # m between the footprint's height samples
HEIGHT_CELL = 0.025  # m cells of the rasterised support height
HeightField = Callable[[NDArray[np.float64]], NDArray[np.float64]]


def support_height(primitives: Sequence[Primitive], cell: float = HEIGHT_CELL) -> HeightField:
    """Height field (M, 2) → (M,) of the highest top face of upright solids (zero roll and
    pitch) over each (x, y) point (m; 0 where none), rasterised once on ``cell`` m cells. A cell
    takes the top of every solid that overlaps any part of it, so a point is never lower than
    the solid under it (the field errs upwards, by up to one cell's reach at a solid's edge)."""
    solids = [p for p in primitives if p.rpy[0] == 0.0 and p.rpy[1] == 0.0]
    if not solids:
        return lambda points: np.zeros(len(points))
    reach = np.array(
        [np.hypot(*p.dimensions[:2]) / 2 if p.kind == "box" else p.dimensions[0] for p in solids]
    )
    centres = np.array([p.position[:2] for p in solids])
    low = (centres - reach[:, None]).min(axis=0) - cell
    shape = np.ceil(((centres + reach[:, None]).max(axis=0) + cell - low) / cell).astype(int)
    heights = np.zeros(shape)
    grow = cell / np.sqrt(2.0)  # a cell's half diagonal: any overlap with the cell counts
    for p, r, centre in zip(solids, reach, centres, strict=True):
        lo = np.floor((centre - r - low) / cell).astype(int)
        hi = np.ceil((centre + r - low) / cell).astype(int)
        ix, iy = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
        offset = low + cell * (np.stack([ix, iy], axis=-1) + 0.5) - centre
        c, s = np.cos(p.rpy[2]), np.sin(p.rpy[2])
        local = offset @ np.array([[c, -s], [s, c]])
        if p.kind == "box":
            inside = np.all(np.abs(local) <= 0.5 * np.asarray(p.dimensions[:2]) + grow, axis=-1)
            top = p.position[2] + 0.5 * p.dimensions[2]
        else:
            inside = np.hypot(local[..., 0], local[..., 1]) <= p.dimensions[0] + grow
            top = p.position[2] + 0.5 * p.dimensions[1]
        block = heights[lo[0] : hi[0], lo[1] : hi[1]]
        block[inside] = np.maximum(block[inside], top)

    def height(points: NDArray[np.float64]) -> NDArray[np.float64]:
        index = np.floor((points - low) / cell).astype(int)
        valid = np.all((index >= 0) & (index < shape), axis=1)
        out = np.zeros(len(points))
        out[valid] = heights[index[valid, 0], index[valid, 1]]
        return out

    return height


def lipschitz_envelope(
    values: NDArray[np.float64], step: float, rate: float
) -> NDArray[np.float64]:
    """The lowest curve ≥ ``values`` (N,) sampled every ``step`` s whose slope stays within
    ``rate`` (units/s): ``max_j values[j] − rate·|t_i − t_j|``."""
    t = np.arange(len(values)) * step
    return np.max(values[None, :] - rate * np.abs(t[:, None] - t[None, :]), axis=1)


@dataclass(frozen=True)
class PathWalk:
    """Crawl gait along a polyline (see module docstring).

    Attributes:
        waypoints: (N, 2) base (x, y) waypoints, metres; the walk starts at the first, heading
            to the second.
        posture: named posture of the gait (``"stand"`` or ``"crawl"``).
        speed: base speed along the path, m/s.
        turn_rate: yaw rate of a turn in place, rad/s.
        hold: seconds the robot stands still at the end (legs back in the posture).
        terrain: support height field for the base height; None keeps it on flat ground.
        climb_rate: fastest change of base height, m/s.
    """

    waypoints: tuple[tuple[float, float], ...]
    posture: str = "stand"
    speed: float = 0.25
    turn_rate: float = 0.6
    hold: float = 0.0
    terrain: HeightField | None = None
    climb_rate: float = 0.25

    def _schedule(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Phase end times (P,), base (x, y, yaw) at each phase boundary (P + 1, 3)."""
        points = np.asarray(self.waypoints, dtype=np.float64)
        headings = np.unwrap(np.arctan2(*np.diff(points, axis=0).T[::-1]))
        states = [(points[0, 0], points[0, 1], headings[0])]
        durations = []
        for i, heading in enumerate(headings):
            turn = abs(heading - states[-1][2])
            if turn > 1e-9:
                durations.append(turn / self.turn_rate)
                states.append((points[i, 0], points[i, 1], heading))
            durations.append(np.linalg.norm(points[i + 1] - points[i]) / self.speed)
            states.append((points[i + 1, 0], points[i + 1, 1], heading))
        return np.cumsum(durations), np.array(states), np.asarray(durations)

    def trajectory(self) -> Trajectory:
        ends, states, _ = self._schedule()
        moving = float(ends[-1])
        times = np.arange(0.0, moving + 1e-9, SAMPLE_TIME)
        gait = CrawlGait(posture=self.posture, speed=self.speed, duration=moving).trajectory(
            SAMPLE_TIME
        )
        starts = np.concatenate([[0.0], ends])
        poses = np.column_stack([np.interp(times, starts, states[:, i]) for i in range(3)])
        z = self._base_heights(poses)
        joints = [gait.at(float(t)).joint_angles for t in times]
        if self.hold > 0:
            # Back to the posture half a second after stopping, then still.
            stand = np.array([POSTURES[self.posture].joint_angles[n] for n in JOINT_NAMES])
            for extra in (0.5, max(0.5, self.hold)):
                times = np.append(times, moving + extra)
                poses = np.vstack([poses, poses[-1]])
                z = np.append(z, z[-1])
                joints.append(stand)
        yaws = poses[:, 2]
        quaternions = np.column_stack(
            [np.zeros(len(yaws)), np.zeros(len(yaws)), np.sin(yaws / 2), np.cos(yaws / 2)]
        )
        positions = np.column_stack([poses[:, :2], z])
        return Trajectory.from_arrays(JOINT_NAMES, times, positions, quaternions, joints)

    def _base_heights(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """(T,) base heights for base poses (T, 3) of (x, y, yaw)."""
        standing = POSTURES[self.posture].base_height
        if self.terrain is None:
            return np.full(len(poses), standing)
        fx, fy = (half + SWING_MARGIN for half in FOOTPRINT[self.posture])
        # Samples closer than the smallest solid (8 cm), so none slips between them.
        nx, ny = (
            int(np.ceil(2 * fx / FOOTPRINT_STEP)) + 1,
            int(np.ceil(2 * fy / FOOTPRINT_STEP)) + 1,
        )
        gx, gy = np.meshgrid(np.linspace(-fx, fx, nx), np.linspace(-fy, fy, ny))
        footprint = np.column_stack([gx.ravel(), gy.ravel()])
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        world_x = footprint[:, 0] * c[:, None] - footprint[:, 1] * s[:, None] + poses[:, :1]
        world_y = footprint[:, 0] * s[:, None] + footprint[:, 1] * c[:, None] + poses[:, 1:2]
        points = np.column_stack([world_x.ravel(), world_y.ravel()])
        raw = self.terrain(points).reshape(len(poses), -1).max(axis=1)
        return standing + lipschitz_envelope(raw, SAMPLE_TIME, self.climb_rate)
