"""Why ours ≈ round-robin: the scale of the UCB term against the information term.

    python -m experiments.ucb_diagnostics               # LadderScan, 3 seeds, T = 100
    python -m experiments.ucb_diagnostics --quick       # 30 steps, 2 seeds, half resolution

Runs ours ([P] Alg. 2, eq. 14: score = eq. 9 information + √(2 ln t / n_k)) and logs, every
step, the sampled cameras' information scores and UCB bonuses, and what each acquisition
returned. Reported per scene (means over steps and seeds):

- ``info_spread`` / ``bonus_spread``: max − min over the sampled cameras of the information
  score (bits per voxel) and of the finite UCB bonus;
- ``choice_is_least_used``: share of steps whose choice is a least-used sampled camera (what
  a pure count-based rule would pick);
- ``choice_is_best_info``: share of steps whose choice has the best information score;
- ``empty_cameras``: cameras whose every acquisition returned no point, and
  ``empty_info_rank``: their mean rank by information score among the sampled cameras
  (0 = best), i.e. whether the planner still predicts a large gain for a view that never
  inserts anything (no-return pixels are not inserted, so their voxels stay unknown).

Writes ``results/ucb_diagnostics/``: steps.csv (one row per step) and summary.md. Runs locally
only (episodes log planner internals, which the harness does not store), and is quick enough
not to need resuming.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from agents import make_scheduler
from envs.result_files import markdown_table, write_csv, write_text
from experiments.scheduling_common import (
    SceneTarget,
    add_scenes_option,
    parser,
    resolve,
    scene_targets,
)


def episode(scene: SceneTarget, seed: int, env_kwargs: dict[str, Any]) -> list[dict[str, Any]]:
    """One episode of ours; one row per step with the scores and what was acquired."""
    env = gym.make(scene.env_id, **{**env_kwargs, **scene.env_kwargs})
    try:
        observation, _ = env.reset(seed=seed)
        model = env.unwrapped.model
        agent = make_scheduler("ours")
        agent.reset(model, seed=seed)
        uses = np.zeros(model.n_cameras, dtype=np.int64)
        rows, terminated, t = [], False, 0
        while not terminated:
            t += 1
            before = uses.copy()
            mask = agent.act(observation, model)
            sampled = np.flatnonzero(
                np.isfinite(agent.last_scores) | np.isposinf(agent.last_scores)
            )
            bonus = np.sqrt(2.0 * np.log(t) / np.maximum(before[sampled], 1))
            score = agent.last_scores[sampled]
            info = np.where(before[sampled] > 0, score - bonus, np.nan)  # inf for unused
            chosen = int(np.flatnonzero(mask)[0])
            observation, reward, terminated, _, step_info = env.step(mask)
            uses[chosen] += 1
            known = np.isfinite(info)
            info_rank = np.argsort(np.argsort(-np.where(known, info, -np.inf)))
            rows.append(
                {
                    "scene": scene.label,
                    "seed": seed,
                    "step": t,
                    "camera": chosen,
                    "points": step_info["points"][0],
                    "reward": reward,
                    "all_used": bool(known.all()),
                    "info_spread": float(np.ptp(info[known])) if known.sum() > 1 else np.nan,
                    "bonus_spread": float(np.ptp(bonus[known])) if known.sum() > 1 else np.nan,
                    "least_used": bool(before[chosen] == before[sampled].min()),
                    "best_info": bool(known.all() and info[sampled == chosen][0] == info.max()),
                    "info_rank": " ".join(
                        f"{c}:{r}" for c, r in zip(sampled, info_rank, strict=True)
                    ),
                }
            )
    finally:
        env.close()
    return rows


def summary(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for scene in dict.fromkeys(r["scene"] for r in rows):
        mine = [r for r in rows if r["scene"] == scene]
        warm = [r for r in mine if r["all_used"]]  # after every sampled camera was used once
        empty, ranks = [], []
        for seed in dict.fromkeys(r["seed"] for r in mine):
            runs = [r for r in mine if r["seed"] == seed]
            points: dict[int, int] = {}
            for r in runs:
                points[r["camera"]] = points.get(r["camera"], 0) + r["points"]
            nothing = {c for c, p in points.items() if p == 0}
            empty.append(len(nothing))
            for r in runs:
                if r["all_used"]:
                    rank = dict(tuple(map(int, pair.split(":"))) for pair in r["info_rank"].split())
                    ranks += [rank[c] for c in nothing if c in rank]
        out.append(
            {
                "scene": scene,
                "steps": len(mine),
                "info_spread": float(np.nanmean([r["info_spread"] for r in warm])),
                "bonus_spread": float(np.nanmean([r["bonus_spread"] for r in warm])),
                "choice_is_least_used": float(np.mean([r["least_used"] for r in warm])),
                "choice_is_best_info": float(np.mean([r["best_info"] for r in warm])),
                "empty_cameras": float(np.mean(empty)),
                "empty_info_rank": float(np.mean(ranks)) if ranks else float("nan"),
            }
        )
    return out


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=3, episode_length=100, quick_length=30)
    add_scenes_option(p, default=["LadderScan"])
    args = p.parse_args(argv)
    scenes = scene_targets(args.scenes, p)
    if args.backend != "local":
        p.error("ucb_diagnostics logs planner internals step by step and runs locally only")
    env_kwargs, seeds, out = resolve(args, "ucb_diagnostics")
    rows = [row for scene in scenes for seed in seeds for row in episode(scene, seed, env_kwargs)]
    write_csv(out / "steps.csv", rows, list(rows[0]))
    table = markdown_table(summary(rows))
    write_text(
        out / "summary.md",
        "# UCB term vs information term (ours)\n\n"
        f"Environment settings: {env_kwargs}; seeds {seeds}. Spreads and shares over the steps "
        "after every sampled camera was used once.\n\n" + table,
    )
    print(table)


if __name__ == "__main__":
    main()
