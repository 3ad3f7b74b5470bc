"""Self-organising map team planner ([S] Alg. 1 and 2, with the decisions of SPEC §8).

Choices where [S] and the SPEC are silent:

* Regeneration keeps one randomly chosen waypoint per observed region across the whole team (fixed
  waypoints are preferred, since they stay anyway); a robot left empty restarts on a small circle
  around a node nobody observes.
* A robot whose path has a single free waypoint has no edges, so, like a fixed waypoint, that
  waypoint is copied and the copy adapted; otherwise the path could never grow again.
* A two-waypoint loop is one segment travelled twice and is tested once; an edge point wins only
  if it is closer than the nearest waypoint by more than ``Problem.observe_tol``.
* Zero-reward nodes are never presented (they are duplicated 0 times) and never chosen as the
  centre of a fresh path.
* Accepted paths stay a relative 1e-12 below the budget, far above round-off, so re-summing the
  cost in any order can never exceed the budget.
* Converged: the neighbours no longer move (f(sigma, 1) underflows to 0) and the network has not
  changed for ``patience`` epochs. Then no presentation can change it again except through the
  random keeper choice of regeneration, which in practice never mattered (see RESULTS.md).
"""

from __future__ import annotations

import dataclasses
import math
import time
from fractions import Fraction
from functools import reduce

import numpy as np

from agents.som import kernels
from agents.som.config import SOMConfig, neighbours_frozen
from agents.som.geometry import GeometryBackend, NumbaGeometry, Regions, Winner, make_backend
from agents.som.plan import Plan, path_cost
from agents.som.postopt import post_optimise
from agents.som.present_kernel import best_adaptation
from agents.som.problem import Credit, PathMode, Problem, Robot
from agents.som.restarts import best_of
from agents.som.results import Callback, EpochInfo, SOMResult


def duplication_counts(rewards: np.ndarray, divisor: float | None) -> np.ndarray:
    """How often each node is presented per epoch: round(w / divisor), at least 1 ([S] §4.3);
    0 for a zero reward. The default divisor is the GCD of the positive rewards."""
    rewards = np.asarray(rewards, dtype=float)
    positive = rewards > 0
    if not positive.any():
        return np.zeros(rewards.shape[0], dtype=np.int64)
    if divisor is None:
        fracs = [Fraction(float(w)).limit_denominator(1000) for w in rewards[positive]]
        if any(
            abs(float(f) - w) > 1e-9 * max(1.0, w)
            for f, w in zip(fracs, rewards[positive], strict=True)
        ):
            raise ValueError(
                "rewards have no common divisor with a denominator <= 1000; set "
                "SOMConfig.reward_divisor to the reward quantum to duplicate by"
            )
        lcm_den = reduce(math.lcm, (f.denominator for f in fracs))
        divisor = reduce(math.gcd, (int(f * lcm_den) for f in fracs)) / lcm_den
    counts = np.maximum(1, np.rint(rewards / divisor)).astype(np.int64)
    return np.where(positive, counts, 0)


class SOMPlanner:
    """The SOM planner. ``plan`` solves from scratch; ``replan`` adapts a previous plan."""

    def __init__(self, config: SOMConfig | None = None) -> None:
        self.config = config or SOMConfig()

    def plan(
        self,
        problem: Problem,
        callback: Callback | None = None,
        regions: Regions | None = None,
    ) -> SOMResult:
        """Plan from scratch. ``regions`` optionally replaces the regions the planner adapts
        towards (same count and order as the nodes, e.g. centroid points); the returned plan is
        always evaluated against the problem's own polygons. With ``restarts`` > 1 the best of
        the runs is returned; a callback then makes them run one after another here."""
        cfg = self.config
        if cfg.restarts == 1:
            return _plan_once(problem, cfg, callback, regions)
        t0 = time.perf_counter()
        configs = [
            dataclasses.replace(cfg, seed=cfg.seed + j, restarts=1) for j in range(cfg.restarts)
        ]
        workers = 1 if callback is not None else cfg.workers
        results = best_of(_plan_once, [(problem, c, callback, regions) for c in configs], workers)
        best = max(range(len(results)), key=lambda j: (results[j].plan.reward, -j))
        return dataclasses.replace(results[best], wall_time=time.perf_counter() - t0)

    def replan(
        self,
        problem: Problem,
        previous: Plan,
        sigma0: float,
        callback: Callback | None = None,
    ) -> SOMResult:
        """Online re-planning: start from ``previous`` paths on a new node set with a (lower)
        ``sigma0``. Fixed waypoints are moved to the new problem's start/end; free waypoints at
        the end of a path are dropped while a path exceeds its (possibly reduced) budget."""
        if not sigma0 > 0:
            raise ValueError(f"sigma0 must be > 0, got {sigma0!r}")
        if len(previous.paths) != problem.n_robots:
            raise ValueError(
                f"previous plan has {len(previous.paths)} paths, problem has "
                f"{problem.n_robots} robots"
            )
        run = _Run(problem, self.config, sigma0, None)
        return run.solve(run.network_from(previous.paths), callback)


