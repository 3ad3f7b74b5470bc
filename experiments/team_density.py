"""[S] Fig. 15: exploration goal density. The SOM team agent (full horizon, adapting re-plans
every 15 m, sigma0 = 4 then 2, delta = 0.002) with low, medium and high densities of exploration
goals, and the offline full-information reference (every part known in advance, one plan),
``--runs`` runs each.

    python -m experiments.team_density [--quick] [--runs N] [--backend ray] [--out DIR]

Writes rows.csv, fig15.png, a strip of each setting's first run and summary.md: means, the
high-density runs' reward as a share of the full-information reward ([S]: 95 %) and one-sided
Welch t-tests.
"""

from __future__ import annotations

from experiments.team_common import (
    TeamOptions,
    report,
    run_all,
    settings_table,
    task,
    tests_table,
    values,
)
from experiments.team_plots import box

NAME = "team_density"


def main(argv: list[str] | None = None) -> float:
    opt = TeamOptions.parse(NAME, __doc__, argv)
    densities = ("low", "high") if opt.quick else ("low", "medium", "high")
    settings = [("som", d) for d in densities] + [("offline", "medium")]
    tasks = []
    for method, d in settings:
        for r in range(opt.runs):
            t = task(method, r, density=d)
            if r == 0:
                t["strip"] = str(opt.out / f"strip_{method}_{d}.png")
            tasks.append(t)
    rows = run_all(opt, tasks)
    settings = {d: {"method": "som", "density": d} for d in densities}
    settings["full information"] = {"method": "offline"}
    groups = {name: values(rows, **match) for name, match in settings.items()}
    total = float(rows[0]["primary_total"])
    box(
        groups,
        opt.out / "fig15.png",
        "weighted primary parts observed",
        f"[S] Fig. 15: exploration densities and full information, total {total:g}",
    )
    share = float(groups["high"].mean() / groups["full information"].mean())
    pairs = [("high", "low"), ("medium", "low"), ("high", "medium"), ("full information", "high")]
    report(
        opt,
        "Exploration density and full information ([S] Fig. 15)",
        f"Default team world, full horizon, {opt.runs} runs per setting; total weighted primary "
        f"parts {total:g}.",
        [
            "![fig15](fig15.png)",
            settings_table(rows, settings),
            "One-sided Welch t-tests:",
            tests_table(groups, pairs),
            f"high density / full information = {share:.3f} ([S]: 0.95)",
        ],
    )
    print(f"high_density_vs_full_information={share:.3f}")
    return share


if __name__ == "__main__":
    main()
