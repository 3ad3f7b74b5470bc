"""Keyframes by joint name, to arrays: every keyframe must name every joint.

A keyframe is ``{"time": s, "base_position": [x, y, z], "base_quaternion": [x, y, z, w],
"joint_angles": {joint: rad, ...}}``. A keyframe that names only some joints is an error naming
the keyframe and the missing joints (not a silent zero); so are unknown joints and keys.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

KEYS = ("time", "base_position", "base_quaternion", "joint_angles")


@dataclass(frozen=True)
class Keyframes:
    """Arrays of N keyframes: times (N,), base_positions (N, 3), base_quaternions (N, 4)
    (unit, x y z w), joint_angles (N, J) in ``joint_names`` order."""

    joint_names: tuple[str, ...]
    times: NDArray[np.float64]
    base_positions: NDArray[np.float64]
    base_quaternions: NDArray[np.float64]
    joint_angles: NDArray[np.float64]


def _numbers(value: Any, shape: tuple[int, ...], where: str) -> NDArray[np.float64]:
    ok = not isinstance(value, bool | str)
    try:
        array = np.asarray(value, dtype=np.float64) if ok else None
    except (TypeError, ValueError):
        array = None
    if array is None or array.shape != shape or not np.all(np.isfinite(array)):
        raise ValueError(f"{where} must be {shape or 'a'} finite number(s), got {value!r}")
    return array


def build_keyframes(
    joint_names: Sequence[str], keyframes: Sequence[Mapping[str, Any]], where: str = "keyframes"
) -> Keyframes:
    """Validated :class:`Keyframes`; errors name ``where[i].field``."""
    names = tuple(joint_names)
    if not keyframes:
        raise ValueError(f"{where} must be a non-empty list")
    rows: dict[str, list[NDArray[np.float64]]] = {key: [] for key in KEYS}
    for i, frame in enumerate(keyframes):
        at = f"{where}[{i}]"
        if not isinstance(frame, Mapping):
            raise ValueError(f"{at} must be an object")
        for key in frame:
            if key not in KEYS:
                raise ValueError(f"{at}.{key}: unknown key; allowed: {list(KEYS)}")
        missing_keys = [key for key in KEYS if key not in frame]
        if missing_keys:
            raise ValueError(f"{at}: missing {missing_keys}")
        rows["time"].append(_numbers(frame["time"], (), f"{at}.time"))
        rows["base_position"].append(_numbers(frame["base_position"], (3,), f"{at}.base_position"))
        quaternion = _numbers(frame["base_quaternion"], (4,), f"{at}.base_quaternion")
        if abs(np.linalg.norm(quaternion) - 1.0) > 1e-6:
            raise ValueError(f"{at}.base_quaternion must have unit norm, got {quaternion.tolist()}")
        rows["base_quaternion"].append(quaternion)
        angles = frame["joint_angles"]
        if not isinstance(angles, Mapping):
            raise ValueError(f"{at}.joint_angles must map joint names to radians")
        unknown = sorted(set(angles) - set(names))
        missing = [j for j in names if j not in angles]
        if unknown:
            raise ValueError(f"{at}.joint_angles: unknown joints {unknown}")
        if missing:
            raise ValueError(
                f"{at}.joint_angles names only {len(angles)} of {len(names)} joints; "
                f"missing {missing}"
            )
        rows["joint_angles"].append(
            np.array([_numbers(angles[j], (), f"{at}.joint_angles[{j!r}]") for j in names])
        )
    times = np.array(rows["time"])
    if times[0] != 0.0 or np.any(np.diff(times) <= 0):
        raise ValueError(f"{where}[*].time must start at 0 and strictly increase")
    return Keyframes(
        names,
        times,
        np.array(rows["base_position"]),
        np.array(rows["base_quaternion"]),
        np.array(rows["joint_angles"]),
    )
