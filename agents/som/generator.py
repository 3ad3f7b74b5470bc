"""Seeded random environments of [S] §5.2."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agents.som.problem import Node, PathMode, Problem, Robot


@dataclass(frozen=True)
class EnvConfig:
    """Random environment parameters ([S] §5.2 defaults).

    The world is ``size`` x ``size`` (world units). Each of ``n_nodes`` polygons has a uniform
    random centre and ``min_vertices``..``max_vertices`` vertices at equal angles (random
    rotation), each vertex at a uniform random distance in ``[radius_min, radius_max]`` from the
    centre (star-shaped, hence simple). Rewards: 1 + Exp(scale (max_reward - 1) / 2) truncated at
    ``max_reward`` and rounded to integers, so low rewards are the most common. Robots all get
    ``budget``, ``speed`` and ``mode``.
    """

    size: float = 1000.0
    n_nodes: int = 80
    min_vertices: int = 3
    max_vertices: int = 6
    radius_min: float = 40.0
    radius_max: float = 120.0
    max_reward: int = 4
    n_robots: int = 3
    budget: float = 800.0
    speed: float = 1.0
    mode: PathMode = PathMode.CLOSED

    def __post_init__(self) -> None:
        checks = [
            ("size", self.size > 0, "> 0"),
            ("n_nodes", self.n_nodes >= 1, ">= 1"),
            ("min_vertices", self.min_vertices >= 3, ">= 3"),
            ("max_vertices", self.max_vertices >= self.min_vertices, ">= min_vertices"),
            ("radius_min", self.radius_min > 0, "> 0"),
            ("radius_max", self.radius_max >= self.radius_min, ">= radius_min"),
            ("max_reward", self.max_reward >= 1, ">= 1"),
            ("n_robots", self.n_robots >= 1, ">= 1"),
            ("budget", self.budget > 0, "> 0"),
            ("speed", self.speed > 0, "> 0"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(f"EnvConfig.{name} must be {allowed}, got {getattr(self, name)!r}")
        object.__setattr__(self, "mode", PathMode(self.mode))

    @classmethod
    def with_mean_radius(cls, mean_radius: float, **kw) -> EnvConfig:
        """Polygon size as in [S] Fig. 6d: radii uniform in [0.5, 1.5] x mean (40-120 ~ 80)."""
        return cls(radius_min=0.5 * mean_radius, radius_max=1.5 * mean_radius, **kw)


def random_rewards(rng: np.random.Generator, n: int, max_reward: int) -> np.ndarray:
    """Integer rewards in 1..max_reward, exponentially distributed (low values common)."""
    if max_reward == 1:
        return np.ones(n)
    scale = (max_reward - 1) / 2.0
    out = np.empty(n)
    filled = 0
    while filled < n:  # rejection keeps the exponential shape inside [1, max_reward]
        x = 1.0 + rng.exponential(scale, size=n)
        x = x[x <= max_reward][: n - filled]
        out[filled : filled + x.size] = x
        filled += x.size
    return np.clip(np.rint(out), 1, max_reward)


def random_polygon(rng: np.random.Generator, centre: np.ndarray, cfg: EnvConfig) -> np.ndarray:
    """Star-shaped polygon (V, 2) around ``centre``, counter-clockwise."""
    v = int(rng.integers(cfg.min_vertices, cfg.max_vertices + 1))
    ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(v) / v
    rad = rng.uniform(cfg.radius_min, cfg.radius_max, size=v)
    return centre + rad[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)


def random_environment(seed: int, cfg: EnvConfig | None = None) -> Problem:
    """One random problem; the same seed and config always give the same problem."""
    cfg = cfg or EnvConfig()
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0, cfg.size, size=(cfg.n_nodes, 2))
    rewards = random_rewards(rng, cfg.n_nodes, cfg.max_reward)
    nodes = tuple(
        Node(random_polygon(rng, c, cfg), float(w)) for c, w in zip(centres, rewards, strict=True)
    )
    robots = tuple(Robot(cfg.speed, cfg.budget, cfg.mode) for _ in range(cfg.n_robots))
    return Problem(robots, nodes, (0.0, 0.0, cfg.size, cfg.size))


def random_environments(n: int, cfg: EnvConfig | None = None, base_seed: int = 0) -> list[Problem]:
    """``n`` environments with seeds base_seed .. base_seed + n - 1."""
    return [random_environment(base_seed + s, cfg) for s in range(n)]
