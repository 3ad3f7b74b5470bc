"""Small rigid-body helpers shared by the robot, ray casting and camera modules.

Quaternions are (x, y, z, w), PyBullet's and SciPy's order. Rotation matrices map vectors of the
child frame into the parent frame: ``v_parent = R @ v_child``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def as_finite_array(
    value: ArrayLike, shape: tuple[int | None, ...], name: str
) -> NDArray[np.float64]:
    """``value`` as a float64 array of ``shape`` (``None`` = any length), else ``ValueError``.

    Rejects NaN and infinite entries, so callers never propagate silent garbage.
    """
    array = np.asarray(value, dtype=np.float64)
    ok = array.ndim == len(shape) and all(
        want is None or got == want for got, want in zip(array.shape, shape, strict=True)
    )
    if not ok:
        want_text = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want_text}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return array


def quaternion_to_matrix(quaternion: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix (3, 3) of a quaternion (4,) in (x, y, z, w) order; it is normalised first."""
    return quaternions_to_matrices(as_finite_array(quaternion, (4,), "quaternion")[None])[0]


def quaternions_to_matrices(quaternions: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices (N, 3, 3) of quaternions (N, 4) in (x, y, z, w) order, normalised first."""
    q = as_finite_array(quaternions, (None, 4), "quaternions")
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("quaternion has zero norm")
    x, y, z, w = (q / norm).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def matrix_to_quaternion(rotation: ArrayLike) -> NDArray[np.float64]:
    """Quaternion (4,) in (x, y, z, w) order, w >= 0, of a rotation matrix (3, 3)."""
    r = as_finite_array(rotation, (3, 3), "rotation")
    # Shepperd's method: pivot on the largest of the four squared components for stability.
    trace = np.trace(r)
    pivots = np.array([r[0, 0], r[1, 1], r[2, 2], trace])
    k = int(np.argmax(pivots))
    if k == 3:
        w = 0.5 * np.sqrt(1 + trace)
        q = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1], 0.0]) / (4 * w)
        q[3] = w
    else:
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        s = 2 * np.sqrt(1 + r[i, i] - r[j, j] - r[m, m])
        q = np.empty(4)
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[m] = (r[m, i] + r[i, m]) / s
        q[3] = (r[m, j] - r[j, m]) / s
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def axis_angle_matrix(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """Rotation matrix (3, 3) of ``angle`` radians about ``axis`` (3,), right-handed (Rodrigues)."""
    a = as_finite_array(axis, (3,), "axis")
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def check_rotation(rotation: ArrayLike, name: str = "rotation") -> NDArray[np.float64]:
    """``rotation`` as a (3, 3) float64 array, checked to be orthonormal with det +1 (tol 1e-6)."""
    r = as_finite_array(rotation, (3, 3), name)
    if not np.allclose(r @ r.T, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
        raise ValueError(f"{name} is not a proper rotation matrix")
    return r
