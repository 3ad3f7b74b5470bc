"""Local search on a converged SOM plan: the moves that change which regions the team visits
(insertion, relocation and replacement between robots, the perturbation kick), and the driver
that runs them with the tour moves of ``tour_moves`` round after round.

Every accepted move keeps each path within its robot's length limit and improves the team
lexicographically (``postopt_team.improves``): a higher reward, or the same reward and a shorter
total length. The search therefore ends, and the final plan is never worse than the one it
started from.
"""

from __future__ import annotations

import time

import numpy as np

from agents.som import tour_kernels
from agents.som.config import PostOptConfig
from agents.som.geometry import GeometryBackend
from agents.som.postopt_team import Team, improves
from agents.som.problem import Problem
from agents.som.tour_moves import reorder, reproject, tighten

#: Memo of ``insert_tight``: (robot, region, the team's paths as bytes) of failed attempts.
Refused = set[tuple[int, int, tuple[bytes, ...]]]


def insert(team: Team) -> bool:
    """Insert unobserved regions while some fits, best reward per extra length first (the
    reward of every unobserved region the inserted point observes)."""
    changed = False
    refused: set[tuple[int, int]] = set()
    while True:
        cand = np.flatnonzero(~team.seen & (team.rewards > 0))
        if cand.size == 0:
            return changed
        best = None
        new = np.where(team.seen, 0.0, team.rewards)
        for i in range(len(team.paths)):
            pos, pts, extra = team.insertions(i, cand)
            room = team.limits[i] - team.length(i)
            fits = np.flatnonzero(extra <= room)
            # The point may observe other unobserved regions too (overlaps): count them.
            gains = team.geo.coverage(pts[fits]) @ new if fits.size else []
            for t, gain in zip(fits, gains, strict=True):
                k = int(cand[t])
                if (i, k) in refused:
                    continue
                ratio = max(gain, team.rewards[k]) / max(extra[t], team.tol)
                if best is None or ratio > best[0]:
                    best = (ratio, i, k, int(pos[t]), pts[t])
        if best is None:
            return changed
        _, i, k, pos, z = best
        ok = team.try_set(i, np.insert(team.paths[i], pos, z, axis=0))
        changed |= ok
        if not (ok and team.seen[k]):
            refused.add((i, k))


def insert_tight(team: Team, tries: int, refused: Refused) -> bool:
    """Insert unobserved regions that need the path tightened around them to fit: per robot,
    the ``tries`` unobserved regions of best reward per extra length are each inserted at their
    cheapest position and the path is then tightened (``tour_moves.tighten``, which keeps every
    observed region); the best ratio that fits the budget is kept, and the search repeats.
    ``refused`` holds (robot, region, team state) of attempts that did not fit, so they
    are not tightened again from the same team (the result would be the same)."""
    changed = False
    while True:
        state = tuple(p.tobytes() for p in team.paths)  # exact, unlike a hash
        cand = np.flatnonzero(~team.seen & (team.rewards > 0))
        options = []
        for i in range(len(team.paths)) if cand.size else ():
            pos, pts, extra = team.insertions(i, cand)
            ratio = team.rewards[cand] / np.maximum(extra, team.tol)
            order = np.argsort(-ratio, kind="stable")
            picked = [t for t in order if (i, int(cand[t]), state) not in refused][:tries]
            for t in picked:
                options.append((-ratio[t], i, int(cand[t]), int(pos[t]), pts[t]))
        for _, i, k, pos, z in sorted(options, key=lambda o: o[:3]):
            path = tighten(team, i, np.insert(team.paths[i], pos, z, axis=0))
            if team.try_set(i, path):
                changed = True
                break
            refused.add((i, k, state))
        else:
            return changed


def relocate(team: Team) -> bool:
    """Move a waypoint with a single own region to another robot where it costs less."""
    changed = False
    for i in range(len(team.paths)):
        j = 0
        while j < team.paths[i].shape[0]:
            own = team.own(i, j) if team.removable(i, j) else np.array([], dtype=np.int64)
            if own.size != 1:
                j += 1
                continue
            saving = team.removal_saving(i, j)
            moved = False
            for i2 in range(len(team.paths)):
                if i2 == i:
                    continue
                pos, pts, extra = team.insertions(i2, own)
                if extra[0] >= saving - team.tol:
                    continue
                if team.length(i2) + extra[0] > team.limits[i2]:
                    continue
                moved = _move(team, i, j, i2, int(pos[0]), pts[0])
                if moved:
                    break
            changed |= moved
            j += 0 if moved else 1
    return changed


def _move(team: Team, i: int, j: int, i2: int, pos: int, z: np.ndarray) -> bool:
    """Delete waypoint j of robot i and insert z at ``pos`` in robot i2, if that improves."""
    old = [p.copy() for p in team.paths]
    old_score = team.score()
    team.paths[i] = np.delete(team.paths[i], j, axis=0)
    team.paths[i2] = np.insert(team.paths[i2], pos, z, axis=0)
    team.refresh()
    ok = team.length(i2) <= team.limits[i2] and improves(team.score(), old_score, team.tol)
    if not ok:
        team.paths = old
        team.refresh()
    return ok


