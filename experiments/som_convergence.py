"""[S] Fig. 5: convergence and anytime behaviour of the best solution over epochs for 10 trials
(planner seeds) on one random [S] §5.2 environment.

Reports, per trial, the epoch after which the best reward never changes again, the epoch the
planner declared convergence, and 1 / delta (the guaranteed bound of [S] Lemma 2).

    python -m experiments.som_convergence [--quick] [--backend ray]
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from agents.som.generator import random_environment  # noqa: E402
from agents.som.planner import SOMConfig, SOMPlanner  # noqa: E402
from envs.result_files import markdown_table, save_figure, write_text  # noqa: E402
from experiments.som_common import (  # noqa: E402
    Row,
    RunOptions,
    Task,
    run_tasks,
)

NAME = "som_convergence"
ENV_SEED = 0


def run_task(task: Task) -> list[Row]:
    problem = random_environment(ENV_SEED)
    # Run on to 1 / delta (no early stop) so the curves show that nothing changes afterwards.
    cfg = SOMConfig(
        sigma0=task["sigma0"],
        delta=task["delta"],
        seed=task["trial"],
        max_epochs=task["max_epochs"],
        stop_on_convergence=False,
    )
    times: list[float] = []
    result = SOMPlanner(cfg).plan(problem, callback=lambda info: times.append(info.elapsed))
    rows = []
    for e, (best, cur) in enumerate(zip(result.best_history, result.reward_history, strict=True)):
        rows.append(
            {
                "key": task["key"],
                "trial": task["trial"],
                "epoch": e + 1,
                "best": best,
                "reward": cur,
                "elapsed_s": times[e],
                "total": problem.total_reward,
                "stop": result.stop_reason,
                "converged_epoch": result.converged_epoch or "",
            }
        )
    return rows


def main(argv: list[str] | None = None) -> None:
    opt = RunOptions.parse(NAME, __doc__, argv, n_envs=None)  # one environment
    n_trials = 3 if opt.quick else 10
    SOMPlanner(SOMConfig(delta=0.2)).plan(random_environment(1))  # load compiled kernels first
    tasks = [
        {
            "key": f"t{t}",
            "trial": t,
            "sigma0": opt.sigma0,
            "delta": opt.delta,
            "max_epochs": 200 if opt.quick else None,
        }
        for t in range(n_trials)
    ]
    rows = run_tasks(opt.out / "rows.csv", tasks, run_task, opt.backend)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    summary = []
    for t in range(n_trials):
        sel = sorted((r for r in rows if int(r["trial"]) == t), key=lambda r: int(r["epoch"]))
        epochs = np.array([int(r["epoch"]) for r in sel])
        best = np.array([float(r["best"]) for r in sel])
        elapsed = np.array([float(r["elapsed_s"]) for r in sel])
        total = float(sel[0]["total"])
        network = np.array([float(r["reward"]) for r in sel])
        changes = np.flatnonzero(np.diff(best) != 0)
        settled = int(epochs[changes[-1] + 1]) if changes.size else int(epochs[0])
        conv = int(sel[0]["converged_epoch"]) if sel[0]["converged_epoch"] else None
        ax1.step(epochs, best / total, where="post", lw=1)
        ax2.step(elapsed * 1000, best / total, where="post", lw=1)
        summary.append(
            {
                "trial": t,
                "final_ratio": best[-1] / total,
                "best_settled_epoch": settled,
                "converged_epoch": conv if conv is not None else "never",
                "network_changes_after": "-"
                if conv is None
                else int(np.sum(np.diff(network[conv - 1 :]) != 0)),
                "epochs_run": int(epochs[-1]),
                "wall_s_to_convergence": float(elapsed[conv - 1]) if conv else float("nan"),
                "one_over_delta": 1.0 / opt.delta,
            }
        )
    ax1.set_xlabel("epoch (log scale)")
    ax1.set_xscale("log")
    ax2.set_xscale("log")
    ax2.set_xlabel("wall time (ms, log scale)")
    for ax in (ax1, ax2):
        ax.set_ylabel("best reward / total reward")
        ax.grid(alpha=0.3)
    fig.suptitle(f"Best solution over {n_trials} trials, one environment ({opt.settings})")
    fig.tight_layout()
    save_figure(fig, opt.out / "convergence.png")
    plt.close(fig)
    settled = [s["best_settled_epoch"] for s in summary]
    text = (
        f"# Convergence of the SOM ([S] Fig. 5)\n\nEnvironment seed {ENV_SEED}, {n_trials} "
        f"trials, {opt.settings}. The best reward stops changing by epoch {max(settled)} at the "
        f"latest (median {int(np.median(settled))}), against the bound 1/delta = "
        f"{1 / opt.delta:g}. Runs continue to 1/delta without early stopping; "
        "network_changes_after counts changes of the network's reward after the epoch the "
        "convergence test first held.\n\n![convergence](convergence.png)\n\n"
        + markdown_table(summary)
    )
    write_text(opt.out / "summary.md", text)
    print(text)


if __name__ == "__main__":
    main()
