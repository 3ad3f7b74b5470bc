"""Robot trajectories of scenes: base pose and joint-angle keyframes in time.

In a scene file::

    "trajectory": {
      "cyclic": true,                      # wrap time around the last keyframe (a motion cycle)
      "posture": "stand",                  # optional: angles of the joints not in joint_names
      "joint_names": ["FL_hip_roll", ...], # order of each keyframe's joint_angles
      "keyframes": [
        {"time": 0.0, "base_position": [x, y, z], "base_quaternion": [qx, qy, qz, qw],
         "joint_angles": [...]},
        ...
      ]
    }

Times in seconds (strictly increasing, the first 0), positions in metres (world frame), angles in
radians; the base quaternion (x, y, z, w order, unit norm) turns the base frame into the world
frame. ``posture`` (a posture name of the shipped robot or a joint → angle map) holds the joints
that ``joint_names`` does not list; without ``joint_names`` the keyframes need no
``joint_angles`` (a base path with the legs in a fixed posture). A keyframe may give the legacy
``"base_yaw"`` (radians about world z) instead of ``base_quaternion``, never both. Positions and
joint angles are interpolated linearly, base orientations by slerp along the shorter arc (so a
legacy yaw turning by more than π between two keyframes turns the short way). After the last
keyframe a non-cyclic trajectory holds its final pose.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from envs.json_files import check_keys, require_object
from envs.scenes.validation import (
    UNIT_NORM_TOLERANCE,
    base_orientation,
    number,
    posture_angles,
    vector,
)

KEYFRAME_KEYS = ("time", "base_position", "base_quaternion", "base_yaw", "joint_angles")
TRAJECTORY_KEYS = ("cyclic", "posture", "joint_names", "keyframes")


def slerp(q0: NDArray[np.float64], q1: NDArray[np.float64], w: float) -> NDArray[np.float64]:
    """(4,) unit quaternion a fraction ``w`` in [0, 1] of the shorter arc from ``q0`` to ``q1``."""
    dot = float(np.dot(q0, q1))
    if dot < 0.0:  # q and −q are the same rotation; take the nearer one
        q1, dot = -q1, -dot
    if dot > 1.0 - 1e-12:  # (nearly) the same rotation: the arc is too short for sin(θ)
        q = (1.0 - w) * q0 + w * q1
        return q / np.linalg.norm(q)
    theta = np.arccos(dot)
    return (np.sin((1.0 - w) * theta) * q0 + np.sin(w * theta) * q1) / np.sin(theta)


@dataclass(frozen=True)
class Configuration:
    """Whole-body configuration at one instant (world frame; metres, radians).

    Attributes:
        base_position: (3,) base origin in the world frame, metres.
        base_quaternion: (4,) unit (x, y, z, w) rotation of the base frame into the world frame.
        joint_angles: (J,) joint angles, radians, in the trajectory's ``joint_names`` order.
    """

    base_position: NDArray[np.float64]
    base_quaternion: NDArray[np.float64]
    joint_angles: NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    """Keyframed whole-body trajectory (validated on construction).

    Attributes:
        joint_names: (J,) names of the joint-angle columns.
        times: (N,) keyframe times in seconds, strictly increasing from 0.
        base_positions: (N, 3) base positions, metres (world frame).
        base_quaternions: (N, 4) unit (x, y, z, w) base orientations.
        joint_angles: (N, J) joint angles, radians.
        cyclic: whether time wraps around ``times[-1]``.
    """

    joint_names: tuple[str, ...]
    times: NDArray[np.float64]
    base_positions: NDArray[np.float64]
    base_quaternions: NDArray[np.float64]
    joint_angles: NDArray[np.float64]
    cyclic: bool

    def __post_init__(self) -> None:
        n = len(self.times)
        if n < 1 or self.times[0] != 0.0 or np.any(np.diff(self.times) <= 0):
            raise ValueError("trajectory.keyframes: times must start at 0 and strictly increase")
        if len(set(self.joint_names)) != len(self.joint_names):
            # Applying a keyframe maps names to angles, so a repeated name would silently keep
            # only its last column.
            repeated = sorted({j for j in self.joint_names if self.joint_names.count(j) > 1})
            raise ValueError(f"trajectory.joint_names must be distinct, repeated: {repeated}")
        if self.cyclic and n < 2:
            raise ValueError("trajectory.cyclic needs at least two keyframes")
        shapes = {
            "base_position": (self.base_positions, (n, 3)),
            "base_quaternion": (self.base_quaternions, (n, 4)),
            "joint_angles": (self.joint_angles, (n, len(self.joint_names))),
        }
        for name, (values, want) in shapes.items():
            if values.shape != want:
                raise ValueError(
                    f"trajectory.keyframes[*].{name}: shape {values.shape}, expected {want}"
                )
            if not np.all(np.isfinite(values)):
                raise ValueError(f"trajectory.keyframes[*].{name} must be finite")
        norms = np.linalg.norm(self.base_quaternions, axis=1)
        bad = np.flatnonzero(np.abs(norms - 1.0) > UNIT_NORM_TOLERANCE)
        if len(bad):
            raise ValueError(
                f"trajectory.keyframes[{bad[0]}].base_quaternion must be a unit quaternion, "
                f"got norm {norms[bad[0]]:.9g}"
            )

    @classmethod
    def from_arrays(
        cls,
        joint_names: Sequence[str],
        times: ArrayLike,
        base_positions: ArrayLike,
        base_quaternions: ArrayLike,
        joint_angles: ArrayLike,
        cyclic: bool = False,
    ) -> Trajectory:
        """Trajectory from (N,) times, (N, 3) positions, (N, 4) unit quaternions (x, y, z, w)
        and (N, J) joint angles; quaternions are renormalised after the unit-norm check."""
        quaternions = np.array(base_quaternions, dtype=np.float64)
        if quaternions.ndim == 2 and quaternions.shape[1] == 4:
            # Renormalise the (nearly) unit ones; __post_init__ rejects the others.
            norms = np.linalg.norm(quaternions, axis=1)
            unit = np.abs(norms - 1.0) <= UNIT_NORM_TOLERANCE
            quaternions[unit] /= norms[unit, None]
        return cls(
            tuple(joint_names),
            np.array(times, dtype=np.float64),
            np.array(base_positions, dtype=np.float64),
            quaternions,
            np.array(joint_angles, dtype=np.float64),
            bool(cyclic),
        )

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def at(self, time: float) -> Configuration:
        """Configuration at ``time`` seconds."""
        if not np.isfinite(time) or time < 0:
            raise ValueError(f"time must be a finite number of seconds >= 0, got {time}")
        if self.cyclic:
            time = time % self.duration
        if time >= self.duration:
            i, w = len(self.times) - 1, 0.0
        else:
            i = int(np.searchsorted(self.times, time, side="right")) - 1
            w = (time - self.times[i]) / (self.times[i + 1] - self.times[i])
        j = min(i + 1, len(self.times) - 1)

        def lerp(values: NDArray[np.float64]) -> NDArray[np.float64]:
            return (1.0 - w) * values[i] + w * values[j]

        return Configuration(
            lerp(self.base_positions),
            slerp(self.base_quaternions[i], self.base_quaternions[j], w),
            lerp(self.joint_angles),
        )

    @classmethod
    def from_dict(cls, entry: Any, where: str = "trajectory") -> Trajectory:
        """Validated trajectory of a scene file; errors name ``where`` and the field."""
        entry = require_object(entry, where)
        check_keys(entry, TRAJECTORY_KEYS, where, required=("keyframes",))
        names = entry.get("joint_names", [])
        if not isinstance(names, list) or not all(isinstance(n, str) and n for n in names):
            raise ValueError(f"{where}.joint_names must be a list of joint names")
        held = posture_angles(entry.get("posture", {}), f"{where}.posture")
        held = {joint: angle for joint, angle in held.items() if joint not in names}
        keyframes = entry["keyframes"]
        if not isinstance(keyframes, list) or not keyframes:
            raise ValueError(f"{where}.keyframes must be a non-empty list")
        cyclic = entry.get("cyclic", False)
        if not isinstance(cyclic, bool):
            raise ValueError(f"{where}.cyclic must be true or false, got {cyclic!r}")
        times, positions, quaternions, angles = [], [], [], []
        for i, frame in enumerate(keyframes):
            at = f"{where}.keyframes[{i}]"
            frame = require_object(frame, at)
            check_keys(frame, KEYFRAME_KEYS, at, required=("time", "base_position"))
            times.append(number(frame, "time", at, "seconds"))
            positions.append(vector(frame, "base_position", at, 3))
            quaternions.append(base_orientation(frame, at))
            moved = vector(frame, "joint_angles", at, len(names), default=() if not names else None)
            angles.append([*moved, *held.values()])
        return cls.from_arrays([*names, *held], times, positions, quaternions, angles, cyclic)

    def to_dict(self) -> dict[str, Any]:
        """The scene-file entry of this trajectory (loads back to the same trajectory, to the
        6 digits of positions, times and angles and 9 of quaternions that it keeps)."""
        return {
            "cyclic": self.cyclic,
            "joint_names": list(self.joint_names),
            "keyframes": [
                {
                    "time": round(float(t), 6),
                    "base_position": [round(float(v), 6) for v in p],
                    "base_quaternion": [round(float(v), 9) for v in q],
                    "joint_angles": [round(float(a), 6) for a in angles],
                }
                for t, p, q, angles in zip(
                    self.times,
                    self.base_positions,
                    self.base_quaternions,
                    self.joint_angles,
                    strict=True,
                )
            ],
        }


def trajectory_from_samples(
    joint_names: Sequence[str],
    times: Sequence[float],
    configurations: Sequence[Configuration],
    cyclic: bool,
) -> Trajectory:
    """Trajectory from sampled configurations (what the motion generators produce)."""
    return Trajectory.from_arrays(
        joint_names,
        times,
        [c.base_position for c in configurations],
        [c.base_quaternion for c in configurations],
        [c.joint_angles for c in configurations],
        cyclic,
    )
