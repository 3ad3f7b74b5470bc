"""Does any robot link intersect the static scene at sampled times of its trajectory?

The robot's collision meshes (:meth:`envs.robot.Robot.link_meshes`) are sampled once, in each
link's frame, at a fixed surface spacing; at every checked time the samples are posed with the
robot and tested against the exact signed distance of every box and cylinder
(:class:`~envs.scenes.geometry.Primitive`). A sample deeper than ``tolerance`` inside a solid is
a collision: feet stand *on* the ground (depth 0), so the tolerance only absorbs rounding. A
solid thinner than the sample spacing could slip between samples, and a small solid lying wholly
inside a link touches no link surface; the second case is caught by also testing each solid's
centre against every link's bounding box (a conservative test: it may reject a scene that only
comes near a link).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from envs.robot import Robot
from envs.scenes.geometry import Primitive
from envs.scenes.trajectory import Trajectory

SAMPLE_SPACING = 0.025  # m between robot surface samples
TOLERANCE = 0.005  # m of allowed penetration (contact and rounding)


@dataclass(frozen=True)
class Collision:
    """The first collision found: when, which link, which solid, how deep (s, m)."""

    time: float
    link: str
    primitive: int
    label: str
    depth: float


def signed_distances(
    primitives: Sequence[Primitive], points: NDArray[np.float64]
) -> NDArray[np.float64]:
    """(S, N) signed distance (m; negative inside) from world points (N, 3) to each solid."""
    if not primitives:
        return np.empty((0, len(points)))
    rotations = Rotation.from_euler("xyz", [p.rpy for p in primitives]).as_matrix()
    centres = np.array([p.position for p in primitives])
    local = np.einsum("sji,snj->sni", rotations, points[None] - centres[:, None])
    half = np.zeros((len(primitives), 3))
    cylinder = np.array([p.kind == "cylinder" for p in primitives])
    for i, p in enumerate(primitives):
        half[i] = (
            0.5 * np.asarray(p.dimensions)
            if p.kind == "box"
            else (p.dimensions[0], 0.0, 0.5 * p.dimensions[1])
        )
    excess = np.abs(local) - half[:, None]
    if cylinder.any():
        radial = np.hypot(local[cylinder, :, 0], local[cylinder, :, 1]) - half[cylinder, None, 0]
        excess[cylinder, :, 0] = radial
        excess[cylinder, :, 1] = -np.inf  # a cylinder has one radial and one axial excess
    outside = np.linalg.norm(np.maximum(excess, 0.0), axis=2)
    return outside + np.minimum(excess.max(axis=2), 0.0)


def world_bounds(primitive: Primitive) -> NDArray[np.float64]:
    """(2, 3) axis-aligned world bounds of a solid (of its box, for a cylinder: conservative)."""
    if primitive.kind == "box":
        half = 0.5 * np.asarray(primitive.dimensions)
    else:
        radius, height = primitive.dimensions
        half = np.array([radius, radius, 0.5 * height])
    rotation = Rotation.from_euler("xyz", primitive.rpy).as_matrix()
    extent = np.abs(rotation) @ half
    return np.stack(
        [np.asarray(primitive.position) - extent, np.asarray(primitive.position) + extent]
    )


@cache
def shared_checker() -> CollisionChecker:
    """One checker on the shipped robot per process (loading the robot costs ~0.1 s)."""
    return CollisionChecker(Robot())


class CollisionChecker:
    """Robot-versus-scene collision test along a trajectory (see module docstring).

    Args:
        robot: the robot whose links are tested (its configuration is changed by the checks).
        spacing: surface sample spacing on the links, metres.
        tolerance: allowed penetration depth, metres.
    """

    def __init__(
        self, robot: Robot, spacing: float = SAMPLE_SPACING, tolerance: float = TOLERANCE
    ) -> None:
        self.robot = robot
        self.tolerance = tolerance
        names, points, boxes = [], [], []
        for name, mesh in robot.link_meshes().items():
            if mesh.is_empty:
                continue
            count = max(8, int(np.ceil(mesh.area / spacing**2)))
            samples, _ = trimesh.sample.sample_surface(mesh, count, seed=0)
            points.append(np.vstack([mesh.vertices, samples]))
            names.append(name)
            boxes.append(np.stack(mesh.bounds))
        self._names = names
        self._link_points = points  # per link (P_l, 3), link frame
        self._boxes = np.stack(boxes)  # (L, 2, 3) link-frame bounds

    def _joint_order(self, trajectory: Trajectory) -> NDArray[np.int64]:
        """Columns of ``trajectory``'s joint angles in the robot's joint order (every robot
        joint must be in the trajectory), so a pose is set from an array, not a name map."""
        columns = {name: i for i, name in enumerate(trajectory.joint_names)}
        missing = [j for j in self.robot.joint_names if j not in columns]
        if missing:
            raise ValueError(f"trajectory.joint_names lacks the robot's joints {missing}")
        return np.array([columns[j] for j in self.robot.joint_names])

    def swept_vertices(self, trajectory: Trajectory, times: Sequence[float]) -> NDArray[np.float64]:
        """(T, V, 3) world positions of the robot's collision-mesh vertices at ``times`` (s)."""
        frames = []
        order = self._joint_order(trajectory)
        for t in times:
            c = trajectory.at(float(t))
            self.robot.set_configuration(c.base_position, c.base_quaternion, c.joint_angles[order])
            frames.append(self.robot.collision_vertices())
        return np.stack(frames)

    def first_collision(
        self, primitives: Sequence[Primitive], trajectory: Trajectory, times: Sequence[float]
    ) -> Collision | None:
        """The first collision at any of ``times`` (s), or None if the robot stays clear."""
        bounds = np.array([world_bounds(p) for p in primitives])  # (S, 2, 3)
        centres = np.array([p.position for p in primitives])
        order = self._joint_order(trajectory)
        for t in times:
            c = trajectory.at(float(t))
            self.robot.set_configuration(c.base_position, c.base_quaternion, c.joint_angles[order])
            found = self._collision_now(primitives, bounds, centres, float(t))
            if found is not None:
                return found
        return None

    def _collision_now(
        self,
        primitives: Sequence[Primitive],
        bounds: NDArray[np.float64],
        centres: NDArray[np.float64],
        time: float,
    ) -> Collision | None:
        poses = self.robot.link_poses()
        positions = np.stack([poses[n][0] for n in self._names])
        rotations = np.stack([poses[n][1] for n in self._names])
        boxes = self._boxes
        # Solid centres inside a link's box (in the link frame): a solid wholly inside a link.
        in_links = np.einsum("lji,lsj->lsi", rotations, centres[None] - positions[:, None])
        inside = np.all((in_links >= boxes[:, None, 0]) & (in_links <= boxes[:, None, 1]), axis=2)
        if inside.any():
            link, i = (int(v) for v in np.argwhere(inside)[0])
            return Collision(time, self._names[link], i, primitives[i].label, float("nan"))
        # Broad phase: world boxes of the links (L, 3) against those of the solids (S, 2, 3).
        middle = np.einsum("lij,lj->li", rotations, boxes.mean(axis=1)) + positions
        extent = np.einsum("lij,lj->li", np.abs(rotations), 0.5 * (boxes[:, 1] - boxes[:, 0]))
        margin = self.tolerance
        near = np.all(
            (bounds[None, :, 1] >= (middle - extent - margin)[:, None])
            & (bounds[None, :, 0] <= (middle + extent + margin)[:, None]),
            axis=2,
        )  # (L, S)
        solids, links = np.flatnonzero(near.any(axis=0)), np.flatnonzero(near.any(axis=1))
        if not len(solids):
            return None
        # Every sample of a link near some solid against every solid near some link: one
        # vectorised pass (a penetration found outside the broad phase's pairs is still one).
        points = np.vstack([self._link_points[k] @ rotations[k].T + positions[k] for k in links])
        distance = signed_distances([primitives[i] for i in solids], points)  # (S', P')
        s, p = np.unravel_index(int(np.argmin(distance)), distance.shape)
        if -distance[s, p] > margin:
            sizes = np.cumsum([len(self._link_points[k]) for k in links])
            link = self._names[links[int(np.searchsorted(sizes, p, side="right"))]]
            i = int(solids[s])
            return Collision(time, link, i, primitives[i].label, float(-distance[s, p]))
        return None
