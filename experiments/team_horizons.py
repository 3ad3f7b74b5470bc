"""[S] Figs. 13-14: online planning horizons. The SOM team agent with a 15 m, a 45 m and the
full remaining-budget horizon (adapting re-plans every 15 m, sigma0 = 4 then 2, delta = 0.002)
and the greedy nearest-reward baseline, at medium exploration density, ``--runs`` runs each.

    python -m experiments.team_horizons [--quick] [--runs N] [--backend ray] [--out DIR]

Writes rows.csv, fig14.png (primary parts observed per horizon), one strip per setting of its
first run (strip_*.png, [S] Figs. 12-13) and summary.md with one-sided Welch t-tests. The last
line printed is ``full_vs_short_horizon=X``: mean primary reward observed with the full horizon
over the 15 m horizon ([S]: 332 / 267 = 1.24 in its example runs).
"""

from __future__ import annotations

from experiments.team_common import (
    FULL,
    TeamOptions,
    report,
    run_all,
    settings_table,
    task,
    tests_table,
    values,
)
from experiments.team_plots import box

NAME = "team_horizons"


def label(h: float) -> str:
    return "budget" if h == FULL else f"{h:g} m"


def main(argv: list[str] | None = None) -> float:
    opt = TeamOptions.parse(NAME, __doc__, argv)
    horizons = (15.0, FULL) if opt.quick else (15.0, 45.0, FULL)
    tasks = []
    for h in horizons:
        for r in range(opt.runs):
            t = task("som", r, horizon=h)
            if r == 0:
                t["strip"] = str(opt.out / f"strip_h{label(h).replace(' ', '')}.png")
            tasks.append(t)
    # The greedy baseline draws nothing at random: one run is all its runs.
    tasks.append({**task("greedy", 0), "strip": str(opt.out / "strip_greedy.png")})
    rows = run_all(opt, tasks)
    settings = {label(h): {"method": "som", "horizon": h} for h in horizons}
    settings["greedy"] = {"method": "greedy"}
    groups = {name: values(rows, **match) for name, match in settings.items()}
    total = float(rows[0]["primary_total"])
    box(
        groups,
        opt.out / "fig14.png",
        "weighted primary parts observed",
        f"[S] Fig. 14: planning horizons, medium density, total {total:g}",
    )
    pairs = [("budget", "15 m"), ("budget", "45 m"), ("45 m", "15 m"), ("budget", "greedy")]
    ratio = float(groups["budget"].mean() / groups["15 m"].mean())
    report(
        opt,
        "Online planning horizons ([S] Figs. 13-14)",
        f"Default team world (140 x 50 m, 5 robots, 100 m budget), medium exploration density, "
        f"{opt.runs} runs per horizon; total weighted primary parts {total:g}.",
        [
            "![fig14](fig14.png)",
            settings_table(rows, settings),
            "One-sided Welch t-tests:",
            tests_table(groups, pairs),
            f"full_vs_short_horizon = {ratio:.3f} ([S]: 1.24)",
        ],
    )
    print(f"full_vs_short_horizon={ratio:.3f}")
    return ratio


if __name__ == "__main__":
    main()
