"""Robot-neutral scene motion: a scene's ``motion`` field, resolved for any described robot.

Instead of a keyframe ``trajectory``, a scene file may give::

    "motion": {"gait": "crawl", "waypoints": [[0, 0], [2, 0], [2, 1.5]], "speed": 0.2}

resolved when the scene is loaded, for the robot it is loaded for, by the gait generator of
:mod:`envs.motion` walking over the scene's own geometry (ground height by ray casts from
``ground_ceiling``, default 1 m above the geometry: set it below overhangs the robot walks
under). Keys (all but ``gait`` optional; unknown keys are errors naming their path):

- ``gait``: ``"crawl"`` or ``"trot"`` (walk ``waypoints``, world [x, y] m, at least two), or
  ``"stand"`` (stand still at ``position`` [x, y] facing ``heading`` rad; one keyframe);
- ``speed`` (m/s), ``step_length``, ``stance_height``, ``swing_height`` (m), ``duty``,
  ``sample_time`` (s): see :class:`envs.motion.gait.GaitSpec`;
- ``turn_window`` (m): path length over which the heading turns through a corner;
- ``posture``: the description's posture the stance derives from (``stand`` where it has one);
- ``ground_ceiling`` (m, world z): where the ground rays start.

The robot stands on the scene's ground on its feet whatever its URDF base frame (a y-up robot
too): the base pose is the canonical body pose turned into the base frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from envs.json_files import check_keys, is_number, require_object
from envs.motion.gait import GAITS, GaitSpec, Motion, generate
from envs.motion.keyframes import build_keyframes
from envs.motion.model import MotionModel
from envs.motion.path import Path
from envs.motion.terrain import MeshTerrain, Terrain
from envs.robot import Robot
from envs.robots.description import RobotDescription
from envs.scenes.geometry import Primitive, scene_mesh
from envs.scenes.trajectory import Trajectory
from envs.scenes.validation import number, vector

GAIT_KEYS = tuple(f.name for f in fields(GaitSpec) if f.name != "gait")
MOTION_KEYS = (
    "gait",
    "waypoints",
    "position",
    "heading",
    *GAIT_KEYS,
    "turn_window",
    "posture",
    "ground_ceiling",
)
STAND_KEYS = ("gait", "position", "heading", "stance_height", "posture", "ground_ceiling")


@dataclass(frozen=True)
class UndescribedRobot:
    """A robot known only by its URDF: a scene's ``motion`` cannot be generated for it."""

    name: str
    urdf: Any


def robot_description(robot: Robot) -> RobotDescription | UndescribedRobot:
    """The description a loaded robot came from, for resolving scene motion; an
    :class:`UndescribedRobot` for a bare URDF (a scene with ``motion`` then says it needs a
    description)."""
    if robot.description is not None:
        return robot.description
    return UndescribedRobot(robot.name, robot.urdf_path)


@dataclass(frozen=True)
class SceneMotion:
    """A scene's validated ``motion`` field (see the module docstring)."""

    gait: str
    waypoints: tuple[tuple[float, float], ...] = ()
    position: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    spec: GaitSpec | None = None
    stance_height: float | None = None
    turn_window: float = 0.25
    posture: str | None = None
    ground_ceiling: float | None = None

    @classmethod
    def from_dict(cls, entry: Any, where: str = "scene.motion") -> SceneMotion:
        entry = require_object(entry, where)
        check_keys(entry, MOTION_KEYS, where, required=("gait",))
        gait = entry["gait"]
        if gait not in ("stand", *GAITS):
            raise ValueError(f"{where}.gait must be one of {['stand', *GAITS]}, got {gait!r}")
        common: dict[str, Any] = {}
        posture = entry.get("posture")
        if posture is not None and not (isinstance(posture, str) and posture):
            raise ValueError(f"{where}.posture must be a posture name, got {posture!r}")
        common["posture"] = posture
        if "ground_ceiling" in entry:
            common["ground_ceiling"] = number(entry, "ground_ceiling", where, "metres")
        if gait == "stand":
            check_keys(entry, STAND_KEYS, f"{where} (gait 'stand')")
            height = entry.get("stance_height")
            if height is not None and not (is_number(height) and height > 0):
                raise ValueError(f"{where}.stance_height must be > 0 m, got {height!r}")
            return cls(
                gait,
                position=tuple(vector(entry, "position", where, 2, default=(0.0, 0.0))),
                heading=number(entry, "heading", where, "radians") if "heading" in entry else 0.0,
                stance_height=height,
                **common,
            )
        for key in ("position", "heading"):
            if key in entry:
                raise ValueError(f"{where}.{key}: only for gait 'stand' (a walk has waypoints)")
        points = entry.get("waypoints")
        ok = isinstance(points, list) and len(points) >= 2
        if not ok or not all(
            isinstance(p, list) and len(p) == 2 and all(is_number(v) for v in p) for p in points
        ):
            raise ValueError(f"{where}.waypoints must be a list of at least two [x, y] (m)")
        spec = GaitSpec.from_dict(
            {"gait": gait} | {k: entry[k] for k in GAIT_KEYS if k in entry}, where
        )
        turn = entry.get("turn_window", 0.25)
        if not (is_number(turn) and turn > 0):
            raise ValueError(f"{where}.turn_window must be > 0 m, got {turn!r}")
        try:
            Path(np.array(points, dtype=np.float64), float(turn))
        except ValueError as exc:
            raise ValueError(f"{where}.{exc}") from None
        return cls(
            gait,
            waypoints=tuple((float(x), float(y)) for x, y in points),
            spec=spec,
            turn_window=float(turn),
            **common,
        )

    def terrain(self, primitives: Sequence[Primitive]) -> Terrain:
        """Ground of the scene geometry, seen from :attr:`ground_ceiling`."""
        mesh, _ = scene_mesh(primitives)
        return MeshTerrain(mesh, self.ground_ceiling)

    def trajectory(self, description: Any, primitives: Sequence[Primitive]) -> Trajectory:
        """The motion for the robot of ``description`` over ``primitives``' ground."""
        if isinstance(description, UndescribedRobot):
            raise ValueError(
                f"the robot {description.urdf} has no robot description, which a scene's "
                "motion needs (limbs, postures): draft one with python -m envs.robots describe"
            )
        model = MotionModel(description, posture=self.posture)
        try:
            terrain = self.terrain(primitives)
            if self.gait == "stand":
                return stand_trajectory(
                    model, terrain, self.position, self.heading, self.stance_height
                )
            path = Path(np.array(self.waypoints), self.turn_window)
            return motion_trajectory(generate(model, path, terrain, self.spec))
        finally:
            model.close()


