"""Gait generator: walk a described legged robot along a path over terrain (kinematic).

Given a :class:`~envs.motion.model.MotionModel`, a :class:`~envs.motion.path.Path`, a
:class:`~envs.motion.terrain.Terrain` and a :class:`GaitSpec`, :func:`generate` returns a
:class:`Motion`: base position, base quaternion and joint angles (from IK) sampled in time.

- Timing: one gait cycle lasts ``step_length / speed``; each foot swings once per cycle for
  ``1 - duty`` of it. ``crawl`` swings one foot at a time (left legs rear to front, then the
  right ones; RL, FL, RR, FR on a quadruped), statically stable with ``duty`` >= 0.75;
  ``trot`` swings the diagonal pairs in turn (not statically stable: two feet down).
- Sway (crawl): while a foot is up the base moves the least it must, off the path, to lie in
  the other feet's triangle shrunk to half its size about its centroid, blending between
  offsets while all feet are down, so its ground projection stays in the support polygon.
- Footholds: a foot lands where its nominal foothold (:attr:`MotionModel.footholds`, turned
  with the heading) will be at the middle of its next stance, on the terrain; in stance it stays
  there. The base moves along the path at ``speed`` and stops at its end; the feet then take
  one more cycle to step under it.
- Swing: the foot lifts during the first 25 % of the swing, moves across during the middle
  60 % and lowers in the last 25 %, rising ``swing_height`` above the higher of the straight
  line between its footholds and the terrain under that line.
- Base: heading from the path; pitch and roll from the least-squares plane through the support
  points (the feet's footholds, a swinging foot's moving between its two), so the body tilts
  with slopes and stairs; height ``stance_height`` above that plane (perpendicular to it).

Frames: world z up, metres, radians, seconds; quaternions (x, y, z, w) of the URDF base frame.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from envs.motion.ik import IKError
from envs.motion.model import MotionModel
from envs.motion.path import Path
from envs.motion.terrain import Terrain

GAITS = ("crawl", "trot")
DEFAULT_DUTY = {"crawl": 0.9, "trot": 0.6}
LIFT, ACROSS = 0.25, (0.2, 0.8)  # swing fractions: lift/lower time, horizontal move window
CLEARANCE_SAMPLES = 11
SWAY_SHRINK = 0.5  # a crawl keeps its base inside the support triangle shrunk to this size


@dataclass(frozen=True)
class GaitSpec:
    """Gait settings (SI units); ``stance_height`` and ``duty`` default per robot and gait.

    Attributes:
        gait: one of :data:`GAITS`.
        speed: base speed along the path, m/s.
        step_length: distance the base advances per gait cycle (= a foot's stride), m.
        stance_height: base height above the support plane, m (the model's default if None).
        swing_height: swing foot clearance above its path's ground, m.
        duty: fraction of the cycle a foot is on the ground (crawl 0.9, trot 0.6 if None); a
            crawl's base sways between support triangles while all feet are down, in
            ``cycle * (1 / legs - (1 - duty))``.
        sample_time: time between output samples, s.
    """

    gait: str = "crawl"
    speed: float = 0.2
    step_length: float = 0.15
    stance_height: float | None = None
    swing_height: float = 0.06
    duty: float | None = None
    sample_time: float = 0.05

    def __post_init__(self) -> None:
        if self.gait not in GAITS:
            raise ValueError(f"gait must be one of {list(GAITS)}, got {self.gait!r}")
        for name in ("speed", "step_length", "swing_height", "sample_time", "stance_height"):
            value = getattr(self, name)
            if name == "stance_height" and value is None:
                continue
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if not (ok and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if self.duty is not None:
            low = 0.75 if self.gait == "crawl" else 0.5
            if not (isinstance(self.duty, int | float) and low <= self.duty < 1):
                raise ValueError(
                    f"duty of a {self.gait} must be in [{low}, 1) (with fewer feet down it is "
                    f"not a {self.gait}), got {self.duty!r}"
                )

    @property
    def cycle(self) -> float:
        return self.step_length / self.speed

    @property
    def duty_factor(self) -> float:
        return DEFAULT_DUTY[self.gait] if self.duty is None else float(self.duty)

    @classmethod
    def from_dict(cls, entry: Mapping[str, Any], where: str) -> GaitSpec:
        """Spec from a file's object; unknown keys are errors naming ``where.key``."""
        names = {f.name for f in fields(cls)}
        for key in entry:
            if key not in names:
                raise ValueError(f"{where}.{key}: unknown key; allowed: {sorted(names)}")
        try:
            return cls(**dict(entry))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None


@dataclass(frozen=True)
class Motion:
    """Sampled whole-body motion (N samples, J joints, L limbs).

    Attributes:
        joint_names: (J,) joint names, the robot's order.
        times: (N,) seconds from 0.
        base_positions: (N, 3) world base positions, m.
        base_quaternions: (N, 4) world base orientations (x, y, z, w).
        joint_angles: (N, J) rad.
        limbs: (L,) limb names.
        contacts: (N, L) whether each foot is in stance.
        feet: (N, L, 3) where each foot's lowest point should be (on the ground in stance).
    """

    joint_names: tuple[str, ...]
    times: NDArray[np.float64]
    base_positions: NDArray[np.float64]
    base_quaternions: NDArray[np.float64]
    joint_angles: NDArray[np.float64]
    limbs: tuple[str, ...]
    contacts: NDArray[np.bool_]
    feet: NDArray[np.float64]


@dataclass(frozen=True)
class _Swing:
    lift: float  # s
    land: float  # s
    start: NDArray[np.float64]  # (3,) ground point
    end: NDArray[np.float64]
    height: float  # clearance above the straight line, m


def _smooth(u: NDArray[np.float64] | float) -> NDArray[np.float64]:
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _swing_shape(u: float) -> tuple[float, float]:
    """(horizontal progress, lift fraction) at swing fraction ``u`` in [0, 1]."""
    across = float(_smooth((u - ACROSS[0]) / (ACROSS[1] - ACROSS[0])))
    lift = float(_smooth(min(u, 1.0 - u) / LIFT))
    return across, lift


def closest_in_polygon(
    vertices: NDArray[np.float64], point: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The point (2,) of the convex polygon ``vertices`` (V, 2) nearest to ``point`` (2,)."""
    hull = vertices[ConvexHull(vertices).vertices]  # counter-clockwise
    edges = np.roll(hull, -1, axis=0) - hull
    inward = edges[:, 0] * (point[1] - hull[:, 1]) - edges[:, 1] * (point[0] - hull[:, 0])
    if np.all(inward >= 0):
        return np.array(point, dtype=np.float64)
    along = np.clip(np.einsum("ij,ij->i", point - hull, edges) / np.sum(edges**2, axis=1), 0, 1)
    nearest = hull + along[:, None] * edges
    return nearest[np.argmin(np.linalg.norm(nearest - point, axis=1))]


def phase_offsets(model: MotionModel, gait: str) -> dict[str, float]:
    """Fraction of the cycle at which each limb's swing starts."""
    xy = model.footholds
    if gait == "trot":
        return {limb: 0.0 if xy[limb][0] * xy[limb][1] > 0 else 0.5 for limb in model.limbs}
    left = sorted((limb for limb in model.limbs if xy[limb][1] > 0), key=lambda k: xy[k][0])
    right = sorted((limb for limb in model.limbs if xy[limb][1] <= 0), key=lambda k: xy[k][0])
    order = left + right
    return {limb: k / len(order) for k, limb in enumerate(order)}


class GaitPlan:
    """Body and foothold schedule of one walk (see the module docstring)."""

    def __init__(self, model: MotionModel, path: Path, terrain: Terrain, spec: GaitSpec) -> None:
        self.model, self.path, self.terrain, self.spec = model, path, terrain, spec
        self.walk_time = path.length / spec.speed
        self.swing_time = (1.0 - spec.duty_factor) * spec.cycle
        # A crawl waits one gap between swings before its first lift, so the base can sway
        # over the first support triangle.
        crawl = spec.gait == "crawl"
        self.delay = spec.cycle / len(model.limbs) - self.swing_time if crawl else 0.0
        self.duration = self.delay + self.walk_time + spec.cycle
        self.swings: dict[str, list[_Swing]] = {}
        self.final: dict[str, NDArray[np.float64]] = {}  # where each foot ends
        for limb, offset in phase_offsets(model, spec.gait).items():
            self.swings[limb], self.final[limb] = self._swings(limb, offset)
        self._sway = self._sway_targets() if crawl else []

    def swing_events(self) -> list[tuple[float, float, str]]:
        """(lift time, landing time, limb) of every swing, in time order (s)."""
        return sorted((w.lift, w.land, limb) for limb, ws in self.swings.items() for w in ws)

    def body(self, t: float) -> tuple[NDArray[np.float64], float]:
        """Base (x, y) and heading at time ``t``."""
        s = min(self.spec.speed * t, self.path.length)
        return self.path.point(s), self.path.heading(s)

    def foothold(self, limb: str, t: float) -> NDArray[np.float64]:
        """Nominal ground point (3,) of ``limb`` for the body at time ``t``."""
        xy, yaw = self.body(t)
        c, s = math.cos(yaw), math.sin(yaw)
        fx, fy = self.model.footholds[limb]
        point = xy + np.array([c * fx - s * fy, s * fx + c * fy])
        return np.array([*point, float(self.terrain.height(point[None])[0])])

    def _swings(self, limb: str, offset: float) -> tuple[list[_Swing], NDArray[np.float64]]:
        spec = self.spec
        swings: list[_Swing] = []
        current = self.foothold(limb, 0.0)
        k = 0
        while (lift := self.delay + (k + offset) * spec.cycle) + self.swing_time <= (
            self.duration + 1e-9
        ):
            land = lift + self.swing_time
            target = self.foothold(limb, land + 0.5 * spec.duty_factor * spec.cycle)
            k += 1
            if np.linalg.norm(target - current) < 0.01:  # nothing to gain: stay in stance
                continue
            u = np.linspace(0.0, 1.0, CLEARANCE_SAMPLES)
            line = current + u[:, None] * (target - current)
            ground = self.terrain.height(line[:, :2])
            height = spec.swing_height + max(0.0, float(np.max(ground - line[:, 2])))
            swings.append(_Swing(lift, land, current, target, height))
            current = target
        return swings, current

    def _sway_targets(self) -> list[tuple[float, float, NDArray[np.float64]]]:
        """(lift, land, base offset (2,)) per swing: the smallest offset from the path (at
        mid-swing) that puts the base inside the other feet's support polygon shrunk towards
        its centroid to :data:`SWAY_SHRINK` of its size (a stability margin)."""
        targets = []
        for lift, land, limb in self.swing_events():
            middle = 0.5 * (lift + land)
            others = np.array([self.foot(k, middle)[0][:2] for k in self.model.limbs if k != limb])
            centre = others.mean(axis=0)
            safe = centre + SWAY_SHRINK * (others - centre)
            xy, _ = self.body(middle)
            targets.append((lift, land, closest_in_polygon(safe, xy) - xy))
        return targets

    def sway(self, t: float) -> NDArray[np.float64]:
        """World (x, y) offset (m) of the base from the path at ``t``: a crawl's base holds its
        swing's offset while the foot is up and blends smoothly to the next one in between
        (from and back to zero at the start and the end); zero for a trot."""
        if not self._sway:
            return np.zeros(2)
        zero = np.zeros(2)
        previous_end, previous = 0.0, zero
        for lift, land, offset in self._sway:
            if t < lift:
                w = float(_smooth((t - previous_end) / max(lift - previous_end, 1e-9)))
                return (1.0 - w) * previous + w * offset
            if t < land:
                return offset
            previous_end, previous = land, offset
        settle = self.spec.cycle / len(self.model.limbs)
        w = float(_smooth((t - previous_end) / settle))
        return (1.0 - w) * previous

    def foot(self, limb: str, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], bool]:
        """(foot ground point (3,), support point (3,), in stance) of ``limb`` at ``t``."""
        swings = self.swings[limb]
        for swing in swings:
            if t <= swing.lift:  # lift-off instant: still down
                return swing.start, swing.start, True
            if t < swing.land:
                u = (t - swing.lift) / (swing.land - swing.lift)
                across, lift = _swing_shape(u)
                base = swing.start + across * (swing.end - swing.start)
                point = base + np.array([0.0, 0.0, lift * swing.height])
                return point, base, False
        return self.final[limb], self.final[limb], True

    def base_pose(
        self, support: NDArray[np.float64], yaw: float, t: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Base position (3,) and world-from-canonical rotation (3, 3) at ``t`` over ``support``
        (L, 3). The height is taken over the path point, not the swayed one, so a crawl's
        sway does not bob the base up and down slopes."""
        path_xy = self.body(t)[0]
        xy = path_xy + self.sway(t)
        columns = np.column_stack([np.ones(len(support)), support[:, :2]])
        (a, gx, gy), *_ = np.linalg.lstsq(columns, support[:, 2], rcond=None)
        c, s = math.cos(yaw), math.sin(yaw)
        forward, left = c * gx + s * gy, -s * gx + c * gy
        pitch, roll = -math.atan(forward), math.atan(left)
        rotation = Rotation.from_euler("ZYX", (yaw, pitch, roll)).as_matrix()
        normal_z = 1.0 / math.sqrt(1.0 + gx * gx + gy * gy)
        height = self.spec.stance_height or self.model.stance_height
        z = a + gx * path_xy[0] + gy * path_xy[1] + height / normal_z
        return np.array([xy[0], xy[1], z]), rotation


def generate(
    model: MotionModel,
    path: Path,
    terrain: Terrain,
    spec: GaitSpec,
    times: ArrayLike | None = None,
) -> Motion:
    """Walk ``path`` over ``terrain`` with ``spec``, sampled every ``spec.sample_time`` from 0
    to the end and at every swing's lift-off, middle and touch-down (or at ``times`` (N,), s,
    non-decreasing); ``IKError`` naming the time and limb
    when a foothold is out of reach (joint limits enforced)."""
    plan = GaitPlan(model, path, terrain, spec)
    if times is None:
        # Every lift-off, mid-swing and touch-down is a sample too, so no swing falls between
        # samples; rounded to the microseconds a trajectory file keeps.
        events = [(a, 0.5 * (a + b), b) for a, b, _ in plan.swing_events()]
        grid = np.arange(0.0, plan.duration + 1e-9, spec.sample_time)
        times = np.unique(np.round(np.concatenate([grid, np.ravel(events)]), 6))
    times = np.asarray(times, dtype=np.float64)
    if times.ndim != 1 or np.any(np.diff(times) < 0) or not np.all(np.isfinite(times)):
        raise ValueError("times must be a non-decreasing 1-D array of finite seconds")
    limbs = model.limbs
    n = len(times)
    positions, quaternions = np.empty((n, 3)), np.empty((n, 4))
    angles = np.empty((n, len(model.robot.joint_names)))
    contacts = np.empty((n, len(limbs)), dtype=bool)
    feet = np.empty((n, len(limbs), 3))
    yaws = np.unwrap([plan.body(t)[1] for t in times])
    seed = model.stance_seed
    for i, t in enumerate(times):
        states = [plan.foot(limb, t) for limb in limbs]
        feet[i] = [s[0] for s in states]
        contacts[i] = [s[2] for s in states]
        positions[i], rotation = plan.base_pose(np.array([s[1] for s in states]), yaws[i], t)
        quaternions[i] = model.base_quaternion(rotation)
        points = dict(zip(limbs, feet[i], strict=True))
        try:
            result = model.pose(positions[i], rotation, points, seed)
        except IKError as exc:
            raise IKError(f"t = {t:.2f} s: {exc}") from None
        angles[i] = seed = result.joint_angles
    return Motion(
        model.robot.joint_names, times, positions, quaternions, angles, limbs, contacts, feet
    )
