"""Motion generator for the shipped robot: a cyclic leg wave and a one-leg-at-a-time crawl gait.

The motions are kinematic (no dynamics or inverse kinematics): joint offsets from a named
posture, mirrored between limbs with :func:`envs.assets.warec_like.mirror_sign` so that a positive
"forward" swing moves any foot towards the front of the robot. They produce
:class:`~envs.scenes.trajectory.Trajectory` samples for the scene files.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from envs.assets.warec_like import JOINTS, LIMBS, POSTURES, mirror_sign
from envs.scenes.trajectory import Configuration, Trajectory, trajectory_from_samples

JOINT_NAMES = tuple(f"{limb}_{joint}" for limb in LIMBS for joint in JOINTS)
# Gait phase offsets: legs lift one at a time in the order of a statically stable crawl.
CRAWL_PHASES = {"FR": 0.0, "RL": 0.25, "FL": 0.5, "RR": 0.75}
LEVEL = np.array([0.0, 0.0, 0.0, 1.0])  # base quaternion (x, y, z, w) of both motions: no turn


def _offset_angles(posture: str, offsets_deg: Mapping[str, Mapping[str, float]]) -> np.ndarray:
    """(28,) joint angles: ``posture`` plus per-limb offsets in degrees (limb-mirrored)."""
    base = POSTURES[posture].joint_angles
    angles = np.array([base[name] for name in JOINT_NAMES])
    for limb, joints in offsets_deg.items():
        for joint, delta in joints.items():
            i = JOINT_NAMES.index(f"{limb}_{joint}")
            angles[i] += np.radians(delta) * mirror_sign(limb, joint)
    return angles


def _forward_sign(limb: str) -> int:
    """+1 for front limbs, -1 for rear: the mirror about x = 0 reverses a forward swing."""
    return 1 if limb.startswith("F") else -1


@dataclass(frozen=True)
class LegWave:
    """One leg raised and lowered cyclically while the body keeps still ([P] ladder scenario).

    Attributes:
        limb: the moving limb.
        posture: named posture of the body.
        lifted_deg: joint offsets (degrees) of the fully raised leg.
        period: duration of one up-and-down cycle, seconds.
        base_position: (3,) base position, metres (the posture's base height if z is None).
    """

    limb: str = "FR"
    posture: str = "crawl"
    lifted_deg: tuple[tuple[str, float], ...] = (
        ("hip_roll", 45.0),
        ("hip_pitch", 30.0),
        ("knee_pitch", 60.0),
        ("ankle_pitch", 30.0),
    )
    period: float = 1.5
    base_position: tuple[float, float, float | None] = (0.0, 0.0, None)

    def trajectory(self, samples_per_cycle: int = 30) -> Trajectory:
        height = self.base_position[2]
        base = np.array(
            [
                self.base_position[0],
                self.base_position[1],
                POSTURES[self.posture].base_height if height is None else height,
            ]
        )
        times = np.linspace(0.0, self.period, samples_per_cycle + 1)
        configurations = []
        for t in times:
            lift = 0.5 * (1.0 - np.cos(2.0 * np.pi * t / self.period))
            offsets = {self.limb: {j: lift * d for j, d in self.lifted_deg}}
            configurations.append(Configuration(base, LEVEL, _offset_angles(self.posture, offsets)))
        return trajectory_from_samples(JOINT_NAMES, times, configurations, cyclic=True)


@dataclass(frozen=True)
class CrawlGait:
    """Quadruped crawl: legs swing one at a time while the base advances along +x.

    Attributes:
        posture: named posture the gait oscillates around.
        period: gait cycle (each leg swings once), seconds.
        swing_fraction: fraction of the cycle a leg is in the air.
        speed: base speed along world +x, m/s.
        swing_deg: forward/back sweep amplitude of hip roll, degrees.
        lift_deg: hip-pitch and knee-pitch offsets at the top of a swing, degrees.
        duration: length of the generated motion, seconds.
        start: (2,) base start position (x, y), metres.
        height_profile: base height over the posture's own as a function of base x (metres), e.g.
            to climb stairs; None keeps it constant.
    """

    posture: str = "stand"
    period: float = 2.0
    swing_fraction: float = 0.25
    speed: float = 0.25
    swing_deg: float = 12.0
    lift_deg: tuple[float, float] = (25.0, 35.0)
    duration: float = 16.0
    start: tuple[float, float] = (0.0, 0.0)
    height_profile: Callable[[float], float] | None = None

    def _leg_offsets(self, limb: str, time: float) -> dict[str, float]:
        phase = (time / self.period + CRAWL_PHASES[limb]) % 1.0
        if phase < self.swing_fraction:
            s = phase / self.swing_fraction
            sweep, lift = -1.0 + 2.0 * s, np.sin(np.pi * s)
        else:
            s = (phase - self.swing_fraction) / (1.0 - self.swing_fraction)
            sweep, lift = 1.0 - 2.0 * s, 0.0
        return {
            "hip_roll": _forward_sign(limb) * self.swing_deg * sweep,
            "hip_pitch": self.lift_deg[0] * lift,
            "knee_pitch": self.lift_deg[1] * lift,
        }

    def trajectory(self, sample_time: float = 0.05) -> Trajectory:
        times = np.arange(0.0, self.duration + 1e-9, sample_time)
        base_height = POSTURES[self.posture].base_height
        configurations = []
        for t in times:
            x = self.start[0] + self.speed * t
            z = base_height + (self.height_profile(x) if self.height_profile else 0.0)
            offsets = {limb: self._leg_offsets(limb, t) for limb in LIMBS}
            configurations.append(
                Configuration(
                    np.array([x, self.start[1], z]), LEVEL, _offset_angles(self.posture, offsets)
                )
            )
        return trajectory_from_samples(JOINT_NAMES, times, configurations, cyclic=False)
