"""Strict field readers for scene files: every error names the field's path in the file.

Paths read like ``scene.trajectory.keyframes[3].base_position``; unknown keys are errors (a typo
such as ``yaw`` for ``base_yaw`` must not be ignored silently).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.json_files import is_number
from envs.robot import POSTURES

UNIT_NORM_TOLERANCE = 1e-6  # |‖q‖ − 1| accepted for a base quaternion (files round to 9 digits)


def number(entry: Mapping[str, Any], key: str, where: str, unit: str) -> float:
    """The finite number ``entry[key]``."""
    if key not in entry:
        raise ValueError(f"{where}: missing field '{key}'")
    value = entry[key]
    if not is_number(value):
        raise ValueError(f"{where}.{key} must be a finite number of {unit}, got {value!r}")
    return float(value)


def positive(entry: Mapping[str, Any], key: str, where: str) -> float:
    """The positive finite number of metres ``entry[key]`` (an infinite solid has no mesh)."""
    value = number(entry, key, where, "metres")
    if value <= 0:
        raise ValueError(f"{where}.{key} must be a positive finite number of metres, got {value!r}")
    return value


def vector(
    entry: Mapping[str, Any], key: str, where: str, length: int, default: Any = None
) -> NDArray[np.float64]:
    """``entry[key]`` as a (length,) array of finite numbers; ``default`` when absent if given."""
    if key not in entry:
        if default is None:
            raise ValueError(f"{where}: missing field '{key}'")
        return np.asarray(default, dtype=np.float64)
    value = entry[key]
    if not (isinstance(value, list) and len(value) == length and all(is_number(v) for v in value)):
        raise ValueError(f"{where}.{key} must be a list of {length} finite numbers, got {value!r}")
    return np.asarray(value, dtype=np.float64)


def unit_quaternion(value: NDArray[np.float64], where: str) -> NDArray[np.float64]:
    """(4,) ``value`` normalised, if its norm is 1 within :data:`UNIT_NORM_TOLERANCE`."""
    norm = float(np.linalg.norm(value))
    if abs(norm - 1.0) > UNIT_NORM_TOLERANCE:
        raise ValueError(f"{where} must be a unit quaternion [qx, qy, qz, qw], got norm {norm:.9g}")
    return value / norm


def yaw_quaternion(yaw: float) -> NDArray[np.float64]:
    """(4,) (x, y, z, w) quaternion of a rotation of ``yaw`` radians about world z."""
    return np.array([0.0, 0.0, np.sin(0.5 * yaw), np.cos(0.5 * yaw)])


def base_orientation(entry: Mapping[str, Any], where: str) -> NDArray[np.float64]:
    """(4,) unit quaternion from exactly one of ``base_quaternion`` and (legacy) ``base_yaw``."""
    has_quaternion, has_yaw = "base_quaternion" in entry, "base_yaw" in entry
    if has_quaternion == has_yaw:
        state = "both" if has_quaternion else "neither"
        raise ValueError(
            f"{where}: give exactly one of 'base_quaternion' [qx, qy, qz, qw] and the legacy "
            f"'base_yaw' (radians about world z), got {state}"
        )
    if has_yaw:
        return yaw_quaternion(number(entry, "base_yaw", where, "radians"))
    quaternion = vector(entry, "base_quaternion", where, 4)
    return unit_quaternion(quaternion, f"{where}.base_quaternion")


def posture_angles(posture: Any, where: str) -> dict[str, float]:
    """Joint name -> angle (rad) of a posture field: a name of the shipped robot's
    :data:`envs.robot.POSTURES` or a map of joint names to finite numbers of radians."""
    if isinstance(posture, str):
        if posture not in POSTURES:
            raise ValueError(
                f"{where} must be one of {sorted(POSTURES)} or a joint-angle map, got {posture!r}"
            )
        return dict(POSTURES[posture].joint_angles)
    if not isinstance(posture, Mapping):
        raise ValueError(f"{where} must be a posture name or a joint-angle map")
    angles = {}
    for joint, value in posture.items():
        # float() would raise TypeError on null and accept NaN; name the field instead.
        if not is_number(value):
            raise ValueError(
                f"{where}[{joint!r}] must be a finite number of radians, got {value!r}"
            )
        angles[str(joint)] = float(value)
    return angles
