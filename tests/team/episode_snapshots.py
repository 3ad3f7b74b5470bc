"""Stored fingerprints of whole team episodes, so that speed-ups can be proved not to change a
single bit of an episode (same seed -> same positions, rewards, regions and plans).

``python -m tests.team.episode_snapshots`` rewrites tests/team/data/*.npz from the current code:
run it only when a change is *meant* to change episodes, and say so in the commit.

Bits depend on the machine as well as the code (numpy picks SIMD kernels for sin, cos and sums
by CPU; numba compiles for the host), so each file records :func:`machine` and the test only
compares on a machine with the same signature.
"""

from __future__ import annotations

import platform
import sys
import tempfile
from pathlib import Path

import numba
import numpy as np
import shapely
from numpy.typing import NDArray

import agents.team  # noqa: F401  (registers the pipeline region model)
from agents.team.episode import run_episode
from agents.team.planner_agent import SOMTeamAgent, TeamPlannerConfig
from envs.atomic_files import atomic_path
from envs.team import TeamConfig, TeamExplorationEnv, TeamWorld, register_region_model
from tests.team.world_fixtures import BoxRegions, tiny_config

DATA = Path(__file__).parent / "data"
register_region_model("test_boxes", lambda seed: BoxRegions())


def fingerprint(env: TeamExplorationEnv, agent: SOMTeamAgent) -> dict[str, NDArray]:
    """One episode's state after every agent decision: positions (S, R, 2), budgets (S, R),
    cumulative primary and exploration rewards (S,), known regions and their summed rewards
    (S,); and every plan's step, epochs, predicted reward and concatenated paths."""
    rows: dict[str, list] = {k: [] for k in ("positions", "budgets", "rewards", "known")}

    def on_step(world: TeamWorld, _agent: SOMTeamAgent) -> None:
        rows["positions"].append(world.positions.copy())
        rows["budgets"].append(world.budgets.copy())
        rows["rewards"].append((world.primary_reward, world.exploration_reward))
        rows["known"].append((len(world.known), sum(r.reward for r in world.known)))

    run_episode(env, agent, on_step)
    recs = agent.records
    return {
        **{k: np.array(v) for k, v in rows.items()},
        "plans": np.array([(r.step, r.epochs, r.reward) for r in recs], dtype=np.float64),
        "plan_paths": np.concatenate([np.concatenate(r.paths) for r in recs]),
    }


def tiny_episode(tmp_dir: Path, world: dict, planner: dict) -> dict[str, NDArray]:
    """The tiny world with ``world`` overrides and the SOM agent at ``planner`` settings (fast
    ones by default)."""
    cfg = TeamPlannerConfig(**{"delta": 0.02, "replan_every": 3, **planner})
    return fingerprint(TeamExplorationEnv(tiny_config(tmp_dir, **world)), SOMTeamAgent(cfg))


def default_episode() -> dict[str, NDArray]:
    """The default world (three scenes, five robots, medium density), SOM full horizon, adapt,
    sigma0 = 2, delta = 0.002, seed 0: one episode of the Fig. 14-16 sweeps."""
    return fingerprint(TeamExplorationEnv(TeamConfig()), SOMTeamAgent(TeamPlannerConfig()))


# name: (world overrides, planner settings); the pipeline one runs the [S] §6.1 perception.
TINY = {
    "tiny_adapt": ({}, {}),
    "tiny_restart": ({}, {"adapt": False, "horizon": 5.0}),
    "tiny_pipeline": ({"region_model": "pipeline", "budget": 15.0}, {}),
}


def machine() -> str:
    """CPU architecture and SIMD features numpy uses, and the numeric libraries' versions."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_features__ as features
    simd = ",".join(sorted(k for k, v in features.items() if v))
    return (
        f"{platform.machine()} numpy {np.__version__} numba {numba.__version__} "
        f"shapely {shapely.__version__} simd {simd}"
    )


def differences(stored: dict[str, NDArray], fresh: dict[str, NDArray]) -> list[str]:
    """Names of the fields that are not bit-identical (shape or any element); the recorded
    machine is not a field."""
    keys = (set(stored) | set(fresh)) - {"machine"}
    return [
        k
        for k in sorted(keys)
        if k not in stored or k not in fresh or not np.array_equal(stored[k], fresh[k])
    ]


def load(name: str) -> dict[str, NDArray]:
    with np.load(DATA / f"{name}.npz") as f:
        return dict(f)


def _save(name: str, data: dict[str, NDArray]) -> None:
    target = DATA / f"{name}.npz"
    with atomic_path(target, suffix=".npz") as tmp:
        np.savez_compressed(tmp, **data, machine=np.array(machine()))


def main(argv: list[str]) -> None:
    DATA.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name, (world, planner) in TINY.items():
            _save(name, tiny_episode(Path(tmp), world, planner))
    if "--tiny-only" not in argv:
        _save("default", default_episode())


if __name__ == "__main__":
    main(sys.argv[1:])
