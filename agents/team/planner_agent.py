"""The SOM team agent of [S] §7.1 and the offline full-information reference.

Every ``replan_every`` steps (15 m at 1 m per step) the agent builds a SOM problem from the
team's known regions (primary parts not yet observed and unexplored exploration goals), one
robot per team member with an open path from its current position (``fixed_start``) and a
budget of ``min(horizon, remaining budget)``, and plans. The first plan starts from the
planner's arbitrary initial paths with ``first_sigma0`` (4); later ones either adapt the
previous paths, cut to what is still ahead of each robot (``adapt``, [S]'s choice, with
``sigma0`` = 2) or plan from scratch again with ``sigma0`` (the restart variant). Between plans
each robot walks its path: to the next waypoint when it is within a step, else a step along the
segment towards it, so that an observation falls on every waypoint. The offline reference
(``full_information``) plans once at the start over every ground-truth part, as if the whole
cloud were known in advance, and then only walks.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from agents.som import Node, PathMode, Plan, Problem, Robot, SOMConfig, SOMPlanner, freeze_epoch
from envs.team.world import TeamWorld

__all__ = ["FAST_REPLAN_DELTA", "PlanRecord", "SOMTeamAgent", "TeamPlannerConfig"]

FAST_REPLAN_DELTA = 0.004  # [S] §7.2.4: re-plans in 3 s instead of 12 s, no significant loss


@dataclass(frozen=True)
class TeamPlannerConfig:
    """horizon: planning horizon (m; ``None``: each robot's whole remaining budget).
    replan_every: steps between plans. first_sigma0: sigma0 of the first plan; sigma0: of the
    later ones. delta: SOM decay. replan_delta: decay of the re-plans (``None``: ``delta``, as
    in [S]'s experiments); [S] §7.2.4 re-plans with delta = 0.004 in a quarter of the time of
    0.002 and finds no significant loss when adapting. replan_max_epochs: anytime cap on the
    epochs of a re-plan, which then returns its best plan so far (``None``: run to the SOM's
    convergence test, the default); [S] §5 notes the SOM is anytime and that only winners move
    once f(sigma, 1) = 0 (epoch 62 from sigma0 = 2 at delta = 0.002). adapt: re-plans adapt the
    previous paths (else restart).
    full_information: plan once over all ground-truth parts (the offline reference).
    seed: seeds every plan (plan k uses seed * 1000 + k)."""

    horizon: float | None = None
    replan_every: int = 15
    first_sigma0: float = 4.0
    sigma0: float = 2.0
    delta: float = 0.002
    replan_delta: float | None = None
    replan_max_epochs: int | None = None
    adapt: bool = True
    full_information: bool = False
    seed: int = 0

    def __post_init__(self) -> None:
        if self.horizon is not None and not (math.isfinite(self.horizon) and self.horizon > 0):
            raise ValueError(
                f"TeamPlannerConfig.horizon must be None or finite and > 0, got {self.horizon!r}"
            )
        if not isinstance(self.replan_every, int) or self.replan_every < 1:
            raise ValueError(
                f"TeamPlannerConfig.replan_every must be an integer >= 1, got {self.replan_every!r}"
            )
        # SOMConfig validates sigma0 and delta; build one now so errors surface at construction.
        SOMConfig(sigma0=self.first_sigma0, delta=self.delta)
        SOMConfig(
            sigma0=self.sigma0, delta=self.delta_of_replans, max_epochs=self.replan_max_epochs
        )

    @classmethod
    def fast_replan(cls, **overrides: object) -> TeamPlannerConfig:
        """[S] §7.2.4's cheaper re-plan as a preset: re-plans at delta = 0.004 (the first plan keeps
        ``delta``), each stopped with its best plan at the epoch its neighbourhood freezes
        (:func:`agents.som.freeze_epoch`, 43 epochs from sigma0 = 2), after which only winners
        would move. ``overrides`` are the other fields (``replan_delta`` included)."""
        if "replan_max_epochs" in overrides:
            raise TypeError("fast_replan() sets replan_max_epochs to the freeze epoch itself")
        base = cls(**overrides)  # type: ignore[arg-type]
        replan_delta = base.replan_delta if base.replan_delta is not None else FAST_REPLAN_DELTA
        cap = freeze_epoch(base.sigma0, replan_delta)
        return dataclasses.replace(base, replan_delta=replan_delta, replan_max_epochs=cap)

    @property
    def delta_of_replans(self) -> float:
        return self.delta if self.replan_delta is None else self.replan_delta


@dataclass(frozen=True)
class PlanRecord:
    """One planning round: the step it ran at, wall time (s), epochs, the plan's predicted
    reward and the planned paths (R arrays (M, 2), starting at the robots' positions)."""

    step: int
    wall_time: float
    epochs: int
    reward: float
    paths: tuple[NDArray[np.float64], ...]


@dataclass
class SOMTeamAgent:
    """Centralised SOM planner for a :class:`envs.team.world.TeamWorld`."""

    config: TeamPlannerConfig = field(default_factory=TeamPlannerConfig)

    def __post_init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.records: list[PlanRecord] = []
        self._ahead: list[NDArray[np.float64]] = []
        self._plan: Plan | None = None
        self._problem: Problem | None = None

    # -- planning --------------------------------------------------------------------------

    def problem(self, world: TeamWorld) -> Problem | None:
        """The SOM problem of the world's current state (``None`` when nothing is left)."""
        cfg = self.config
        regions = (
            [r for r, seen in zip(world.truth, world.truth_observed, strict=True) if not seen]
            if cfg.full_information
            else world.regions()
        )
        if not regions:
            return None
        horizon = math.inf if cfg.horizon is None else cfg.horizon
        robots = tuple(
            Robot(1.0, max(min(horizon, float(b)), 1e-6), PathMode.FIXED_START, tuple(p))
            for p, b in zip(world.positions, world.budgets, strict=True)
        )
        return Problem(
            robots, tuple(Node(r.polygon, r.reward) for r in regions), world.config.bounds
        )

    def som_planner(self, first: bool, k: int) -> SOMPlanner:
        """Plan k's SOM: the first plan at ``first_sigma0`` and ``delta``, re-plans at
        ``sigma0``, ``delta_of_replans`` and ``replan_max_epochs``."""
        cfg = self.config
        seed = cfg.seed * 1000 + k
        if first:
            return SOMPlanner(SOMConfig(sigma0=cfg.first_sigma0, delta=cfg.delta, seed=seed))
        return SOMPlanner(
            SOMConfig(
                sigma0=cfg.sigma0,
                delta=cfg.delta_of_replans,
                max_epochs=cfg.replan_max_epochs,
                seed=seed,
            )
        )

    def plan(self, world: TeamWorld) -> PlanRecord | None:
        """Plan (or re-plan) from the world's state and start walking the new paths."""
        cfg = self.config
        problem = self.problem(world)
        k = len(self.records)
        if problem is None:
            self._ahead = [np.zeros((0, 2)) for _ in range(world.config.n_robots)]
            return None
        t0 = time.perf_counter()
        if self._plan is None or not cfg.adapt:
            result = self.som_planner(self._plan is None, k).plan(problem)
        else:
            previous = Plan.evaluate(problem, self.remaining_paths(world))
            result = self.som_planner(False, k).replan(problem, previous, cfg.sigma0)
        wall = time.perf_counter() - t0
        self._plan, self._problem = result.plan, problem
        self._ahead = [p[1:].copy() for p in result.plan.paths]
        rec = PlanRecord(world.steps, wall, result.epochs, result.plan.reward, result.plan.paths)
        self.records.append(rec)
        return rec

    def remaining_paths(self, world: TeamWorld) -> list[NDArray[np.float64]]:
        """Each robot's position followed by the waypoints still ahead of it."""
        return [np.vstack([p, a]) for p, a in zip(world.positions, self._ahead, strict=True)]

    # -- acting ----------------------------------------------------------------------------

    def due(self, world: TeamWorld) -> bool:
        if self._plan is None and not self.records:
            return True
        if self.config.full_information:
            return False
        return world.steps % self.config.replan_every == 0

    def act(self, world: TeamWorld) -> dict[int, NDArray[np.float64]]:
        """Waypoints of the live robots for the next step (re-planning first when due)."""
        if self.due(world):
            self.plan(world)
        step = world.config.step
        out = {}
        for i in np.flatnonzero(world.alive):
            pos, ahead = world.positions[i], self._ahead[i]
            while len(ahead) and np.hypot(*(ahead[0] - pos)) <= 1e-9:
                ahead = ahead[1:]
            if not len(ahead):
                self._ahead[i] = ahead
                continue
            delta = ahead[0] - pos
            dist = float(np.hypot(*delta))
            if dist <= step:
                out[int(i)], ahead = ahead[0].copy(), ahead[1:]
            else:
                out[int(i)] = pos + delta * (step / dist)
            self._ahead[i] = ahead
        return out
