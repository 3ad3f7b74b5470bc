"""Domain randomisation of the design for training on procedural scenes.

Per reset, :class:`DomainRandomisation` draws from the environment's seeded generator

- a factor on the depth noise, ``axial_noise ← axial_noise · f`` with ``f`` uniform in
  ``noise_scale`` (dimensionless; σ = λ_a z² of :mod:`envs.camera`); the map's sensor model
  takes the same coefficient, as a robot that knows its own sensors would;
- a rotation of every camera about its own optical centre by an angle uniform in
  ``[0, rotation_jitter_deg]`` degrees about a uniformly random axis (a mounting error).

The optical centres are not moved: a centre pushed into the link it is mounted on would start
its rays inside that link's collision shape, which the ray caster then ignores (the camera would
see through its own body), so position jitter is not something this environment can honestly
simulate without a clearance check.

Settings come from a mapping (``env_kwargs`` ``randomisation: {noise_scale: [0.5, 2.0],
rotation_jitter_deg: 3.0}``); an unknown key or a bad value raises ``ValueError`` naming it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from envs.design import Design
from envs.geometry import axis_angle_matrix, matrix_to_quaternion, quaternion_to_matrix

KEYS = ("noise_scale", "rotation_jitter_deg")


@dataclasses.dataclass(frozen=True)
class DomainRandomisation:
    """Ranges of the per-reset design randomisation (module docstring).

    Attributes:
        noise_scale: (low, high) of the uniform factor on the axial noise coefficient,
            0 ≤ low ≤ high (dimensionless; (1, 1) = off).
        rotation_jitter_deg: largest rotation of a camera about its optical centre, degrees in
            [0, 30] (0 = off).
    """

    noise_scale: tuple[float, float] = (1.0, 1.0)
    rotation_jitter_deg: float = 0.0

    def __post_init__(self) -> None:
        scale = self.noise_scale
        if isinstance(scale, list):  # from YAML / JSON
            scale = tuple(scale)
            object.__setattr__(self, "noise_scale", scale)
        if not (
            isinstance(scale, tuple)
            and len(scale) == 2
            and all(_finite(v) for v in scale)
            and 0 <= scale[0] <= scale[1]
        ):
            raise ValueError(
                "randomisation.noise_scale must be [low, high] with 0 <= low <= high, "
                f"got {scale!r}"
            )
        jitter = self.rotation_jitter_deg
        if not (_finite(jitter) and 0 <= jitter <= 30):
            raise ValueError(
                f"randomisation.rotation_jitter_deg must be a number of degrees in [0, 30], "
                f"got {jitter!r}"
            )

    @classmethod
    def from_mapping(cls, settings: Mapping[str, Any] | None) -> DomainRandomisation:
        """Settings from a mapping (None = off); unknown keys are errors naming them."""
        if settings is None:
            return cls()
        if not isinstance(settings, Mapping):
            raise ValueError(
                f"randomisation must be a mapping with keys {list(KEYS)}, got {settings!r}"
            )
        unknown = sorted(set(settings) - set(KEYS))
        if unknown:
            raise ValueError(f"randomisation.{unknown[0]}: unknown key; allowed: {list(KEYS)}")
        return cls(**dict(settings))

    @property
    def active(self) -> bool:
        return self.noise_scale != (1.0, 1.0) or self.rotation_jitter_deg > 0

    def apply(self, design: Design, rng: np.random.Generator) -> Design:
        """A randomised copy of ``design``; draws 1 + 4·K numbers from ``rng`` (always the same
        count, so the stream after it does not depend on the ranges)."""
        low, high = self.noise_scale
        factor = low + (high - low) * rng.random()
        draws = rng.standard_normal((design.n_sensors, 3))
        angles = rng.uniform(0.0, math.radians(self.rotation_jitter_deg), design.n_sensors)
        sensors = []
        for sensor, axis, angle in zip(design.sensors, draws, angles, strict=True):
            rotation = quaternion_to_matrix(sensor.quaternion)
            if angle > 0:
                # Optical frame turned by the mounting error, expressed in the link frame.
                rotation = axis_angle_matrix(axis / np.linalg.norm(axis), float(angle)) @ rotation
            quaternion = tuple(float(v) for v in matrix_to_quaternion(rotation))
            sensors.append(dataclasses.replace(sensor, quaternion=quaternion))
        intrinsics = dataclasses.replace(
            design.intrinsics, axial_noise=design.intrinsics.axial_noise * float(factor)
        )
        return dataclasses.replace(design, sensors=tuple(sensors), intrinsics=intrinsics)


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
