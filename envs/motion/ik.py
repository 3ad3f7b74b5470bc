"""Numerical inverse kinematics on described limb chains: damped least squares, limits enforced.

Each limb's contact point is driven to a world target with the base pose held fixed; limbs are
independent chains, so all of them iterate together on one forward-kinematics call per step::

    dq = J^T (J J^T + lambda^2 I)^-1 e  (+ (I - J^+ J) k (q_rest - q) on redundant chains)

with e the (3,) position error, steps capped at ``max_step`` rad and joints clamped into their
URDF limits after every step. A target left further than ``tolerance`` from the contact point
raises :class:`IKError` (or is flagged in :attr:`IKResult.errors` with ``strict=False``): an
unreachable target is never returned as if it had been reached.

Why not ``pybullet.calculateInverseKinematics``: measured by ``python -m
experiments.bench.bench_ik`` (random targets, zero-posture start, pybullet_data quadrupeds), one
call with the URDF limits (its null-space form) reaches 1 mm on 30 % of aliengo's targets and
5 % of laikago's and mini_cheetah's, 20 chained calls no better; without limits it needs
repeated calls to converge and may leave the limits; it reports no residual. This solver
reached all of them (about 15 ms a cold solve, a few ms warm-started along a motion).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from envs.geometry import as_finite_array
from envs.motion.chains import LimbChain, limb_chains
from envs.robot import Robot
from envs.robots.description import Limb


class IKError(ValueError):
    """A target could not be reached within tolerance (the message names limbs and residuals)."""


@dataclass(frozen=True)
class IKResult:
    """Joint angles (J,) in ``robot.joint_names`` order and each limb's residual (m)."""

    joint_angles: NDArray[np.float64]
    errors: Mapping[str, float]
    tolerance: float

    @property
    def reached(self) -> bool:
        return all(e <= self.tolerance for e in self.errors.values())


@dataclass(frozen=True)
class IKSettings:
    """Solver settings (metres, radians).

    Attributes:
        tolerance: largest accepted distance from contact point to target.
        damping: lambda of the damped pseudo-inverse (m); larger is steadier near singularities.
        max_iterations: steps per solve.
        max_step: largest joint change per step (rad or m).
        rest_gain: pull of redundant chains towards the rest posture (per step, 0..1).
    """

    tolerance: float = 1e-3
    damping: float = 0.02
    max_iterations: int = 100
    max_step: float = 0.3
    rest_gain: float = 0.1

    def __post_init__(self) -> None:
        for name in ("tolerance", "damping", "max_step"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"IKSettings.{name} must be a finite number > 0, got {value!r}")
        if not 0 <= self.rest_gain <= 1:
            raise ValueError(f"IKSettings.rest_gain must be in [0, 1], got {self.rest_gain!r}")
        if self.max_iterations < 1:
            raise ValueError("IKSettings.max_iterations must be >= 1")


