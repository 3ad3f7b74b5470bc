"""Local search on a converged SOM plan: tour reordering, re-projection, insertion, exchange.

The team state is each robot's waypoint array (M_i, 2) in world coordinates; fixed waypoints
(the robot's start and end) never move. A region counts as observed when a waypoint lies in it
(``GeometryBackend.coverage``); a waypoint's *own* regions are those of positive reward that no
other waypoint of the team observes. Every accepted move keeps each path within its robot's
length limit (budget x speed, less the planner's relative 1e-12 margin) and improves the team
lexicographically: a higher reward, or the same reward and a shorter total length. The search
therefore ends, and the final plan is never worse than the one it started from.
"""

from __future__ import annotations

import time

import numpy as np
import shapely

from agents.som import kernels, tour_kernels
from agents.som.config import PostOptConfig
from agents.som.geometry import GeometryBackend
from agents.som.problem import Problem


class _Team:
    """Paths of the team and the coverage bookkeeping the moves need."""

    def __init__(
        self, problem: Problem, paths: list[np.ndarray], geo: GeometryBackend, eps: float
    ) -> None:
        self.geo = geo
        self.regions = geo.regions
        self.eps = eps
        self.tol = problem.observe_tol
        self.rewards = problem.rewards
        self.robots = problem.robots
        self.closed = [r.mode.closed for r in problem.robots]
        self.n_fixed = [r.mode.n_fixed for r in problem.robots]
        self.limits = [r.budget * r.speed * (1.0 - 1e-12) for r in problem.robots]
        self.paths = [np.array(p, dtype=float).reshape(-1, 2) for p in paths]
        self.refresh()

    # -- bookkeeping ---------------------------------------------------------------------------

    def refresh(self) -> None:
        """Recompute coverage after a change: ``cov[i]`` (M_i, N), ``counts`` (N,), ``seen``."""
        self.cov = [self.geo.coverage(p) for p in self.paths]
        self.counts = np.sum([c.sum(axis=0) for c in self.cov], axis=0)
        self.seen = self.counts > 0

    def length(self, i: int, path: np.ndarray | None = None) -> float:
        p = self.paths[i] if path is None else path
        return kernels.path_length(np.ascontiguousarray(p), self.closed[i])

    @property
    def reward(self) -> float:
        return float(self.rewards[self.seen].sum())

    def score(self) -> tuple[float, float]:
        return self.reward, -sum(self.length(i) for i in range(len(self.paths)))

    def is_free(self, i: int, j: int) -> bool:
        """Whether waypoint j of robot i may move (it is not the fixed start or end)."""
        m = self.paths[i].shape[0]
        return not ((self.n_fixed[i] >= 1 and j == 0) or (self.n_fixed[i] == 2 and j == m - 1))

    def removable(self, i: int, j: int) -> bool:
        """Free, and the path keeps a waypoint (a free path never becomes empty)."""
        return self.is_free(i, j) and self.paths[i].shape[0] > 1

    def own(self, i: int, j: int) -> np.ndarray:
        """Region ids only waypoint j of robot i observes, with positive reward."""
        return np.flatnonzero(self.cov[i][j] & (self.counts == 1) & (self.rewards > 0))

    def ends_free(self, i: int) -> tuple[bool, bool]:
        if self.closed[i]:
            return False, False
        return self.n_fixed[i] == 0, self.n_fixed[i] < 2

    def insertions(
        self, i: int, candidates: np.ndarray, path: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cheapest insertion of each candidate region into robot i's path (or ``path``)."""
        r = self.regions
        p = np.ascontiguousarray(self.paths[i] if path is None else path)
        fs, fe = self.ends_free(i)
        return tour_kernels.best_insertions(
            p, self.closed[i], fs, fe, r.verts, r.offsets, r.orient, candidates, self.eps
        )

    def neighbours(self, i: int, j: int) -> tuple[np.ndarray | None, np.ndarray | None]:
        p = self.paths[i]
        m = p.shape[0]
        if self.closed[i]:
            return (p[j - 1], p[(j + 1) % m]) if m > 1 else (None, None)
        return (p[j - 1] if j > 0 else None, p[j + 1] if j < m - 1 else None)

    def removal_saving(self, i: int, j: int) -> float:
        """Length saved by deleting waypoint j of robot i."""
        p = self.paths[i]
        return self.length(i) - self.length(i, np.delete(p, j, axis=0))

    def try_set(self, i: int, path: np.ndarray) -> bool:
        """Replace robot i's path if it is within the limit and the team improves."""
        if self.length(i, path) > self.limits[i]:
            return False
        old_path, old_score = self.paths[i], self.score()
        self.paths[i] = path
        self.refresh()
        new = self.score()
        if new[0] > old_score[0] or (new[0] == old_score[0] and new[1] > old_score[1] + self.tol):
            return True
        self.paths[i] = old_path
        self.refresh()
        return False

    # -- moves ---------------------------------------------------------------------------------

    def reorder(self, i: int, two_opt: bool, or_opt: bool) -> bool:
        """2-opt / Or-opt on robot i's waypoint order (same points, so the same reward)."""
        p = self.paths[i]
        m = p.shape[0]
        if m < 3:
            return False
        n = m if self.closed[i] else m + 1
        dist = np.zeros((n, n))
        dist[:m, :m] = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
        locked = np.zeros((n, n), dtype=bool)
        if not self.closed[i]:  # node m is the dummy closing the open path
            ends = [0] if self.n_fixed[i] >= 1 else []
            ends += [m - 1] if self.n_fixed[i] == 2 else []
            for j in ends:
                locked[m, j] = locked[j, m] = True
        cycle = tour_kernels.improve_cycle(
            dist, locked, np.arange(n), two_opt, or_opt, self.tol, 100
        )
        if not self.closed[i]:
            at = int(np.flatnonzero(cycle == m)[0])
            cycle = np.concatenate([cycle[at + 1 :], cycle[:at]])
            if self.n_fixed[i] >= 1 and cycle[0] != 0:
                cycle = cycle[::-1]
        return self.try_set(i, p[cycle])

    def reproject(self, i: int) -> bool:
        """Move each free waypoint to the cheapest point of a region it alone observes, keeping
        all its own regions; drop waypoints that observe nothing on their own."""
        changed = False
        j = 0
        while j < self.paths[i].shape[0]:
            if not self.is_free(i, j):
                j += 1
                continue
            own = self.own(i, j)
            if (
                own.size == 0
                and self.removable(i, j)
                and self.try_set(i, np.delete(self.paths[i], j, axis=0))
            ):
                changed = True
                continue
            a, b = self.neighbours(i, j)
            if a is None and b is None:
                j += 1
                continue
            for ring in self._targets(own, self.paths[i][j]):
                z = _cheapest_point(ring, a, b, self.eps)
                if not self.geo.coverage(z[None, :])[0][own].all():
                    continue
                cand = self.paths[i].copy()
                cand[j] = z
                if self.try_set(i, cand):
                    changed = True
                    break
            j += 1
        return changed

    def _targets(self, own: np.ndarray, here: np.ndarray) -> list[np.ndarray]:
        """Rings (V, 2) a waypoint observing regions ``own`` may move within: their common part
        when it is one polygon piece (the piece holding the waypoint), then each region alone
        (the move is kept only if the new point still observes all of them)."""
        rings = [self.regions.polygon(int(k)) for k in own]
        if len(rings) < 2 or any(r.shape[0] < 3 for r in rings):
            return rings
        common = shapely.intersection_all([shapely.Polygon(r) for r in rings])
        pieces = [g for g in getattr(common, "geoms", [common]) if g.geom_type == "Polygon"]
        pieces = [g for g in pieces if g.area > 0]
        if not pieces:
            return rings
        piece = min(pieces, key=lambda g: g.distance(shapely.Point(here)))
        return [np.asarray(piece.exterior.coords)[:-1], *rings]

    def insert(self) -> bool:
        """Insert unobserved regions while some fits, best reward per extra length first (the
        reward of every unobserved region the inserted point observes)."""
        changed = False
        refused: set[tuple[int, int]] = set()
        while True:
            cand = np.flatnonzero(~self.seen & (self.rewards > 0))
            if cand.size == 0:
                return changed
            best = None
            new = np.where(self.seen, 0.0, self.rewards)
            for i in range(len(self.paths)):
                pos, pts, extra = self.insertions(i, cand)
                room = self.limits[i] - self.length(i)
                fits = np.flatnonzero(extra <= room)
                # The point may observe other unobserved regions too (overlaps): count them.
                gains = self.geo.coverage(pts[fits]) @ new if fits.size else []
                for t, gain in zip(fits, gains, strict=True):
                    k = int(cand[t])
                    if (i, k) in refused:
                        continue
                    ratio = max(gain, self.rewards[k]) / max(extra[t], self.tol)
                    if best is None or ratio > best[0]:
                        best = (ratio, i, k, int(pos[t]), pts[t])
            if best is None:
                return changed
            _, i, k, pos, z = best
            ok = self.try_set(i, np.insert(self.paths[i], pos, z, axis=0))
            changed |= ok
            if not (ok and self.seen[k]):
                refused.add((i, k))

    def relocate(self) -> bool:
        """Move a waypoint with a single own region to another robot where it costs less."""
        changed = False
        for i in range(len(self.paths)):
            j = 0
            while j < self.paths[i].shape[0]:
                own = self.own(i, j) if self.removable(i, j) else np.array([], dtype=np.int64)
                if own.size != 1:
                    j += 1
                    continue
                saving = self.removal_saving(i, j)
                moved = False
                for i2 in range(len(self.paths)):
                    if i2 == i:
                        continue
                    pos, pts, extra = self.insertions(i2, own)
                    if extra[0] >= saving - self.tol:
                        continue
                    if self.length(i2) + extra[0] > self.limits[i2]:
                        continue
                    moved = self._move(i, j, i2, int(pos[0]), pts[0])
                    if moved:
                        break
                changed |= moved
                j += 0 if moved else 1
        return changed

    def _move(self, i: int, j: int, i2: int, pos: int, z: np.ndarray) -> bool:
        """Delete waypoint j of robot i and insert z at ``pos`` in robot i2, if that improves."""
        old = [p.copy() for p in self.paths]
        old_score = self.score()
        self.paths[i] = np.delete(self.paths[i], j, axis=0)
        self.paths[i2] = np.insert(self.paths[i2], pos, z, axis=0)
        self.refresh()
        new = self.score()
        ok = self.length(i2) <= self.limits[i2] and (
            new[0] > old_score[0] or (new[0] == old_score[0] and new[1] > old_score[1] + self.tol)
        )
        if not ok:
            self.paths = old
            self.refresh()
        return ok

    def replace(self) -> bool:
        """Swap a waypoint for an unobserved region of at least its own reward that fits once it
        is gone (equal reward only when the path gets shorter)."""
        changed = False
        for i in range(len(self.paths)):
            j = 0
            full = None
            while j < self.paths[i].shape[0]:
                if not self.removable(i, j):
                    j += 1
                    continue
                own_reward = float(self.rewards[self.own(i, j)].sum())
                cand = np.flatnonzero(~self.seen & (self.rewards >= max(own_reward, 1e-300)))
                if cand.size == 0:
                    j += 1
                    continue
                if full is None or full[0] is not self.paths[i]:
                    unseen = np.flatnonzero(~self.seen & (self.rewards > 0))
                    full = (self.paths[i], unseen, *self.insertions(i, unseen))
                pos, pts, extra = self._insertions_without(i, j, cand, full)
                short = np.delete(self.paths[i], j, axis=0)
                new_len = self.length(i, short) + extra
                ok = new_len <= self.limits[i]
                gain = self.rewards[cand] - own_reward
                ok &= (gain > 0) | (new_len < self.length(i) - self.tol)
                done = False
                for t in np.lexsort((new_len, -gain))[:4]:
                    if ok[t] and self.try_set(i, np.insert(short, pos[t], pts[t], axis=0)):
                        done = changed = True
                        break
                j += 0 if done else 1
        return changed

    def _insertions_without(
        self, i: int, j: int, cand: np.ndarray, full: tuple
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cheapest insertion of each candidate into robot i's path without waypoint j: the best
        of the new gap left by j and the full path's best insertion where that does not touch j
        (positions of the shortened path)."""
        p = self.paths[i]
        m = p.shape[0]
        a, b = self.neighbours(i, j)
        r = self.regions
        if a is None and b is None:
            return self.insertions(i, cand, np.delete(p, j, axis=0))
        one = a if b is None else b if a is None else None
        gx = a if a is not None else b
        hx = b if (a is not None and b is not None) else gx
        gp, ge = tour_kernels.gap_insertions(
            gx[0], gx[1], hx[0], hx[1], one is None, r.verts, r.offsets, r.orient, cand, self.eps
        )
        gap_pos = j if a is not None else 0
        _, unseen, fpos, fpts, fextra = full
        idx = np.searchsorted(unseen, cand)
        fpos, fpts, fextra = fpos[idx], fpts[idx], fextra[idx]
        touches = (fpos == j) | (fpos == j + 1) | (self.closed[i] & (j == 0) & (fpos == m))
        use_full = ~touches & (fextra < ge)
        pos = np.where(use_full, np.where(fpos <= j, fpos, fpos - 1), gap_pos)
        pts = np.where(use_full[:, None], fpts, gp)
        return pos, pts, np.where(use_full, fextra, ge)

    def perturb(self, rng: np.random.Generator) -> None:
        """Delete a random run of free waypoints from a random robot (the kick of the iterated
        local search; the path keeps at least one waypoint)."""
        i = int(rng.integers(len(self.paths)))
        free = [j for j in range(self.paths[i].shape[0]) if self.is_free(i, j)]
        if len(free) <= 1:
            return
        run = int(rng.integers(1, max(2, len(free) // 4) + 1))
        run = min(run, len(free) - (0 if self.n_fixed[i] else 1))
        at = int(rng.integers(len(free) - run + 1))
        self.paths[i] = np.delete(self.paths[i], free[at : at + run], axis=0)
        self.refresh()


def _cheapest_point(
    ring: np.ndarray, a: np.ndarray | None, b: np.ndarray | None, eps: float
) -> np.ndarray:
    """Point of the region ``ring`` (V, 2) (a polygon or a single point) cheapest between the
    neighbours a and b (either may be missing at a free end), nudged eps inside."""
    a, b = (a, b) if a is not None else (b, a)
    assert a is not None
    v = np.ascontiguousarray(ring, dtype=float)
    n = v.shape[0]
    if b is None:
        x, y, _ = kernels.region_nearest(a[0], a[1], v, 0, n)
    else:
        x, y, _ = tour_kernels.best_point(a[0], a[1], b[0], b[1], v, 0, n)
    if n < 3:
        return np.array([x, y])
    x2, y2 = v[:, 0], v[:, 1]
    orient = 1.0 if np.sum(x2 * np.roll(y2, -1) - np.roll(x2, -1) * y2) >= 0 else -1.0
    return np.array(kernels.nudge_inside(x, y, v, 0, n, orient, eps))


def _local_search(team: _Team, cfg: PostOptConfig) -> None:
    """The enabled moves, round after round while the team improves."""
    for _ in range(cfg.max_rounds):
        before = team.score()
        for i in range(len(team.paths)):
            if cfg.two_opt or cfg.or_opt:
                team.reorder(i, cfg.two_opt, cfg.or_opt)
            if cfg.reproject:
                team.reproject(i)
        if cfg.insertion:
            team.insert()
        if cfg.exchange:
            team.relocate()
            team.replace()
        after = team.score()
        if not (after[0] > before[0] or after[1] > before[1] + team.tol):
            break


def post_optimise(
    problem: Problem,
    paths: list[np.ndarray],
    geo: GeometryBackend,
    eps: float,
    cfg: PostOptConfig,
    seed: int = 0,
) -> list[np.ndarray]:
    """Local search from ``paths`` (one (M_i, 2) array per robot) with the moves ``cfg``
    enables, then ``cfg.perturbations`` kicks of an iterated local search (seeded by ``seed``,
    within ``cfg.time_limit``); ``geo`` holds the problem's regions, ``eps`` is the inward nudge
    (world units). Returns the best paths found (never a lower reward, never over a budget)."""
    t0 = time.perf_counter()
    team = _Team(problem, paths, geo, eps)
    _local_search(team, cfg)
    rng = np.random.default_rng(seed)
    best, best_score = [p.copy() for p in team.paths], team.score()
    for _ in range(cfg.perturbations):
        if cfg.time_limit is not None and time.perf_counter() - t0 >= cfg.time_limit:
            break
        team.perturb(rng)
        _local_search(team, cfg)
        score = team.score()
        if score[0] > best_score[0] or (
            score[0] == best_score[0] and score[1] > best_score[1] + team.tol
        ):
            best, best_score = [p.copy() for p in team.paths], score
        else:
            team.paths = [p.copy() for p in best]
            team.refresh()
    return best