def motion_trajectory(motion: Motion, cyclic: bool = False) -> Trajectory:
    """A generated :class:`~envs.motion.gait.Motion` as a scene trajectory."""
    return Trajectory.from_arrays(
        motion.joint_names,
        motion.times,
        motion.base_positions,
        motion.base_quaternions,
        motion.joint_angles,
        cyclic,
    )


def stand_trajectory(
    model: MotionModel,
    terrain: Terrain,
    position: Sequence[float],
    heading: float,
    stance_height: float | None = None,
) -> Trajectory:
    """One keyframe: the robot standing level on its nominal footholds around ``position``
    (2,), facing ``heading`` (rad), its base ``stance_height`` (the model's default if None)
    above the mean ground height under its feet."""
    xy = np.asarray(position, dtype=np.float64)
    yaw = Rotation.from_euler("z", heading).as_matrix()
    feet = {}
    for limb, offset in model.footholds.items():
        point = xy + yaw[:2, :2] @ offset
        feet[limb] = np.array([*point, float(terrain.height(point[None])[0])])
    height = model.stance_height if stance_height is None else stance_height
    base = np.array([*xy, np.mean([f[2] for f in feet.values()]) + height])
    angles = model.pose(base, yaw, feet).joint_angles
    return Trajectory.from_arrays(
        model.robot.joint_names, [0.0], [base], [model.base_quaternion(yaw)], [angles]
    )


def leg_wave(
    model: MotionModel,
    limb: str,
    height: float,
    period: float = 1.5,
    base_xy: Sequence[float] = (0.0, 0.0),
    stance_height: float | None = None,
    samples: int = 30,
) -> Trajectory:
    """Cyclic wave of one limb while the body keeps still ([P] ladder scenario): its foot rises
    ``height`` m above its foothold and moves forward by half that, and back, every ``period``
    s (cosine profile), on flat ground z = 0. ``IKError`` if the wave is out of reach."""
    if limb not in model.limbs:
        raise ValueError(f"unknown limb {limb!r}; limbs: {list(model.limbs)}")
    h = model.stance_height if stance_height is None else stance_height
    base = np.array([*base_xy, h])
    feet = {k: np.array([*(np.asarray(base_xy) + v), 0.0]) for k, v in model.footholds.items()}
    times = np.linspace(0.0, period, samples + 1)
    angles, seed = [], None
    for t in times:
        lift = 0.5 * (1.0 - math.cos(2.0 * math.pi * t / period))
        raised = feet | {limb: feet[limb] + lift * np.array([0.5 * height, 0.0, height])}
        seed = model.pose(base, np.eye(3), raised, seed).joint_angles
        angles.append(seed)
    quaternion = model.base_quaternion(np.eye(3))
    return Trajectory.from_arrays(
        model.robot.joint_names,
        times,
        np.tile(base, (len(times), 1)),
        np.tile(quaternion, (len(times), 1)),
        angles,
        cyclic=True,
    )


def keyframe_trajectory(
    joint_names: Sequence[str], keyframes: Sequence[Any], cyclic: bool = False
) -> Trajectory:
    """A scene trajectory from keyframes naming their joints (see :mod:`envs.motion.keyframes`:
    a keyframe that leaves out a joint is an error naming it, not a silent zero)."""
    frames = build_keyframes(joint_names, keyframes)
    return Trajectory.from_arrays(
        frames.joint_names,
        frames.times,
        frames.base_positions,
        frames.base_quaternions,
        frames.joint_angles,
        cyclic,
    )
