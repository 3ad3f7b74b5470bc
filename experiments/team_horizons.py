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
    groups_of,
    run_all,
    summarise,
    task,
    with_strip,
)

NAME = "team_horizons"


def label(h: float) -> str:
    return "budget" if h == FULL else f"{h:g} m"


def main(argv: list[str] | None = None) -> float:
    opt = TeamOptions.parse(NAME, __doc__, argv)
    horizons = (15.0, FULL) if opt.quick else (15.0, 45.0, FULL)
    tasks = []
    for h in horizons:
        tasks += with_strip(opt, f"strip_h{label(h).replace(' ', '')}.png", "som", horizon=h)
    # The greedy baseline draws nothing at random: one run is all its runs.
    tasks.append({**task("greedy", 0), "strip": str(opt.out / "strip_greedy.png")})
    rows = run_all(opt, tasks)
    settings = {label(h): {"method": "som", "horizon": h} for h in horizons}
    settings["greedy"] = {"method": "greedy"}
    pairs = [("budget", "15 m"), ("budget", "45 m"), ("45 m", "15 m"), ("budget", "greedy")]
    groups = groups_of(rows, settings)
    ratio = float(groups["budget"].mean() / groups["15 m"].mean())
    summarise(
        opt,
        rows,
        settings,
        groups,
        pairs,
        "fig14",
        "[S] Figs. 13-14: online planning horizons",
        f"Default team world (140 x 50 m, 5 robots, 100 m budget), medium exploration density, "
        f"{opt.runs} runs per horizon.",
        [f"full_vs_short_horizon = {ratio:.3f} ([S]: 1.24)"],
    )
    print(f"full_vs_short_horizon={ratio:.3f}")
    return ratio


if __name__ == "__main__":
    main()
