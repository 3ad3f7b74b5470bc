"""[S] Fig. 10: SOM active perception of 3-D point-cloud objects in four team scenarios.

The shipped outdoor scenes (12 / 15 / 18 objects in 40 m x 40 m) are scanned by the simulated
lidar along their survey paths and perceived into parts with viewpoint regions and rewards; each
scenario is planned ``--n-envs`` times (default 100; 5 with ``--quick``) with different SOM
seeds. Free closed loops (start unconstrained, end at the start), as [S] §6.2.

    python -m experiments.som_perception [--quick] [--n-envs TRIALS] [--backend ray]

Writes rows.csv (one row per trial), summary.md, fig10.png (an example plan per scenario over
the point cloud), fig8_region.png (one part's viewpoint region), the perceived problems
(problem_<scenario>.json) and the scans (scan_<clutter>.npz). The last line printed is
``mean_reward_fraction=X``: the mean over the scenarios of mean reward / total reward.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from agents.som import SOMConfig, SOMPlanner  # noqa: E402
from agents.som.io import problem_from_dict, save_problem  # noqa: E402
from agents.som.perception.plotting import draw_cloud, part_region_figure  # noqa: E402
from agents.som.plotting import draw_plan  # noqa: E402
from envs.result_files import markdown_table, save_figure, write_text  # noqa: E402
from experiments.som_common import Row, RunOptions, Task, run_tasks  # noqa: E402
from experiments.som_perception_common import (  # noqa: E402
    SCENARIOS,
    PerceivedScene,
    full_coverage_budget,
    lidar_config,
    perceive_scene,
    problem_data,
)

NAME = "som_perception"


def run_task(task: Task) -> list[Row]:
    problem = problem_from_dict(task["problem"])
    cfg = SOMConfig(sigma0=task["sigma0"], delta=task["delta"], seed=task["trial"])
    res = SOMPlanner(cfg).plan(problem)
    return [
        {
            "key": task["key"],
            "scenario": task["scenario"],
            "trial": task["trial"],
            "reward": res.plan.reward,
            "total": problem.total_reward,
            "ratio": res.plan.reward / problem.total_reward,
            "n_observed": res.plan.n_observed,
            "n_nodes": problem.n_nodes,
            "epochs": res.epochs,
            "wall_s": res.wall_time,
        }
    ]


def _example_part(per: PerceivedScene) -> int:
    """A part of a table (the object of [S] Fig. 8) with occlusion vectors, else part 0."""
    seg = per.perception.segmentation
    for k, part in enumerate(per.perception.parts):
        centre = part.centroid[:2]
        for obj in per.scene.objects:
            near = np.hypot(*(centre - obj.position)) < obj.radius
            if (
                obj.kind == "table"
                and near
                and np.sum(seg.object_of == part.object) > len(part.points)
            ):
                return k
    return 0


def main(argv: list[str] | None = None) -> list[Row]:
    opt = RunOptions.parse(NAME, __doc__, argv, n_envs="number of trials per scenario")
    n_trials = opt.n_envs or (5 if opt.quick else 100)
    opt.out.mkdir(parents=True, exist_ok=True)
    scenes = {}
    for clutter in sorted({s.clutter for s in SCENARIOS}):
        scenes[clutter] = perceive_scene(clutter, opt.quick)
        scenes[clutter].cloud.save(opt.out / f"scan_{clutter}.npz")
    high = scenes["high"]
    fig = part_region_figure(high.perception, _example_part(high))
    save_figure(fig, opt.out / "fig8_region.png")
    plt.close(fig)

    problems, tasks, budgets = {}, [], {}
    for sc in SCENARIOS:
        per = scenes[sc.clutter]

        def problem_for(budget, sc=sc, per=per):
            return per.perception.problem(sc.robots(budget), per.scene.bounds)

        budget = sc.budget
        if budget is None:
            seeds = (0,) if opt.quick else (0, 1, 2)
            budget = full_coverage_budget(problem_for, seeds, 15.0, opt.som_config)
        budgets[sc.key] = budget
        problems[sc.key] = problem_for(budget)
        save_problem(problems[sc.key], opt.out / f"problem_{sc.key}.json")
        data = problem_data(problems[sc.key])
        tasks += [
            {
                "key": f"{sc.key}_t{t}",
                "scenario": sc.key,
                "trial": t,
                "problem": data,
                "sigma0": opt.sigma0,
                "delta": opt.delta,
            }
            for t in range(n_trials)
        ]
    rows = run_tasks(opt.out / "rows.csv", tasks, run_task, opt.backend)

    summary = []
    fig, axes = plt.subplots(2, 2, figsize=(13, 13))
    for sc, ax in zip(SCENARIOS, axes.ravel(), strict=True):
        sel = sorted((r for r in rows if r["scenario"] == sc.key), key=lambda r: int(r["trial"]))
        reward = np.array([float(r["reward"]) for r in sel])
        wall = np.array([float(r["wall_s"]) for r in sel])
        prob = problems[sc.key]
        total = prob.total_reward
        summary.append(
            {
                "scenario": f"({sc.key}) {sc.title}",
                "nodes": prob.n_nodes,
                "budget_s": budgets[sc.key],
                "max": total,
                "mean": reward.mean(),
                "std": reward.std(ddof=1) if len(reward) > 1 else 0.0,
                "worst": reward.min(),
                "best": reward.max(),
                "fraction": reward.mean() / total,
                "full_coverage": int(np.sum(reward >= total)),
                "runtime_s": wall.mean(),
                "runtime_std_s": wall.std(ddof=1) if len(wall) > 1 else 0.0,
            }
        )
        example = SOMPlanner(opt.som_config(0)).plan(prob).plan
        draw_cloud(ax, scenes[sc.clutter].perception)
        draw_plan(
            prob, example, ax, f"({sc.key}) {sc.title}\nreward {example.reward:g} / {total:g}"
        )
    fig.tight_layout()
    save_figure(fig, opt.out / "fig10.png")
    plt.close(fig)

    fraction = float(np.mean([s["fraction"] for s in summary]))
    lidar = lidar_config(opt.quick)
    n_points = {c: len(p.cloud) for c, p in scenes.items()}
    text = (
        f"# Point-cloud active perception ([S] Fig. 10)\n\n{n_trials} trials per scenario "
        f"(SOM seeds), {opt.settings}; free closed loops. Lidar: {lidar.beams} beams, "
        f"{lidar.elevation_min:g} to {lidar.elevation_max:g} deg, {lidar.azimuth_step:g} deg "
        f"steps, {lidar.range_noise:g} m range noise; scan points {n_points}. Rewards are "
        f"weighted nodes observed; scenario (d)'s budget is the smallest found by SOM runs to "
        f"cover every node. [S]: fractions 0.87, 0.92, 0.90, 0.99.\n\n"
        f"![fig10](fig10.png)\n\n![fig8](fig8_region.png)\n\n"
        + markdown_table(summary)
        + f"\nmean_reward_fraction = {fraction:.4f}\n"
    )
    write_text(opt.out / "summary.md", text)
    print(text)
    print(f"mean_reward_fraction={fraction:.4f}")
    return summary


if __name__ == "__main__":
    main()
