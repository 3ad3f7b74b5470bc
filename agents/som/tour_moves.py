"""Post-optimisation moves within one robot's tour: reordering, re-projection, tightening.

Each move changes only robot i's path of a ``Team`` and goes through ``Team.try_set``, so it
keeps the budget and never lowers the team's reward (see ``postopt_team``).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import shapely

from agents.som import tour_kernels
from agents.som.postopt_team import Team, cheapest_point


def reorder(team: Team, i: int, two_opt: bool, or_opt: bool) -> bool:
    """2-opt / Or-opt on robot i's waypoint order (same points, so the same reward)."""
    p = team.paths[i]
    m = p.shape[0]
    if m < 3:
        return False
    n = m if team.closed[i] else m + 1
    dist = np.zeros((n, n))
    dist[:m, :m] = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
    locked = np.zeros((n, n), dtype=bool)
    if not team.closed[i]:  # node m is the dummy closing the open path
        ends = [0] if team.n_fixed[i] >= 1 else []
        ends += [m - 1] if team.n_fixed[i] == 2 else []
        for j in ends:
            locked[m, j] = locked[j, m] = True
    cycle = tour_kernels.improve_cycle(dist, locked, np.arange(n), two_opt, or_opt, team.tol, 100)
    if not team.closed[i]:
        at = int(np.flatnonzero(cycle == m)[0])
        cycle = np.concatenate([cycle[at + 1 :], cycle[:at]])
        if team.n_fixed[i] >= 1 and cycle[0] != 0:
            cycle = cycle[::-1]
    return team.try_set(i, p[cycle])


def reproject(team: Team, i: int) -> bool:
    """Move each free waypoint to the cheapest point of a region it alone observes, keeping
    all its own regions; drop waypoints that observe nothing on their own."""
    changed = False
    j = 0
    while j < team.paths[i].shape[0]:
        if not team.is_free(i, j):
            j += 1
            continue
        own = team.own(i, j)
        if (
            own.size == 0
            and team.removable(i, j)
            and team.try_set(i, np.delete(team.paths[i], j, axis=0))
        ):
            changed = True
            continue
        a, b = team.neighbours(i, j)
        if a is None and b is None:
            j += 1
            continue
        for z in _moves_keeping(team, own, team.paths[i][j], a, b):
            cand = team.paths[i].copy()
            cand[j] = z
            if team.try_set(i, cand):
                changed = True
                break
        j += 1
    return changed


def _targets(team: Team, own: np.ndarray, here: np.ndarray) -> list[np.ndarray]:
    """Rings (V, 2) a waypoint observing regions ``own`` may move within: their common part
    when it is one polygon piece (the piece holding the waypoint), then each region alone
    (the move is kept only if the new point still observes all of them)."""
    rings = [team.regions.polygon(int(k)) for k in own]
    if len(rings) < 2 or any(r.shape[0] < 3 for r in rings):
        return rings
    common = shapely.intersection_all([shapely.Polygon(r) for r in rings])
    pieces = [g for g in getattr(common, "geoms", [common]) if g.geom_type == "Polygon"]
    pieces = [g for g in pieces if g.area > 0]
    if not pieces:
        return rings
    piece = min(pieces, key=lambda g: g.distance(shapely.Point(here)))
    return [np.asarray(piece.exterior.coords)[:-1], *rings]


def _moves_keeping(
    team: Team, own: np.ndarray, here: np.ndarray, a: np.ndarray | None, b: np.ndarray | None
) -> Iterator[np.ndarray]:
    """Candidate new positions (2,) of a waypoint at ``here`` between neighbours a and b that
    still observe all of the regions ``own``: the cheapest point of each ring of ``_targets``."""
    for ring in _targets(team, own, here):
        z = cheapest_point(ring, a, b, team.eps)
        if team.geo.coverage(z[None, :])[0][own].all():
            yield z


def _detour(z: np.ndarray, a: np.ndarray | None, b: np.ndarray | None) -> float:
    """Length of the path's edges at a waypoint z between neighbours a and b (either missing)."""
    return sum(float(np.hypot(*(z - n))) for n in (a, b) if n is not None)


def tighten(team: Team, i: int, path: np.ndarray, max_passes: int = 50) -> np.ndarray:
    """Shorten ``path`` (M, 2), a candidate path for robot i, keeping every region the team
    would observe with it: coordinate descent moving each free waypoint to the cheapest point
    (between its neighbours) of the regions only it observes (``_moves_keeping``), deleting
    free waypoints that observe nothing on their own, pass after pass until a pass shortens the
    path by less than the nudge ``team.eps`` (or ``max_passes``). No step lengthens the path;
    each keeps every rewarding region observed by the team, so the returned path (M', 2)
    observes a superset of what ``path`` would; it may still be over budget (the caller checks)."""
    p = np.array(path, dtype=float)
    others = sum((c.sum(axis=0) for k, c in enumerate(team.cov) if k != i), 0)
    cov = team.geo.coverage(p)
    counts = others + cov.sum(axis=0)
    rewarding = team.rewards > 0
    for _ in range(max_passes):
        moved = False
        start = team.length(i, p)
        j = 0
        while j < p.shape[0]:
            m = p.shape[0]
            if not team.is_free(i, j, m):
                j += 1
                continue
            own = np.flatnonzero(cov[j] & (counts == 1) & rewarding)
            # Deleting never lengthens the path but for round-off (collinear waypoints): check.
            shorter = np.delete(p, j, axis=0) if own.size == 0 and m > 1 else None
            if shorter is not None and team.length(i, shorter) <= team.length(i, p):
                counts -= cov[j]
                p, cov = shorter, np.delete(cov, j, axis=0)
                moved = True
                continue
            a, b = team.neighbours(i, j, p)
            if a is None and b is None:
                j += 1
                continue
            here = _detour(p[j], a, b)
            for z in _moves_keeping(team, own, p[j], a, b):
                if _detour(z, a, b) < here - team.tol:
                    counts -= cov[j]
                    cov[j] = team.geo.coverage(z[None, :])[0]
                    counts += cov[j]
                    p[j] = z
                    moved = True
                    break
            j += 1
        # Positions finer than the nudge inside a region are noise: stop once a pass gains less.
        if not moved or team.length(i, p) > start - team.eps:
            break
    return p
