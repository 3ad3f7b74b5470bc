"""Parameters of the SOM team planner ([S] §3-4), validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass

from agents.som.geometry import BACKENDS


@dataclass(frozen=True)
class PostOptConfig:
    """Local search run on the SOM's best plan once it has converged; each move can be switched
    off. Every accepted move keeps each path within its budget and either raises the team reward
    or keeps it and shortens the paths, so the search ends.

    two_opt / or_opt: reorder each robot's waypoints (2-opt; moving chains of 1-3 waypoints).
    reproject: move each waypoint to the point of the region only it observes that is cheapest
        between its new neighbours, and drop waypoints that observe nothing on their own.
    insertion: insert unobserved regions while budgets allow, best reward per extra length first.
    tight_insertion: unobserved regions per robot (best reward per extra length first) tried by
        an insertion that then tightens the path around the new waypoint: every free waypoint
        moved, pass after pass, to the cheapest point of the regions only it observes, so the
        regions' extent pays for part of the detour; kept when the tightened path fits (0: off).
    exchange: move a waypoint to another robot where it costs less, and replace a waypoint by an
        unobserved region of higher reward that fits the budget.
    max_rounds: cap on rounds of all the moves (a round repeats while something improved).
    perturbations: kicks of an iterated local search after the first local optimum: delete a
        random run of waypoints, search again, keep the result only if it is better (0: none).
    time_limit: wall-clock limit (s) on the kicks (``None``: none).
    """

    two_opt: bool = True
    or_opt: bool = True
    reproject: bool = True
    insertion: bool = True
    tight_insertion: int = 0
    exchange: bool = True
    max_rounds: int = 50
    perturbations: int = 0
    time_limit: float | None = None

    def __post_init__(self) -> None:
        checks = [
            ("max_rounds", self.max_rounds >= 1, ">= 1"),
            ("tight_insertion", self.tight_insertion >= 0, ">= 0"),
            ("perturbations", self.perturbations >= 0, ">= 0"),
            ("time_limit", self.time_limit is None or 0 < self.time_limit < math.inf, "> 0"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(
                    f"PostOptConfig.{name} must be {allowed}, got {getattr(self, name)!r}"
                )


@dataclass(frozen=True)
class SOMConfig:
    """Parameters of the SOM planner.

    sigma0, delta, mu: neighbourhood f(sigma, l) = mu exp(-l^2 / sigma^2), sigma <- (1 - i delta)
        sigma after epoch i, adaptation stops at epoch 1 / delta ([S] Eq. 1).
    reward_divisor: nodes are duplicated round(w / divisor) times (at least once); ``None`` uses
        the GCD of the rewards, which must then be rational with a small denominator.
    nudge: distance (world units) a target on a region boundary is moved inside; ``None`` means
        1e-4 of the world extent.
    init_radius: radius of the initial circle of waypoints; ``None`` means 1 % of the world
        extent, in every case capped so the initial path uses at most a quarter of the budget.
    max_epochs: cap on epochs (``None``: run until 1 / delta or convergence).
    time_limit: wall-clock limit in seconds (``None``: none); the best plan so far is returned.
    patience: converged once the neighbours no longer move (f(sigma, 1) == 0) and the network
        has not changed for this many consecutive epochs.
    stop_on_convergence: stop there (default); ``False`` runs on to 1 / delta or ``max_epochs``
        (to verify that nothing changes after convergence).
    geometry: geometry back end, ``numba`` or ``shapely``.
    seed: seed of every random choice (initial nodes, permutations, regeneration).
    restarts: independent SOM runs with seeds seed, seed + 1, ...; the best plan is returned
        (ties: the lowest seed), so the result depends only on the seed, not on scheduling.
        ``time_limit`` applies to each run.
    workers: processes running the restarts (``None``: the available cores, at most
        ``restarts``; 1 runs them one after another in this process).
    post_opt: local search after convergence (``None``: [S]'s pure SOM).
    """

    sigma0: float = 1.0
    delta: float = 0.001
    mu: float = 1.0
    reward_divisor: float | None = None
    nudge: float | None = None
    init_radius: float | None = None
    max_epochs: int | None = None
    time_limit: float | None = None
    patience: int = 3
    stop_on_convergence: bool = True
    geometry: str = "numba"
    seed: int = 0
    restarts: int = 1
    workers: int | None = None
    post_opt: PostOptConfig | None = None

    def __post_init__(self) -> None:
        checks = [
            ("sigma0", 0 < self.sigma0 < math.inf, "finite and > 0"),
            ("delta", 0 < self.delta < 1, "in (0, 1)"),
            ("mu", 0 < self.mu <= 1, "in (0, 1]"),
            ("reward_divisor", _optional_in(self.reward_divisor, 0, False), "finite and > 0"),
            ("nudge", _optional_in(self.nudge, 0, True), "finite and >= 0"),
            ("init_radius", _optional_in(self.init_radius, 0, False), "finite and > 0"),
            ("max_epochs", self.max_epochs is None or self.max_epochs >= 1, ">= 1"),
            ("time_limit", self.time_limit is None or self.time_limit > 0, "> 0"),
            ("patience", self.patience >= 1, ">= 1"),
            ("restarts", self.restarts >= 1, ">= 1"),
            ("workers", self.workers is None or self.workers >= 1, ">= 1"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(f"SOMConfig.{name} must be {allowed}, got {getattr(self, name)!r}")
        if self.geometry not in BACKENDS:
            raise ValueError(
                f"SOMConfig.geometry must be one of {sorted(BACKENDS)}, got {self.geometry!r}"
            )
        if self.post_opt is not None and not isinstance(self.post_opt, PostOptConfig):
            raise TypeError(
                "SOMConfig.post_opt must be a PostOptConfig or None, got "
                f"{type(self.post_opt).__name__}"
            )


def neighbours_frozen(sigma: float) -> bool:
    """Whether f(sigma, 1) = exp(-1 / sigma^2) has underflowed to 0: from then on a presentation
    moves only its winner ([S] §5.1.1; IEEE 754 doubles)."""
    return sigma * sigma == 0.0 or math.exp(-1.0 / (sigma * sigma)) == 0.0


def freeze_epoch(sigma0: float, delta: float) -> int:
    """Epochs a SOM run from ``sigma0`` makes before its neighbourhood freezes, with sigma <-
    (1 - i delta) sigma after epoch i: the least any run to convergence takes, and the epoch after
    which an anytime stop loses only winner-only refinement. 62 at sigma0 = 2, delta = 0.002;
    67 at sigma0 = 4, i.e. f(sigma, 1) = 0 from epoch 68 on, as [S] §5.1.1 states."""
    if not (0 < sigma0 < math.inf and 0 < delta < 1):
        raise ValueError(f"need 0 < sigma0 < inf and 0 < delta < 1, got {sigma0!r}, {delta!r}")
    sigma, epoch = sigma0, 0
    while not neighbours_frozen(sigma):
        epoch += 1
        sigma *= 1.0 - epoch * delta
    return epoch


def _optional_in(value: float | None, low: float, closed: bool) -> bool:
    """None, or finite and above ``low`` (at it too when ``closed``)."""
    return value is None or (low <= value if closed else low < value) and value < math.inf