def replace(team: Team) -> bool:
    """Swap a waypoint for an unobserved region of at least its own reward that fits once it
    is gone (equal reward only when the path gets shorter)."""
    changed = False
    for i in range(len(team.paths)):
        j = 0
        full = None
        while j < team.paths[i].shape[0]:
            if not team.removable(i, j):
                j += 1
                continue
            own_reward = float(team.rewards[team.own(i, j)].sum())
            cand = np.flatnonzero(~team.seen & (team.rewards >= max(own_reward, 1e-300)))
            if cand.size == 0:
                j += 1
                continue
            if full is None or full[0] is not team.paths[i]:
                unseen = np.flatnonzero(~team.seen & (team.rewards > 0))
                full = (team.paths[i], unseen, *team.insertions(i, unseen))
            pos, pts, extra = _insertions_without(team, i, j, cand, full)
            short = np.delete(team.paths[i], j, axis=0)
            new_len = team.length(i, short) + extra
            ok = new_len <= team.limits[i]
            gain = team.rewards[cand] - own_reward
            ok &= (gain > 0) | (new_len < team.length(i) - team.tol)
            done = False
            for t in np.lexsort((new_len, -gain))[:4]:
                if ok[t] and team.try_set(i, np.insert(short, pos[t], pts[t], axis=0)):
                    done = changed = True
                    break
            j += 0 if done else 1
    return changed


def _insertions_without(
    team: Team, i: int, j: int, cand: np.ndarray, full: tuple
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cheapest insertion of each candidate into robot i's path without waypoint j: the best
    of the new gap left by j and the full path's best insertion where that does not touch j
    (positions of the shortened path)."""
    p = team.paths[i]
    m = p.shape[0]
    a, b = team.neighbours(i, j)
    r = team.regions
    if a is None and b is None:
        return team.insertions(i, cand, np.delete(p, j, axis=0))
    one = a if b is None else b if a is None else None
    gx = a if a is not None else b
    hx = b if (a is not None and b is not None) else gx
    gp, ge = tour_kernels.gap_insertions(
        gx[0], gx[1], hx[0], hx[1], one is None, r.verts, r.offsets, r.orient, cand, team.eps
    )
    gap_pos = j if a is not None else 0
    _, unseen, fpos, fpts, fextra = full
    idx = np.searchsorted(unseen, cand)
    fpos, fpts, fextra = fpos[idx], fpts[idx], fextra[idx]
    touches = (fpos == j) | (fpos == j + 1) | (team.closed[i] & (j == 0) & (fpos == m))
    use_full = ~touches & (fextra < ge)
    pos = np.where(use_full, np.where(fpos <= j, fpos, fpos - 1), gap_pos)
    pts = np.where(use_full[:, None], fpts, gp)
    return pos, pts, np.where(use_full, fextra, ge)


def perturb(team: Team, rng: np.random.Generator) -> None:
    """Delete a random run of free waypoints from a random robot (the kick of the iterated
    local search; the path keeps at least one waypoint)."""
    i = int(rng.integers(len(team.paths)))
    free = [j for j in range(team.paths[i].shape[0]) if team.is_free(i, j)]
    if len(free) <= 1:
        return
    run = int(rng.integers(1, max(2, len(free) // 4) + 1))
    run = min(run, len(free) - (0 if team.n_fixed[i] else 1))
    at = int(rng.integers(len(free) - run + 1))
    team.paths[i] = np.delete(team.paths[i], free[at : at + run], axis=0)
    team.refresh()


def _local_search(team: Team, cfg: PostOptConfig, refused: Refused) -> None:
    """The enabled moves, round after round while the team improves (``refused``: the memo of
    ``insert_tight``)."""
    for _ in range(cfg.max_rounds):
        before = team.score()
        for i in range(len(team.paths)):
            if cfg.two_opt or cfg.or_opt:
                reorder(team, i, cfg.two_opt, cfg.or_opt)
            if cfg.reproject:
                reproject(team, i)
        if cfg.insertion:
            insert(team)
        if cfg.tight_insertion:
            insert_tight(team, cfg.tight_insertion, refused)
        if cfg.exchange:
            relocate(team)
            replace(team)
        if not improves(team.score(), before, team.tol):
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
    team = Team(problem, paths, geo, eps)
    refused: Refused = set()
    _local_search(team, cfg, refused)
    rng = np.random.default_rng(seed)
    best, best_score = [p.copy() for p in team.paths], team.score()
    for _ in range(cfg.perturbations):
        if cfg.time_limit is not None and time.perf_counter() - t0 >= cfg.time_limit:
            break
        perturb(team, rng)
        _local_search(team, cfg, refused)
        if improves(team.score(), best_score, team.tol):
            best, best_score = [p.copy() for p in team.paths], team.score()
        else:
            team.paths = [p.copy() for p in best]
            team.refresh()
    return best
