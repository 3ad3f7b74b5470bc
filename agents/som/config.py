"""Parameters of the SOM team planner ([S] §3-4), validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass

from agents.som.geometry import BACKENDS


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
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(f"SOMConfig.{name} must be {allowed}, got {getattr(self, name)!r}")
        if self.geometry not in BACKENDS:
            raise ValueError(
                f"SOMConfig.geometry must be one of {sorted(BACKENDS)}, got {self.geometry!r}"
            )


def _optional_in(value: float | None, low: float, closed: bool) -> bool:
    """None, or finite and above ``low`` (at it too when ``closed``)."""
    return value is None or (low <= value if closed else low < value) and value < math.inf