class LimbIK:
    """Damped-least-squares IK for the limbs of one robot (uses and changes its configuration).

    Parameters
    ----------
    robot:
        The loaded robot; its configuration is left at the last solution.
    limbs:
        Described limbs (joints root to tip, end-effector link, contact point).
    settings:
        Solver settings.
    rest:
        (J,) posture redundant chains are pulled towards; the seed of each solve if ``None``.
    """

    def __init__(
        self,
        robot: Robot,
        limbs: Sequence[Limb],
        settings: IKSettings | None = None,
        rest: ArrayLike | None = None,
    ) -> None:
        self.robot = robot
        self.chains: dict[str, LimbChain] = {c.name: c for c in limb_chains(robot, limbs)}
        self.settings = settings or IKSettings()
        n = len(robot.joint_names)
        self.rest = None if rest is None else as_finite_array(rest, (n,), "rest")

    def clamp(self, joint_angles: ArrayLike) -> NDArray[np.float64]:
        """(J,) angles with every limb joint clamped into its limits."""
        q = np.array(joint_angles, dtype=np.float64)
        for chain in self.chains.values():
            q[chain.columns] = np.clip(q[chain.columns], chain.lower, chain.upper)
        return q

    def contact_positions(self) -> dict[str, NDArray[np.float64]]:
        """World contact points (3,) of every limb at the robot's current configuration."""
        return {name: c.contact_position(self.robot) for name, c in self.chains.items()}

    def solve(
        self,
        base_position: ArrayLike,
        base_quaternion: ArrayLike,
        targets: Mapping[str, ArrayLike],
        seed: ArrayLike,
        strict: bool = True,
    ) -> IKResult:
        """Joint angles putting each named limb's contact point at its world target (3,).

        Joints of limbs not in ``targets`` keep their ``seed`` values. ``strict`` raises
        :class:`IKError` when a residual exceeds the tolerance; otherwise see ``errors``.
        """
        unknown = sorted(set(targets) - set(self.chains))
        if unknown:
            raise ValueError(f"unknown limbs {unknown}; limbs: {sorted(self.chains)}")
        s = self.settings
        n = len(self.robot.joint_names)
        q = self.clamp(as_finite_array(seed, (n,), "seed"))
        rest = q.copy() if self.rest is None else self.rest
        goal = {k: as_finite_array(v, (3,), f"targets[{k!r}]") for k, v in targets.items()}
        chains = [self.chains[k] for k in goal]
        self.robot.set_configuration(base_position, base_quaternion, q)
        errors: dict[str, float] = {}
        damping = s.damping**2 * np.eye(3)
        for iteration in range(s.max_iterations + 1):
            poses = self.robot.link_poses()
            steps = []
            for chain in chains:
                point, jac = chain.jacobian(poses)
                error = goal[chain.name] - point
                errors[chain.name] = float(np.linalg.norm(error))
                steps.append((chain, jac, error))
            converged = all(e <= 0.1 * s.tolerance for e in errors.values())
            if converged or iteration == s.max_iterations:
                break
            for chain, jac, error in steps:
                joints = q[chain.columns]
                dq = self._step(jac, error, rest[chain.columns] - joints, damping)
                # Joints pinned at a limit that the step pushes further out leave the solve, so
                # the others take up the motion instead of stalling against the clamp.
                pinned = ((joints <= chain.lower) & (dq < 0)) | ((joints >= chain.upper) & (dq > 0))
                if np.any(pinned):
                    dq = self._step(jac * ~pinned, error, rest[chain.columns] - joints, damping)
                    dq[pinned] = 0.0
                largest = np.max(np.abs(dq))
                if largest > s.max_step:
                    dq *= s.max_step / largest
                q[chain.columns] = np.clip(joints + dq, chain.lower, chain.upper)
            self.robot.set_configuration(joint_angles=q)
        result = IKResult(q, dict(errors), s.tolerance)
        if strict and not result.reached:
            raise IKError(self.describe_failure(result, goal))
        return result

    def _step(
        self,
        jac: NDArray[np.float64],
        error: NDArray[np.float64],
        to_rest: NDArray[np.float64],
        damping: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Damped least-squares step (n,); redundant chains move towards rest in the null space."""
        inverse = jac.T @ np.linalg.inv(jac @ jac.T + damping)
        dq = inverse @ error
        if jac.shape[1] > 3:
            dq += (np.eye(jac.shape[1]) - inverse @ jac) @ (self.settings.rest_gain * to_rest)
        return dq

    def describe_failure(self, result: IKResult, goal: Mapping[str, NDArray[np.float64]]) -> str:
        missed = [
            f"{name}: target {np.round(goal[name], 4).tolist()} missed by {err * 1000:.1f} mm"
            for name, err in result.errors.items()
            if err > result.tolerance
        ]
        return (
            f"unreachable within {result.tolerance * 1000:g} mm (joint limits enforced): "
            + "; ".join(missed)
        )
