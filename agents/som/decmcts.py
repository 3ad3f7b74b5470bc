"""Dec-MCTS (Best, Cliff, Patten, Mettu, Fitch 2016) on a roadmap, the discrete comparison planner
of [S] §6.3, written from the description of that paper.

Each robot grows its own Monte Carlo tree over action sequences (moves along roadmap edges within
its budget). Rollouts sample the other robots' plans from the probability distributions they last
published and score the robot's sequence by its local utility: the team reward with the sequence
minus the team reward with the robot staying at its start. Tree selection is discounted UCT
(D-UCT), since the other robots' distributions, and so the rewards, drift over time. After each
round of tree growth a robot publishes its best few sequences with a distribution over them,
improved by the product-distribution update q_n <- q_n - alpha q_n ((E[f] - E[f | x_n]) / beta +
H(q) + ln q_n) under a cooling temperature beta. Communication is simulated synchronously and
centrally; every random choice comes from one seeded generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from agents.som.plan import Plan
from agents.som.prm import Roadmap
from agents.som.problem import PathMode, Problem


@dataclass(frozen=True)
class DecMCTSConfig:
    """rounds: communication rounds; iterations: tree iterations per robot per round; n_paths:
    sequences each robot publishes; gamma: D-UCT discount; cp: exploration constant (utilities
    are normalised by the total reward); alpha, beta0, beta_decay: distribution step size and
    temperature schedule; n_samples: samples of the others' plans per expectation."""

    rounds: int = 30
    iterations: int = 100
    n_paths: int = 10
    gamma: float = 0.95
    cp: float = 0.5
    alpha: float = 0.1
    beta0: float = 1.0
    beta_decay: float = 0.9
    n_samples: int = 10
    seed: int = 0

    def __post_init__(self) -> None:
        checks = [
            ("rounds", self.rounds >= 1, ">= 1"),
            ("iterations", self.iterations >= 1, ">= 1"),
            ("n_paths", self.n_paths >= 1, ">= 1"),
            ("gamma", 0 < self.gamma <= 1, "in (0, 1]"),
            ("cp", self.cp >= 0, ">= 0"),
            ("alpha", 0 < self.alpha < 1, "in (0, 1)"),
            ("beta0", self.beta0 > 0, "> 0"),
            ("beta_decay", 0 < self.beta_decay <= 1, "in (0, 1]"),
            ("n_samples", self.n_samples >= 1, ">= 1"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(
                    f"DecMCTSConfig.{name} must be {allowed}, got {getattr(self, name)!r}"
                )


class _TreeNode:
    __slots__ = ("vertex", "length", "children", "untried", "n", "w", "parent")

    def __init__(self, vertex: int, length: float, parent: _TreeNode | None, untried: list[int]):
        self.vertex = vertex
        self.length = length
        self.parent = parent
        self.children: list[_TreeNode] = []
        self.untried = untried
        self.n = 0.0  # discounted visit count
        self.w = 0.0  # discounted utility sum


class _Robot:
    """One robot's tree, candidate sequences and published distribution."""

    def __init__(self, planner: DecMCTS, index: int) -> None:
        self.p = planner
        self.index = index
        self.limit = planner.limits[index]
        self.root = self._node(index, 0.0, None)
        self.scores: dict[tuple[int, ...], list[float]] = {}
        self.paths: list[tuple[int, ...]] = []
        self.q = np.zeros(0)

    def _node(self, vertex: int, length: float, parent: _TreeNode | None) -> _TreeNode:
        rm = self.p.roadmap
        ok = rm.neighbours[vertex][length + rm.lengths[vertex] <= self.limit]
        untried = [int(v) for v in ok]
        self.p.rng.shuffle(untried)
        return _TreeNode(vertex, length, parent, untried)

    def grow(self, others: list[tuple[int, ...]]) -> None:
        """One D-UCT iteration: select, expand one child, random rollout, back up."""
        p, cfg = self.p, self.p.cfg
        node = self.root
        seq = [node.vertex]
        while True:
            if node.untried:
                v = node.untried.pop()
                j = int(np.searchsorted(p.roadmap.neighbours[node.vertex], v))
                child = self._node(v, node.length + p.roadmap.lengths[node.vertex][j], node)
                node.children.append(child)
                node = child
                seq.append(v)
                break
            if not node.children:
                break
            for c in node.children:  # D-UCT: old statistics fade so the drifting utilities count
                c.n *= cfg.gamma
                c.w *= cfg.gamma
            log_total = math.log(max(sum(c.n for c in node.children), 1.0))
            node = max(
                node.children,
                key=lambda c: (
                    math.inf if c.n <= 0 else c.w / c.n + cfg.cp * math.sqrt(log_total / c.n)
                ),
            )
            seq.append(node.vertex)
        length, cur = node.length, node.vertex
        rm = p.roadmap
        while True:  # uniform random rollout policy within the budget
            ok = np.flatnonzero(length + rm.lengths[cur] <= self.limit)
            if ok.size == 0:
                break
            j = int(ok[int(p.rng.random() * ok.size)])
            length += rm.lengths[cur][j]
            cur = int(rm.neighbours[cur][j])
            seq.append(cur)
        f = p.local_utility(self.index, seq, others)
        while node is not None:
            node.n += 1.0
            node.w += f
            node = node.parent
        entry = self.scores.setdefault(tuple(seq), [0.0, 0.0])
        entry[0] += f
        entry[1] += 1.0

    def publish(self) -> None:
        """Best n_paths sequences by mean utility; their probabilities carry over."""
        ranked = sorted(self.scores.items(), key=lambda kv: -kv[1][0] / kv[1][1])
        new = [s for s, _ in ranked[: self.p.cfg.n_paths]]
        old = dict(zip(self.paths, self.q, strict=True))
        q = np.array([old.get(s, 1.0 / len(new)) for s in new])
        self.paths, self.q = new, q / q.sum()

    def update_distribution(self, beta: float) -> None:
        p, cfg = self.p, self.p.cfg
        cond = np.array(
            [
                np.mean(
                    [
                        p.local_utility(self.index, list(x), p.sample_others(self.index))
                        for _ in range(cfg.n_samples)
                    ]
                )
                for x in self.paths
            ]
        )
        q = self.q
        expected = float(q @ cond)
        entropy = float(-(q * np.log(q)).sum())
        q = q - cfg.alpha * q * ((expected - cond) / beta + entropy + np.log(q))
        q = np.maximum(q, 1e-12)
        self.q = q / q.sum()


class DecMCTS:
    """Dec-MCTS for a problem whose robots all have mode ``fixed_start`` (roadmap vertices
    0..R-1 are their starts). Other modes are rejected: the tree search has no fixed end or
    return leg, so it would silently ignore them."""

    def __init__(self, problem: Problem, roadmap: Roadmap, config: DecMCTSConfig | None = None):
        for i, r in enumerate(problem.robots):
            if r.mode is not PathMode.FIXED_START:
                raise ValueError(
                    f"DecMCTS supports only robot mode 'fixed_start'; problem.robots[{i}] has "
                    f"mode {r.mode.value!r}"
                )
        if roadmap.n_starts != problem.n_robots:
            raise ValueError("roadmap must have one start vertex per robot")
        starts = np.array([r.start for r in problem.robots], dtype=float)
        if not np.array_equal(roadmap.points[: problem.n_robots], starts):
            raise ValueError("roadmap start vertices are not the robots' fixed starts")
        self.problem = problem
        self.roadmap = roadmap
        self.cfg = config or DecMCTSConfig()
        self.rng = np.random.default_rng(self.cfg.seed)
        self.rewards = problem.rewards
        self.total = problem.total_reward
        self.limits = [r.budget * r.speed * (1 - 1e-12) for r in problem.robots]
        self.robots: list[_Robot] = []

    def local_utility(self, r: int, seq: list[int], others: list[tuple[int, ...]]) -> float:
        """(g(seq with others) - g(start only with others)) / total reward."""
        cov = self.roadmap.coverage
        base = cov[[r]].any(axis=0)
        for o in others:
            base |= cov[list(o)].any(axis=0)
        mine = cov[seq].any(axis=0) | base
        return float(self.rewards[mine].sum() - self.rewards[base].sum()) / self.total

    def sample_others(self, r: int) -> list[tuple[int, ...]]:
        out = []
        for j, rob in enumerate(self.robots):
            if j == r or not rob.paths:
                continue
            out.append(rob.paths[int(self.rng.choice(len(rob.paths), p=rob.q))])
        return out

    def solve(self) -> Plan:
        self.robots = [_Robot(self, i) for i in range(self.problem.n_robots)]
        beta = self.cfg.beta0
        for _ in range(self.cfg.rounds):
            for rob in self.robots:
                for _ in range(self.cfg.iterations):
                    rob.grow(self.sample_others(rob.index))
            # Synchronous exchange: everybody publishes, then everybody updates.
            for rob in self.robots:
                rob.publish()
            for rob in self.robots:
                rob.update_distribution(beta)
            beta *= self.cfg.beta_decay
        paths = []
        for rob in self.robots:
            seq = rob.paths[int(np.argmax(rob.q))] if rob.paths else (rob.index,)
            paths.append(self.roadmap.points[list(seq)])
        return Plan.evaluate(self.problem, paths)
