"""One presentation of a region to the whole team in a single compiled call.

``_Run.present`` with the numba geometry used to make two kernel calls per robot (the winner
query, then the adapted length) and compare the ratios in Python; with five robots that is ten
dispatches and their argument boxing per presentation, which dominated a re-plan of the team
experiments. :func:`best_adaptation` runs the same two kernels for every robot and the same
comparison, in the same order and with the same floating-point operations, so the chosen robot
and its adapted path are bit-identical to the Python loop's (which adapts the chosen path a
second time; here the adaptation already computed for its length is returned).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from agents.som.kernels import adapt_path, winner_query

__all__ = ["best_adaptation"]


@njit(cache=True)
def best_adaptation(
    paths: tuple[np.ndarray, ...],
    fixed: tuple[np.ndarray, ...],
    closed: np.ndarray,
    speed: np.ndarray,
    limit: np.ndarray,
    verts: np.ndarray,
    s: int,
    e: int,
    orient: float,
    eps: float,
    tie: float,
    sigma: float,
    mu: float,
) -> tuple[int, np.ndarray, np.ndarray]:
    """Winner of region verts[s:e] on each robot's path (R paths (M_i, 2), fixed masks
    (M_i,)), each path adapted towards it ([S] Alg. 2), and the robot whose adapted path uses
    the least fraction ``length / speed / limit`` of its budget, among those where it is at
    most 1 (the first such robot on ties). closed, speed, limit: (R,) per robot.

    Returns (robot, its adapted path (M', 2), its fixed mask (M',)); robot is -1, with empty
    arrays, when no robot can take the region.
    """
    best = -1
    best_ratio = np.inf
    best_path = np.zeros((0, 2))
    best_fixed = np.zeros(0, dtype=np.bool_)
    for i in range(len(paths)):
        is_edge, index, zx, zy, xx, xy = winner_query(
            paths[i], closed[i], verts, s, e, orient, eps, tie
        )
        new, new_fixed, length = adapt_path(
            paths[i], fixed[i], closed[i], is_edge, index, zx, zy, xx, xy, sigma, mu
        )
        ratio = length / speed[i] / limit[i]
        if ratio <= 1.0 and ratio < best_ratio:
            best, best_ratio, best_path, best_fixed = i, ratio, new, new_fixed
    return best, best_path, best_fixed