def _plan_once(
    problem: Problem, cfg: SOMConfig, callback: Callback | None, regions: Regions | None
) -> SOMResult:
    """One planning run from scratch (module level so restarts can run in worker processes)."""
    run = _Run(problem, cfg, cfg.sigma0, regions)
    return run.solve(run.initial_network(), callback)


Network = tuple[list[np.ndarray], list[np.ndarray]]


class _Run:
    """State of one planning run: the network, the presentation list and the best plan."""

    def __init__(
        self, problem: Problem, cfg: SOMConfig, sigma0: float, regions: Regions | None
    ) -> None:
        self.problem = problem
        self.cfg = cfg
        self.sigma0 = sigma0
        self.rng = np.random.default_rng(cfg.seed)
        tol = problem.observe_tol
        eval_regions = Regions.from_polygons(problem.polygons)
        self.eval_geo = make_backend(cfg.geometry, eval_regions, tol)
        if regions is not None and len(regions) != problem.n_nodes:
            raise ValueError(f"regions has {len(regions)} entries, problem has {problem.n_nodes}")
        self.geo: GeometryBackend = (
            self.eval_geo if regions is None else make_backend(cfg.geometry, regions, tol)
        )
        self.path_credit = problem.credit is Credit.PATH
        self.rewards = problem.rewards
        self.robots = problem.robots
        self.closed = [r.mode.closed for r in problem.robots]
        # A relative margin far above round-off keeps accepted paths within budget however the
        # cost is later re-summed.
        self._speed_limit = [(r.speed, r.budget * (1.0 - 1e-12)) for r in problem.robots]
        # With the compiled geometry a presentation to the whole team is one kernel call.
        self._fused = isinstance(self.geo, NumbaGeometry)
        self._team = (
            np.array(self.closed, dtype=bool),
            np.array([s for s, _ in self._speed_limit], dtype=np.float64),
            np.array([lim for _, lim in self._speed_limit], dtype=np.float64),
        )
        self.eps = cfg.nudge if cfg.nudge is not None else 1e-4 * problem.extent
        counts = duplication_counts(self.rewards, cfg.reward_divisor)
        nodes = np.repeat(np.arange(problem.n_nodes), counts)
        # Virtual nodes (robot, which fixed end) are encoded as negative ids -(1 + v).
        self.virtual = [(i, e) for i, r in enumerate(self.robots) for e in range(r.mode.n_fixed)]
        self.presentations = np.concatenate([nodes, -1 - np.arange(len(self.virtual))])
        self.centres = np.array(
            [self.geo.regions.polygon(k).mean(axis=0) for k in range(problem.n_nodes)]
        )
        # Fresh paths start around nodes worth visiting; with every reward positive this is
        # every node, and the random draws are those of [S]'s planner.
        self.useful = np.flatnonzero(self.rewards > 0)
        if self.useful.size == 0:
            self.useful = np.arange(problem.n_nodes)

    # -- initial networks -------------------------------------------------------------------

    def _radius(self, robot: Robot) -> float:
        r = self.cfg.init_radius if self.cfg.init_radius is not None else 0.01 * self.problem.extent
        return min(r, robot.budget * robot.speed / (4.0 * (2.0 * math.pi + 1.0)))

    def fresh_path(self, i: int, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Initial path of robot i ([S] §4.2): floor(N / R) waypoints on a small circle around
        ``centre`` (or around the fixed start); a fixed start-and-end path starts as the straight
        segment between them."""
        robot = self.robots[i]
        m = max(1, self.problem.n_nodes // self.problem.n_robots)
        if robot.mode is PathMode.FIXED_START_END:
            t = np.linspace(0.0, 1.0, m + 2)[:, None]
            pts = (1 - t) * np.asarray(robot.start) + t * np.asarray(robot.end)
            fixed = np.zeros(m + 2, dtype=bool)
            fixed[[0, -1]] = True
            return pts, fixed
        if robot.mode is PathMode.FIXED_START:
            centre = np.asarray(robot.start)
        ang = 2 * np.pi * np.arange(m) / m
        circle = centre + self._radius(robot) * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        if robot.mode is PathMode.FIXED_START:
            pts = np.vstack([robot.start, circle])
            fixed = np.zeros(m + 1, dtype=bool)
            fixed[0] = True
            return pts, fixed
        return circle, np.zeros(m, dtype=bool)

    def initial_network(self) -> Network:
        n, r = self.useful.size, self.problem.n_robots
        picks = self.useful[self.rng.choice(n, size=r, replace=n < r)]
        out = [self.fresh_path(i, self.centres[k]) for i, k in enumerate(picks)]
        return [p for p, _ in out], [f for _, f in out]

    def network_from(self, paths: tuple[np.ndarray, ...]) -> Network:
        new_paths, new_fixed = [], []
        for i, (robot, old) in enumerate(zip(self.robots, paths, strict=True)):
            pts = np.array(old, dtype=float).reshape(-1, 2)
            n_fixed = robot.mode.n_fixed
            free = pts[1:-1] if n_fixed == 2 else pts[1:] if n_fixed == 1 else pts
            while True:
                cand = np.vstack([robot.fixed_points()[:1], free, robot.fixed_points()[1:]])
                if cand.shape[0] and path_cost(cand, robot.mode.closed, robot.speed) <= (
                    robot.budget
                ):
                    break
                if free.shape[0] == 0:
                    break
                free = free[:-1]
            if cand.shape[0] == 0:
                k = self.useful[self.rng.integers(self.useful.size)]
                cand, fixed = self.fresh_path(i, self.centres[k])
            else:
                fixed = np.zeros(cand.shape[0], dtype=bool)
                fixed[:1] = n_fixed >= 1
                if n_fixed == 2:
                    fixed[-1] = True
            new_paths.append(cand)
            new_fixed.append(fixed)
        return new_paths, new_fixed

    # -- one epoch ----------------------------------------------------------------------------

    def present(
        self, pid: int, paths: list[np.ndarray], fixed: list[np.ndarray], sigma: float
    ) -> bool:
        """Present one (possibly virtual) node; the feasible robot with the least used budget
        fraction after adaptation keeps its adapted path. Returns whether a robot took it."""
        if pid >= 0 and self._fused:
            s, e, o = self.geo.spans[pid]
            best, path, mask = best_adaptation(
                tuple(paths), tuple(fixed), *self._team, self.geo.regions.verts, s, e, o,
                self.eps, self.geo.tol, sigma, self.cfg.mu,
            )  # fmt: skip
            if best < 0:
                return False
            paths[best], fixed[best] = path, mask
            return True
        if pid < 0:
            i, end = self.virtual[-1 - pid]
            idx = 0 if end == 0 else paths[i].shape[0] - 1
            pt = (float(paths[i][idx, 0]), float(paths[i][idx, 1]))
            winners: list[tuple[int, Winner]] = [(i, (False, idx, *pt, *pt))]
        else:
            winner, closed, eps = self.geo.winner, self.closed, self.eps
            winners = [(i, winner(p, closed[i], pid, eps)) for i, p in enumerate(paths)]
        best_ratio = np.inf
        best_args = None
        for i, w in winners:
            args = (paths[i], fixed[i], self.closed[i], *w, sigma, self.cfg.mu)
            speed, limit = self._speed_limit[i]
            ratio = kernels.adapted_length(*args) / speed / limit
            if ratio <= 1.0 and ratio < best_ratio:
                best, best_ratio, best_args = i, ratio, args
        if best_args is None:
            return False
        paths[best], fixed[best], _ = kernels.adapt_path(*best_args)
        return True

    def regenerate(self, paths: list[np.ndarray], fixed: list[np.ndarray]) -> np.ndarray:
        """Keep fixed waypoints and one random waypoint per observed region (team-wide); robots
        left without waypoints restart on a circle around an unobserved node. Returns the (N,)
        (N,) mask of nodes the team observes afterwards (judged on the problem's polygons)."""
        sizes = [p.shape[0] for p in paths]
        allp = np.concatenate(paths)
        allf = np.concatenate(fixed)
        cov = self.geo.coverage(allp)
        key = self.rng.random(allp.shape[0])
        key[allf] = 2.0  # fixed waypoints are kept anyway, so let them represent their regions
        has = cov.any(axis=0)
        keep = allf.copy()
        keep[np.where(cov, key[:, None], -1.0).argmax(axis=0)[has]] = True
        bounds = np.cumsum([0, *sizes])
        restarted = False
        for i in range(len(paths)):
            sel = keep[bounds[i] : bounds[i + 1]]
            paths[i] = paths[i][sel]
            fixed[i] = fixed[i][sel]
            if paths[i].shape[0] == 0:
                pool = np.setdiff1d(self.useful, np.flatnonzero(has))
                k = self.rng.choice(pool) if pool.size else self.rng.choice(self.useful)
                paths[i], fixed[i] = self.fresh_path(i, self.centres[k])
                restarted = True
        if self.geo is self.eval_geo and not restarted and not self.path_credit:
            return cov[keep].any(axis=0)
        return self.observed(paths)

    def observed(self, paths: list[np.ndarray]) -> np.ndarray:
        """(N,) mask of the nodes the team observes, by the problem's credit rule."""
        if self.path_credit:
            pairs = zip(paths, self.closed, strict=True)
            return np.any([self.eval_geo.path_coverage(p, c) for p, c in pairs], axis=0)
        return self.eval_geo.coverage(np.concatenate(paths)).any(axis=0)

    # -- Alg. 1 -------------------------------------------------------------------------------

    def solve(self, network: Network, callback: Callback | None) -> SOMResult:
        cfg = self.cfg
        t0 = time.perf_counter()
        paths, fixed = network
        for i, p in enumerate(paths):
            if path_cost(p, self.closed[i], self.robots[i].speed) > self.robots[i].budget:
                raise RuntimeError(f"initial path of robot {i} exceeds its budget")
        seen = self.observed(paths)
        best_reward = float(self.rewards[seen].sum())
        best_paths = [p.copy() for p in paths]
        best_epoch = 0
        limit = math.ceil(1.0 / cfg.delta) - 1  # f = 0 from epoch 1/delta on: nothing moves
        if cfg.max_epochs is not None:
            limit = min(limit, cfg.max_epochs)
        sigma = self.sigma0
        best_hist: list[float] = []
        cur_hist: list[float] = []
        still = 0
        reason = "max_epochs"
        converged_epoch = None
        epoch = 0
        for epoch in range(1, limit + 1):
            before = [p.copy() for p in paths]
            for pid in self.rng.permutation(self.presentations):
                self.present(int(pid), paths, fixed, sigma)
            seen = self.regenerate(paths, fixed)
            reward = float(self.rewards[seen].sum())
            if reward > best_reward:
                best_reward, best_paths, best_epoch = reward, [p.copy() for p in paths], epoch
            best_hist.append(best_reward)
            cur_hist.append(reward)
            elapsed = time.perf_counter() - t0
            stop = (
                callback(EpochInfo(epoch, sigma, reward, best_reward, elapsed))
                if callback
                else None
            )
            frozen = neighbours_frozen(sigma)
            unchanged = all(
                a.shape == b.shape and np.array_equal(a, b)
                for a, b in zip(before, paths, strict=True)
            )
            still = still + 1 if (frozen and unchanged) else 0
            sigma *= 1.0 - epoch * cfg.delta
            if still >= cfg.patience and converged_epoch is None:
                converged_epoch = epoch
            if converged_epoch is not None and cfg.stop_on_convergence:
                reason = "converged"
                break
            if stop:
                reason = "callback"
                break
            if cfg.time_limit is not None and elapsed >= cfg.time_limit:
                reason = "time_limit"
                break
        plan = Plan.evaluate(self.problem, best_paths, self.eval_geo)
        if not math.isclose(plan.reward, best_reward, rel_tol=0, abs_tol=1e-9):
            raise RuntimeError(f"tracked reward {best_reward} != recomputed {plan.reward}")
        if cfg.post_opt is not None:
            improved = post_optimise(
                self.problem, best_paths, self.eval_geo, self.eps, cfg.post_opt, cfg.seed
            )
            better = Plan.evaluate(self.problem, improved, self.eval_geo)
            # Path credit can lose regions a reordered path no longer passes through.
            if better.reward >= plan.reward:
                plan = better
        if not plan.is_feasible(self.problem):
            raise RuntimeError(f"best plan is infeasible: {plan.violations(self.problem)}")
        return SOMResult(
            plan=plan,
            best_history=tuple(best_hist),
            reward_history=tuple(cur_hist),
            epochs=epoch,
            best_epoch=best_epoch,
            converged_epoch=converged_epoch,
            stop_reason=reason,
            wall_time=time.perf_counter() - t0,
            som_reward=best_reward,
            seed=cfg.seed,
        )
