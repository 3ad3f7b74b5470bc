"""[S] Fig. 11: SOM (continuous regions) vs Dec-MCTS on roadmaps of several sizes sampled in the
viewpoint regions of the perceived high-clutter scene; 3 robots with fixed starts spread near the
centre, free ends, a new roadmap and seed per trial.

    python -m experiments.som_perception_decmcts [--quick] [--n-envs TRIALS] [--backend ray]

Writes rows.csv, fig11.png (box plots of reward / total per roadmap size, SOM repeated for
reference) and summary.md with one-sided paired t-tests (SOM > Dec-MCTS, paired by trial).
"""

from __future__ import annotations

import numpy as np

from agents.som import PathMode, Robot
from agents.som.io import save_problem
from envs.result_files import markdown_table, write_text
from experiments.som_common import Row, RunOptions, run_tasks
from experiments.som_perception_common import perceive_scene, problem_data
from experiments.som_vs_decmcts import make_tasks, run_task, summarise

NAME = "som_perception_decmcts"
STARTS = ((18.0, 20.0), (20.0, 22.0), (22.0, 20.0))
BUDGET = 40.0  # s at speed 1 (m); SOM then observes about 90 % of the reward (RESULTS.md)


def main(argv: list[str] | None = None) -> list[Row]:
    opt = RunOptions.parse(NAME, __doc__, argv, n_envs="number of trials (roadmaps)")
    n_trials = opt.n_envs or (2 if opt.quick else 10)
    sizes = (50, 200) if opt.quick else (50, 100, 200, 400, 800)
    mcts = {"rounds": 10, "iterations": 60} if opt.quick else {"rounds": 30, "iterations": 100}
    per = perceive_scene("high", opt.quick)
    robots = tuple(Robot(1.0, BUDGET, PathMode.FIXED_START, start=s) for s in STARTS)
    prob = per.perception.problem(robots, per.scene.bounds)
    save_problem(prob, opt.out / "problem.json")
    base = {
        "sigma0": opt.sigma0,
        "delta": opt.delta,
        "mcts": mcts,
        "problem": problem_data(prob),
    }
    tasks = make_tasks(n_trials, sizes, base)
    rows = run_tasks(opt.out / "rows.csv", tasks, run_task, opt.backend)

    summary = summarise(rows, sizes, opt.out / "fig11.png")
    som_wall = np.mean([float(r["wall_s"]) for r in rows if r["method"] == "som"])
    text = (
        f"# SOM vs Dec-MCTS on the perceived high-clutter scene ([S] Fig. 11)\n\n"
        f"{prob.n_nodes} parts, total reward {prob.total_reward:g}; 3 robots, fixed starts "
        f"{STARTS}, free ends, budget {BUDGET:g} s at speed 1; {n_trials} trials, SOM "
        f"{opt.settings} (mean wall time {som_wall:.2f} s), Dec-MCTS {mcts}. p = one-sided "
        f"paired t-test for SOM > Dec-MCTS.\n\n![fig11](fig11.png)\n\n" + markdown_table(summary)
    )
    write_text(opt.out / "summary.md", text)
    print(text)
    return summary


if __name__ == "__main__":
    main()
