"""[S] Fig. 9: does the reward model track an object recogniser? For random single-robot SOM
paths on the perceived high-clutter scene, the path's reward (weighted parts observed) against
the total recognition entropy of a simplified Bayesian recogniser fed the lidar observations at
the database viewpoints closest to the path ([S] §6.1.1); r^2 of the linear fit ([S]: 0.67).

    python -m experiments.som_perception_validation [--quick] [--n-envs PATHS] [--backend ray]

Paths are SOM plans with random budget (15-150 s at speed 1), sigma0 (0.5-4), delta
(0.001-0.01) and seed, drawn from one seeded generator. Writes rows.csv, fig9.png, summary.md.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

from agents.som import Robot, SOMConfig, SOMPlanner  # noqa: E402
from agents.som.io import problem_from_dict  # noqa: E402
from agents.som.perception.recogniser import (  # noqa: E402
    Recogniser,
    build_database,
    path_samples,
)
from envs.result_files import markdown_table, save_figure, write_text  # noqa: E402
from experiments.som_common import Row, RunOptions, Task, run_tasks  # noqa: E402
from experiments.som_perception_common import perceive_scene, problem_data  # noqa: E402

NAME = "som_perception_validation"


def run_task(task: Task) -> list[Row]:
    prob = problem_from_dict(task["problem"])
    prob = prob.with_robots([Robot(1.0, task["budget"])])
    cfg = SOMConfig(sigma0=task["sigma0"], delta=task["delta"], seed=task["trial"])
    plan = SOMPlanner(cfg).plan(prob).plan
    return [
        {
            "key": task["key"],
            "trial": task["trial"],
            "budget": task["budget"],
            "sigma0": task["sigma0"],
            "delta": task["delta"],
            "reward": plan.reward,
            "n_observed": plan.n_observed,
            "path": ";".join(f"{x:.4f},{y:.4f}" for x, y in plan.paths[0]),
        }
    ]


def _path(text: str) -> np.ndarray:
    return np.array([[float(v) for v in p.split(",")] for p in text.split(";") if p]).reshape(-1, 2)


def main(argv: list[str] | None = None) -> dict[str, float]:
    opt = RunOptions.parse(NAME, __doc__, argv, n_envs="number of random paths")
    n_paths = opt.n_envs or (12 if opt.quick else 100)
    per = perceive_scene("high", opt.quick)
    prob = per.perception.problem([Robot(1.0, 100.0)], per.scene.bounds)
    rng = np.random.default_rng(0)
    data = problem_data(prob)
    tasks = [
        {
            "key": f"p{t}",
            "trial": t,
            "budget": float(rng.uniform(15, 150)),
            "sigma0": float(rng.uniform(0.5, 4.0)),
            "delta": float(rng.uniform(0.001, 0.01)),
            "problem": data,
        }
        for t in range(n_paths)
    ]
    rows = run_tasks(opt.out / "rows.csv", tasks, run_task, opt.backend)
    recogniser = Recogniser(build_database(per.scene, n_views=8, progress=True))
    cfg = per.perception.config
    reward, count, entropy = [], [], []
    for r in sorted(rows, key=lambda r: int(r["trial"])):
        pts = path_samples(_path(r["path"]), closed=True)
        views = recogniser.observed_views(pts, cfg.range_min, cfg.range_max)
        reward.append(float(r["reward"]))
        count.append(float(r["n_observed"]))
        entropy.append(recogniser.entropy(views))
    reward, count, entropy = np.array(reward), np.array(count), np.array(entropy)
    fit = stats.linregress(reward, entropy)
    r2 = float(fit.rvalue**2)
    # The same fit on the number of parts observed (every part weighted 1): how much of the
    # agreement the discriminability weights add beyond visiting more parts.
    r2_count = float(stats.linregress(count, entropy).rvalue ** 2)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.scatter(reward, entropy, s=12)
    xs = np.linspace(reward.min(), reward.max(), 2)
    ax.plot(xs, fit.intercept + fit.slope * xs, "r-", label=f"linear fit, r^2 = {r2:.2f}")
    ax.set_xlabel("path reward (weighted parts observed)")
    ax.set_ylabel("total recognition entropy (nats)")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, opt.out / "fig9.png")
    plt.close(fig)
    summary = {
        "paths": n_paths,
        "r2": r2,
        "r2_parts_count": r2_count,
        "slope": float(fit.slope),
        "p_value": float(fit.pvalue),
        "reward_min": float(reward.min()),
        "reward_max": float(reward.max()),
        "entropy_min": float(entropy.min()),
        "entropy_max": float(entropy.max()),
        "prior_entropy": float(recogniser.db.n_objects * np.log(recogniser.db.n_objects)),
    }
    text = (
        f"# Reward model vs Bayesian recogniser ([S] Fig. 9)\n\n{n_paths} random single-robot "
        f"SOM paths on the perceived high-clutter scene ({prob.n_nodes} parts); database of "
        f"{recogniser.db.n_objects} objects x 8 lidar viewpoints; held-out observations from "
        f"jittered viewpoints. [S]: r^2 = 0.67. r2_parts_count: the same fit against the "
        f"number of parts observed, unweighted.\n\n![fig9](fig9.png)\n\n"
        + markdown_table([summary])
    )
    write_text(opt.out / "summary.md", text)
    print(text)
    return summary


if __name__ == "__main__":
    main()
