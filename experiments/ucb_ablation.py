"""UCB ablation: does removing the UCB term bring Kriegel's failure back? (issue 4, [P] Fig. 14)

    python -m experiments.ucb_ablation                 # LadderScan + StairClimb, 5 seeds, T = 100
    python -m experiments.ucb_ablation --quick         # 30 steps, 2 seeds, half resolution

Agents: ours ([P] Alg. 2), ours without the UCB term, ours taking unused cameras by predicted
information instead of by index (``tie_break``), also with the UCB term scaled by c = 0.5 and
0.25 (``ucb_scale``), Kriegel et al. 2015, ours with the realised-gain correction (with and
without UCB), the non-myopic lookahead planner (with UCB, and without UCB but with the
realised-gain correction), and round-robin / random as information-agnostic references.
Besides the usual IG/S and SC/S, the table reports how the agents spread their acquisitions:
``distinct_cameras`` (cameras used at least once, mean over seeds) and ``top_camera_share``
(share of the steps spent on the most-used camera). Writes ``results/ucb_ablation/``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from experiments.harness import AgentSpec, RunResult
from experiments.scheduling_common import (
    Condition,
    add_scenes_option,
    parser,
    resolve,
    run_conditions,
    runs_of,
    scene_targets,
    write_report,
)
from experiments.scheduling_plots import plot_bars

SCENES = ("LadderScan", "StairClimb")
AGENTS = {
    "ours": AgentSpec("ours", "ours"),
    "ours_no_ucb": AgentSpec("ours_no_ucb", "ours", {"ucb": False}),
    "ours_info_ties": AgentSpec("ours_info_ties", "ours", {"tie_break": "information"}),
    "ours_info_ties_c0.5": AgentSpec(
        "ours_info_ties_c0.5", "ours", {"tie_break": "information", "ucb_scale": 0.5}
    ),
    "ours_info_ties_c0.25": AgentSpec(
        "ours_info_ties_c0.25", "ours", {"tie_break": "information", "ucb_scale": 0.25}
    ),
    "kriegel": AgentSpec("kriegel", "kriegel"),
    "ours_realised": AgentSpec("ours_realised", "ours", {"realised_gain_correction": True}),
    "ours_realised_no_ucb": AgentSpec(
        "ours_realised_no_ucb", "ours", {"ucb": False, "realised_gain_correction": True}
    ),
    "lookahead": AgentSpec("lookahead", "lookahead"),
    "lookahead_realised_no_ucb": AgentSpec(
        "lookahead_realised_no_ucb", "lookahead", {"ucb": False, "realised_gain_correction": True}
    ),
    "round_robin": AgentSpec("round_robin", "round_robin"),
    "random": AgentSpec("random", "random"),
}
COLUMNS = (
    "agent",
    "scene",
    "seeds",
    "entropy_reduction_per_step",
    "entropy_reduction_per_step_std",
    "sc_per_step",
    "sc_per_step_std",
    "distinct_cameras",
    "top_camera_share",
    "planning_time_per_step",
)


def camera_usage(runs: Sequence[RunResult]) -> dict[str, float]:
    """Mean over runs of the distinct cameras used and the most-used camera's share of steps."""
    distinct, top = [], []
    for r in runs:
        used = np.concatenate([np.asarray(c, dtype=np.int64) for c in r.cameras])
        counts = np.bincount(used) if len(used) else np.zeros(1)
        distinct.append(np.count_nonzero(counts))
        top.append(counts.max() / max(len(r.cameras), 1))
    return {"distinct_cameras": float(np.mean(distinct)), "top_camera_share": float(np.mean(top))}


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=5, episode_length=100, quick_length=30)
    add_scenes_option(p, default=list(SCENES))
    p.add_argument("--agents", nargs="+", default=list(AGENTS), choices=list(AGENTS))
    p.add_argument("--time-mode", choices=("fixed", "compute"), default="fixed")
    args = p.parse_args(argv)
    env_kwargs, seeds, out = resolve(args, "ucb_ablation")
    env_kwargs["time_mode"] = args.time_mode
    conditions = [Condition(AGENTS[name]) for name in args.agents]
    scenes = scene_targets(args.scenes, p)
    results, rows = run_conditions(conditions, scenes, seeds, env_kwargs, out, args.backend)
    for row in rows:
        row.update(camera_usage(runs_of(results, row)))
    plot_bars(rows, ["entropy_reduction_per_step", "sc_per_step"], out / "bars.png")
    write_report(
        out,
        "UCB ablation",
        "Ours with and without its UCB term, Kriegel et al., ours with the realised-gain "
        "correction, the lookahead planner, and round-robin / random. `distinct_cameras`: "
        "cameras used at least once; `top_camera_share`: share of the steps that acquired the "
        "most-used camera (a saturating greedy planner shows a high share).",
        rows,
        COLUMNS,
        env_kwargs,
        seeds,
    )


if __name__ == "__main__":
    main()
