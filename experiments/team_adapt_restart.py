"""[S] Fig. 16: adapting the previous solution vs restarting when re-planning, over
(sigma0, delta) in {1, 2, 4} x {0.002, 0.004}. The SOM team agent with the full horizon at
medium density; every first plan uses sigma0 = 4 with the setting's delta, every re-plan the
setting's sigma0, either from the previous paths (adapt) or from fresh initial paths
(restart); ``--runs`` runs each.

    python -m experiments.team_adapt_restart [--quick] [--runs N] [--backend ray] [--out DIR]

Beside [S]'s grid, ``adapt 2/0.002 fast`` re-plans with
:meth:`agents.team.planner_agent.TeamPlannerConfig.fast_replan` (first plan sigma0 = 4, delta =
0.002; re-plans sigma0 = 2, delta = 0.004, each stopped at its freeze epoch, 43): the re-plan
setting of ``experiments.bench.bench_team``'s headline, run through whole episodes.

Writes rows.csv, fig16.png (primary parts observed per setting), fig16_time.png (mean wall time
per re-plan) and summary.md with, per setting, the one-sided Welch t-test adapt > restart, and
restart (2, 0.004) > restart (1, 0.004) ([S] reports p < 0.001 for both); for the fast setting,
whether it loses against [S]'s default (adapt 2/0.002 > fast) and its mean re-plan time over
that of restarting (2/0.002) and of the default.
"""

from __future__ import annotations

import numpy as np

from experiments.team_common import (
    TeamOptions,
    groups_of,
    run_all,
    settings_table,
    summarise,
    task,
)
from experiments.team_plots import box

NAME = "team_adapt_restart"
DEFAULT = (2.0, 0.002)  # [S]'s re-plan setting, in the quick run too
FAST = "adapt 2/0.002 fast"


def main(argv: list[str] | None = None) -> list[dict]:
    opt = TeamOptions.parse(NAME, __doc__, argv)
    grid = (
        ((1.0, 0.004), (2.0, 0.004))
        if opt.quick
        else tuple((s, d) for d in (0.002, 0.004) for s in (1.0, 2.0, 4.0))
    )
    grid = tuple(dict.fromkeys((*grid, DEFAULT)))
    tasks = [
        task("som", r, adapt=a, sigma0=s, delta=d)
        for s, d in grid
        for a in (True, False)
        for r in range(opt.runs)
    ]
    tasks += [task("som", r, fast_replan=True) for r in range(opt.runs)]
    rows = run_all(opt, tasks)
    settings = {
        f"{'adapt' if a else 'restart'} {s:g}/{d:g}": {
            "method": "som",
            "sigma0": s,
            "delta": d,
            "adapt": a,
            "fast_replan": False,
        }
        for s, d in grid
        for a in (True, False)
    }
    settings[FAST] = {"method": "som", "sigma0": 2.0, "delta": 0.002, "fast_replan": True}
    groups = groups_of(rows, settings)
    times = groups_of(rows, settings, "replan_mean_s")
    box(times, opt.out / "fig16_time.png", "mean wall time per re-plan (s)", "re-plan runtime")
    pairs = [(f"adapt {s:g}/{d:g}", f"restart {s:g}/{d:g}") for s, d in grid]
    pairs += [
        ("restart 2/0.004", "restart 1/0.004"),
        ("adapt 2/0.002", FAST),
        (FAST, "restart 2/0.002"),
    ]
    fast_time = float(np.mean(times[FAST]))
    summarise(
        opt,
        rows,
        settings,
        groups,
        pairs,
        "fig16",
        "[S] Fig. 16: adapting vs restarting when re-planning",
        f"Default team world, full horizon, medium density, {opt.runs} runs per setting. "
        "Settings are sigma0/delta; [S] reports p < 0.001 for each adapt > restart and for "
        "restart 2/0.004 > restart 1/0.004.",
        [
            f"Mean re-plan time of `{FAST}` over restarting (2/0.002): "
            f"`fast_replan_vs_restart_time={fast_time / np.mean(times['restart 2/0.002']):.3f}`; "
            f"over adapting (2/0.002): {fast_time / np.mean(times['adapt 2/0.002']):.3f}."
        ],
        ["fig16_time.png"],
    )
    return settings_table(rows, settings)


if __name__ == "__main__":
    main()
