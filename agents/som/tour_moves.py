"""Post-optimisation moves within one robot's tour: reordering and re-projection.

Each move changes only robot i's path of a ``Team`` and goes through ``Team.try_set``, so it
keeps the budget and never lowers the team's reward (see ``postopt_team``).
"""

from __future__ import annotations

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
        for ring in _targets(team, own, team.paths[i][j]):
            z = cheapest_point(ring, a, b, team.eps)
            if not team.geo.coverage(z[None, :])[0][own].all():
                continue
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
