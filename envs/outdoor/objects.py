"""Campus object kinds built from box and cylinder primitives, with seeded size variation.

Each builder draws its dimensions from a ``numpy.random.Generator`` and returns the object's
primitives in its own frame: origin on the ground at the object's centre, x forward, y left, z up
(metres, radians). :func:`place` moves them to a world position and yaw. No third-party model
files are used; every shape is a union of :class:`envs.scenes.geometry.Primitive` solids.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from envs.scenes.geometry import Primitive

__all__ = ["KINDS", "build_object", "footprint_radius", "place"]

# (kind, dimensions, position, rpy) of one solid in the object frame.
Part = tuple[str, tuple[float, ...], tuple[float, float, float], tuple[float, float, float]]
_ROLL90 = (np.pi / 2, 0.0, 0.0)  # a cylinder with its axis along y (a wheel)


def _box(size, position, rpy=(0.0, 0.0, 0.0)) -> Part:
    return ("box", tuple(float(s) for s in size), tuple(float(p) for p in position), rpy)


def _cyl(radius, height, position, rpy=(0.0, 0.0, 0.0)) -> Part:
    return ("cylinder", (float(radius), float(height)), tuple(float(p) for p in position), rpy)


def _legs(half_x: float, half_y: float, height: float, side: float) -> list[Part]:
    return [
        _box((side, side, height), (sx * half_x, sy * half_y, height / 2))
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]


def table(rng: np.random.Generator) -> list[Part]:
    """Picnic/cafe table: top 1.2-1.8 x 0.7-1.0 m at ~0.74 m on four legs."""
    length, width, height = rng.uniform(1.2, 1.8), rng.uniform(0.7, 1.0), rng.uniform(0.7, 0.78)
    top = 0.05
    parts = _legs(length / 2 - 0.08, width / 2 - 0.08, height - top, 0.06)
    return [*parts, _box((length, width, top), (0, 0, height - top / 2))]


def chair(rng: np.random.Generator) -> list[Part]:
    """Chair: seat ~0.45 m square at ~0.45 m, four legs, backrest on the -x side."""
    side, seat_h = rng.uniform(0.42, 0.5), rng.uniform(0.42, 0.48)
    back_h = rng.uniform(0.4, 0.5)
    parts = _legs(side / 2 - 0.03, side / 2 - 0.03, seat_h - 0.04, 0.04)
    parts.append(_box((side, side, 0.04), (0, 0, seat_h - 0.02)))
    parts.append(_box((0.04, side, back_h), (-side / 2 + 0.02, 0, seat_h + back_h / 2)))
    return parts


def bench(rng: np.random.Generator) -> list[Part]:
    """Park bench: 1.5-2 m seat at ~0.45 m on two end slabs, with a backrest."""
    length, depth, seat_h = rng.uniform(1.5, 2.0), rng.uniform(0.4, 0.5), 0.45
    parts = [
        _box((0.06, depth, seat_h - 0.05), (sx * (length / 2 - 0.1), 0, (seat_h - 0.05) / 2))
        for sx in (-1, 1)
    ]
    parts.append(_box((length, depth, 0.05), (0, 0, seat_h - 0.025)))
    parts.append(_box((length, 0.05, 0.4), (0, -depth / 2 + 0.025, seat_h + 0.25)))
    return parts


def bin_(rng: np.random.Generator) -> list[Part]:
    """Litter bin: a cylinder 0.25-0.35 m radius, 0.8-1.0 m tall, with a wider lid."""
    radius, height = rng.uniform(0.25, 0.35), rng.uniform(0.8, 1.0)
    return [
        _cyl(radius, height, (0, 0, height / 2)),
        _cyl(radius + 0.04, 0.06, (0, 0, height + 0.03)),
    ]


def tree(rng: np.random.Generator) -> list[Part]:
    """Tree: trunk 0.12-0.2 m radius up to 2-2.8 m, then a two-tier canopy of cylinders."""
    trunk_r, trunk_h = rng.uniform(0.12, 0.2), rng.uniform(2.0, 2.8)
    crown_r, crown_h = rng.uniform(0.9, 1.4), rng.uniform(1.2, 1.8)
    return [
        _cyl(trunk_r, trunk_h, (0, 0, trunk_h / 2)),
        _cyl(crown_r, crown_h, (0, 0, trunk_h + crown_h / 2)),
        _cyl(0.75 * crown_r, 0.6 * crown_h, (0, 0, trunk_h + 1.3 * crown_h)),
    ]


def pole(rng: np.random.Generator) -> list[Part]:
    """Lamp post: a thin pole 3-4.5 m tall with a lamp head box at the top."""
    height = rng.uniform(3.0, 4.5)
    return [
        _cyl(rng.uniform(0.05, 0.08), height, (0, 0, height / 2)),
        _box((0.5, 0.2, 0.15), (0.2, 0, height)),
    ]


def bike(rng: np.random.Generator) -> list[Part]:
    """Bicycle along x: two thin wheels, a frame of two bars, seat post, seat and handlebar."""
    wheel_r, base = rng.uniform(0.3, 0.35), rng.uniform(1.0, 1.1)
    hub = wheel_r
    parts = [_cyl(wheel_r, 0.04, (sx * base / 2, 0, hub), _ROLL90) for sx in (-1, 1)]
    parts.append(_box((base, 0.04, 0.04), (0, 0, hub + 0.05)))
    parts.append(_box((base * 0.8, 0.04, 0.04), (0, 0, hub + 0.35), (0.0, 0.15, 0.0)))
    parts.append(_box((0.04, 0.04, 0.45), (-0.2, 0, hub + 0.3)))
    parts.append(_box((0.25, 0.12, 0.05), (-0.2, 0, hub + 0.55)))
    parts.append(_box((0.04, 0.55, 0.04), (base / 2 - 0.1, 0, hub + 0.6)))
    return parts


def motorbike(rng: np.random.Generator) -> list[Part]:
    """Motorbike along x: thick wheels, engine/body box, tank, seat and handlebar."""
    wheel_r, base = rng.uniform(0.3, 0.34), rng.uniform(1.35, 1.5)
    parts = [_cyl(wheel_r, 0.14, (sx * base / 2, 0, wheel_r), _ROLL90) for sx in (-1, 1)]
    parts.append(_box((base * 0.55, 0.3, 0.35), (0, 0, wheel_r + 0.1)))
    parts.append(_box((0.45, 0.3, 0.2), (0.15, 0, wheel_r + 0.4)))
    parts.append(_box((0.6, 0.28, 0.1), (-0.3, 0, wheel_r + 0.35)))
    parts.append(_box((0.05, 0.7, 0.05), (base / 2 - 0.15, 0, wheel_r + 0.65)))
    parts.append(_box((0.06, 0.06, 0.5), (base / 2 - 0.1, 0, wheel_r + 0.35), (0.0, -0.3, 0.0)))
    return parts


def crate(rng: np.random.Generator) -> list[Part]:
    """Stack of boxes: a 0.6-1.0 m box with a smaller one on top, offset."""
    a, b, h = rng.uniform(0.6, 1.0), rng.uniform(0.6, 1.0), rng.uniform(0.5, 0.9)
    s = rng.uniform(0.3, 0.5)
    off = rng.uniform(-0.15, 0.15, size=2)
    return [_box((a, b, h), (0, 0, h / 2)), _box((s, s, s), (off[0], off[1], h + s / 2))]


KINDS: dict[str, Callable[[np.random.Generator], list[Part]]] = {
    "table": table,
    "chair": chair,
    "bench": bench,
    "bin": bin_,
    "tree": tree,
    "pole": pole,
    "bike": bike,
    "motorbike": motorbike,
    "box": crate,
}


def build_object(kind: str, rng: np.random.Generator) -> list[Part]:
    """The solids of one object of ``kind`` (one of :data:`KINDS`) in its own frame."""
    if kind not in KINDS:
        raise ValueError(f"object kind must be one of {sorted(KINDS)}, got {kind!r}")
    return KINDS[kind](rng)


def place(parts: list[Part], x: float, y: float, yaw: float, label: str) -> tuple[Primitive, ...]:
    """World-frame primitives of ``parts`` turned by ``yaw`` about z and moved to (x, y)."""
    turn = Rotation.from_euler("z", yaw)
    out = []
    for kind, dims, pos, rpy in parts:
        world = turn.apply(pos) + np.array([x, y, 0.0])
        angles = (turn * Rotation.from_euler("xyz", rpy)).as_euler("xyz")
        out.append(
            Primitive(kind, dims, tuple(float(v) for v in world), tuple(angles.tolist()), label)
        )
    return tuple(out)


def footprint_radius(primitives: tuple[Primitive, ...], centre: tuple[float, float]) -> float:
    """Largest horizontal distance (m) from ``centre`` to any vertex of the primitives' meshes."""
    xy = np.vstack([p.mesh().vertices[:, :2] for p in primitives])
    return float(np.max(np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1])))
