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
    groups_of,
    run_all,
    summarise,
    with_strip,
)

NAME = "team_density"


def main(argv: list[str] | None = None) -> float:
    opt = TeamOptions.parse(NAME, __doc__, argv)
    densities = ("low", "high") if opt.quick else ("low", "medium", "high")
    tasks = []
    for method, d in [("som", d) for d in densities] + [("offline", "medium")]:
        tasks += with_strip(opt, f"strip_{method}_{d}.png", method, density=d)
    rows = run_all(opt, tasks)
    settings = {d: {"method": "som", "density": d} for d in densities}
    settings["full information"] = {"method": "offline"}
    pairs = [("high", "low"), ("medium", "low"), ("high", "medium"), ("full information", "high")]
    groups = groups_of(rows, settings)
    share = float(groups["high"].mean() / groups["full information"].mean())
    summarise(
        opt,
        rows,
        settings,
        groups,
        pairs,
        "fig15",
        "[S] Fig. 15: exploration density and full information",
        f"Default team world, full horizon, {opt.runs} runs per setting.",
        [f"high density / full information = {share:.3f} ([S]: 0.95)"],
    )
    print(f"high_density_vs_full_information={share:.3f}")
    return share


if __name__ == "__main__":
    main()
