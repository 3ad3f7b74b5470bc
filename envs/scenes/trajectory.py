"""Robot posture trajectories of scenes: keyframes in time, interpolated linearly.

In a scene file::

    "trajectory": {
      "cyclic": true,                      # wrap time around the last keyframe (a motion cycle)
      "joint_names": ["FL_hip_roll", ...], # order of each keyframe's joint_angles
      "keyframes": [
        {"time": 0.0, "base_position": [x, y, z], "base_yaw": 0.0, "joint_angles": [...]},
        ...
      ]
    }

Times in seconds (strictly increasing, the first 0), positions in metres (world frame), angles in
radians. After the last keyframe a non-cyclic trajectory holds its final posture.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Configuration:
    """Whole-body configuration at one instant (world frame; metres, radians)."""

    base_position: NDArray[np.float64]
    base_yaw: float
    joint_angles: NDArray[np.float64]

    @property
    def base_quaternion(self) -> NDArray[np.float64]:
        """(4,) (x, y, z, w) of a yaw about world z."""
        half = 0.5 * self.base_yaw
        return np.array([0.0, 0.0, np.sin(half), np.cos(half)])


@dataclass(frozen=True)
class Trajectory:
    """Keyframed posture trajectory.

    Attributes:
        joint_names: (J,) names of the joint-angle columns.
        times: (N,) keyframe times in seconds, strictly increasing from 0.
        base_positions: (N, 3) base positions, metres.
        base_yaws: (N,) base yaws, radians (interpolated without wrapping; keep them continuous).
        joint_angles: (N, J) joint angles, radians.
        cyclic: whether time wraps around ``times[-1]``.
    """

    joint_names: tuple[str, ...]
    times: NDArray[np.float64]
    base_positions: NDArray[np.float64]
    base_yaws: NDArray[np.float64]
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
            "base_position": (self.base_positions.shape, (n, 3)),
            "base_yaw": (self.base_yaws.shape, (n,)),
            "joint_angles": (self.joint_angles.shape, (n, len(self.joint_names))),
        }
        for name, (got, want) in shapes.items():
            if got != want:
                raise ValueError(f"trajectory.keyframes[*].{name}: shape {got}, expected {want}")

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
            lerp(self.base_positions), float(lerp(self.base_yaws)), lerp(self.joint_angles)
        )

    @classmethod
    def from_dict(cls, entry: Any, where: str = "trajectory") -> Trajectory:
        if not isinstance(entry, Mapping):
            raise ValueError(f"{where} must be an object")
        names = entry.get("joint_names")
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise ValueError(f"{where}.joint_names must be a list of joint names")
        keyframes = entry.get("keyframes")
        if not isinstance(keyframes, list) or not keyframes:
            raise ValueError(f"{where}.keyframes must be a non-empty list")
        columns: dict[str, list[Any]] = {"time": [], "base_position": [], "base_yaw": []}
        columns["joint_angles"] = []
        for i, frame in enumerate(keyframes):
            if not isinstance(frame, Mapping):
                raise ValueError(f"{where}.keyframes[{i}] must be an object")
            for key in columns:
                if key not in frame:
                    raise ValueError(f"{where}.keyframes[{i}]: missing field '{key}'")
                columns[key].append(frame[key])
        arrays = {}
        for key, values in columns.items():
            try:
                arrays[key] = np.asarray(values, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{where}.keyframes[*].{key} must be numbers") from exc
            if not np.all(np.isfinite(arrays[key])):
                raise ValueError(f"{where}.keyframes[*].{key} must be finite")
        cyclic = entry.get("cyclic", False)
        if not isinstance(cyclic, bool):
            raise ValueError(f"{where}.cyclic must be true or false, got {cyclic!r}")
        return cls(
            tuple(names),
            arrays["time"],
            arrays["base_position"],
            arrays["base_yaw"],
            arrays["joint_angles"],
            cyclic,
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "cyclic": self.cyclic,
            "joint_names": list(self.joint_names),
            "keyframes": [
                {
                    "time": round(float(t), 6),
                    "base_position": [round(float(v), 6) for v in p],
                    "base_yaw": round(float(y), 6),
                    "joint_angles": [round(float(a), 6) for a in q],
                }
                for t, p, y, q in zip(
                    self.times, self.base_positions, self.base_yaws, self.joint_angles, strict=True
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
    return Trajectory(
        tuple(joint_names),
        np.asarray(times, dtype=np.float64),
        np.stack([p.base_position for p in configurations]),
        np.array([p.base_yaw for p in configurations]),
        np.stack([p.joint_angles for p in configurations]),
        cyclic,
    )
