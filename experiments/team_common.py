"""Shared machinery of the online team experiments ([S] §7): options, one episode per task,
resumable rows (:func:`experiments.som_common.run_tasks`), box plots and one-sided t-tests.

A task is one episode of the default team world (:class:`envs.team.TeamConfig`: three scenes,
five robots, 100 m budgets) at an exploration density, with one agent: the SOM re-planner
(``som``: a horizon, adapt or restart, sigma0, delta), the offline full-information SOM
reference (``offline``) or the greedy baseline (``greedy``). ``run`` seeds the planner; the
world itself (scan noise, perception) is fixed, as [S] repeats runs on one recorded dataset.
"""

from __future__ import annotations

import argparse
import functools
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

import agents.team  # noqa: F401  (registers the pipeline region model)
from agents.team.episode import EpisodeResult, run_episode
from agents.team.greedy import GreedyTeamAgent
from agents.team.planner_agent import SOMTeamAgent, TeamPlannerConfig
from envs.cli_types import positive_int
from envs.result_files import markdown_table, write_text
from envs.team import TeamConfig, TeamExplorationEnv
from experiments.backends import BACKENDS
from experiments.som_common import Row, Task, run_tasks
from experiments.team_plots import Recorder, box, strip

TEAM_CODE = (
    "envs/team",
    "agents/team",
    "agents/som",
    "experiments/team_common.py",
    "experiments/team_plots.py",
)
FULL = 0.0  # horizon value of "the whole remaining budget" in tasks and rows


@dataclass(frozen=True)
class TeamOptions:
    quick: bool
    backend: str
    out: Path
    runs: int

    @classmethod
    def parse(cls, name: str, description: str, argv: list[str] | None) -> TeamOptions:
        ap = argparse.ArgumentParser(prog=f"python -m experiments.{name}", description=description)
        ap.add_argument("--quick", action="store_true", help="fewer runs and settings")
        ap.add_argument("--backend", choices=BACKENDS, default="local")
        ap.add_argument("--out", type=Path, default=None, help=f"default results/{name}[_quick]")
        ap.add_argument(
            "--runs", type=positive_int, default=None, help="runs per setting ([S]: 10; quick: 2)"
        )
        a = ap.parse_args(argv)
        out = a.out or Path("results") / (name + ("_quick" if a.quick else ""))
        return cls(a.quick, a.backend, out, a.runs or (2 if a.quick else 10))


def task(
    method: str,
    run: int,
    density: str = "medium",
    horizon: float = FULL,
    adapt: bool = True,
    sigma0: float = 2.0,
    delta: float = 0.002,
    fast_replan: bool = False,
) -> Task:
    """One episode's parameters with a unique key. ``fast_replan``: the SOM re-plans with
    :meth:`TeamPlannerConfig.fast_replan` (delta 0.004, stopped at the freeze epoch)."""
    mode = "adapt" if adapt else "restart"
    fast = "_fast" if fast_replan else ""
    key = f"{method}_{density}_h{horizon:g}_{mode}{fast}_s{sigma0:g}_d{delta:g}_r{run}"
    return {
        "key": key,
        "method": method,
        "run": run,
        "density": density,
        "horizon": horizon,
        "adapt": adapt,
        "sigma0": sigma0,
        "delta": delta,
        "fast_replan": fast_replan,
    }


@functools.lru_cache(maxsize=4)
def team_env(density: str) -> TeamExplorationEnv:
    """The default world at ``density``, built once per process (reset per episode)."""
    return TeamExplorationEnv(TeamConfig(density=density))


def make_agent(t: Task) -> SOMTeamAgent | GreedyTeamAgent:
    if t["method"] == "greedy":
        return GreedyTeamAgent()
    fields = dict(
        horizon=None if float(t["horizon"]) == FULL else float(t["horizon"]),
        sigma0=float(t["sigma0"]),
        delta=float(t["delta"]),
        adapt=bool(t["adapt"]),
        full_information=t["method"] == "offline",
        seed=int(t["run"]),
    )
    return SOMTeamAgent(
        TeamPlannerConfig.fast_replan(**fields) if t["fast_replan"] else TeamPlannerConfig(**fields)
    )


def row(t: Task, res: EpisodeResult, wall: float) -> Row:
    times = res.plan_times[1:]  # re-plans only: the first plan has no previous solution
    return {
        **{
            k: t[k]
            for k in (
                "key",
                "method",
                "run",
                "density",
                "horizon",
                "adapt",
                "sigma0",
                "delta",
                "fast_replan",
            )
        },
        "primary": res.primary,
        "primary_total": res.primary_total,
        "goals": res.goals,
        "goals_total": res.goals_total,
        "steps": res.steps,
        "travelled_m": float(np.mean(res.travelled)),
        "n_plans": len(res.plan_times),
        "first_plan_s": res.plan_times[0] if res.plan_times else float("nan"),
        "replan_mean_s": float(np.mean(times)) if times else float("nan"),
        "episode_s": wall,
    }


STRIP_STEPS = (0, 15, 45, 75)  # [S] Fig. 12: initial plans, 15, 45 and 75 m travelled


def run_task(t: Task) -> list[Row]:
    """One episode; a task with a ``strip`` path also draws its snapshots there."""
    env = team_env(t["density"])
    recorder = Recorder(STRIP_STEPS) if t.get("strip") else None
    t0 = time.perf_counter()
    agent = make_agent(t)
    res = run_episode(env, agent, recorder)
    wall = time.perf_counter() - t0
    if recorder is not None:
        recorder.snap(env.world, agent)
        strip(env.world, recorder.snapshots, Path(t["strip"]), t["key"])
    return [row(t, res, wall)]


def run_all(opt: TeamOptions, tasks: list[Task]) -> list[Row]:
    rows = run_tasks(opt.out / "rows.csv", tasks, run_task, opt.backend, TEAM_CODE)
    if any(float(r["primary"]) == 0 for r in rows):
        print("warning: some episodes observed no primary part at all")
    return rows


def values(rows: list[Row], field: str = "primary", **match: Any) -> np.ndarray:
    """``field`` of the rows matching every ``match`` (compared as strings), by run."""
    sel = [r for r in rows if all(str(r[k]) == str(v) for k, v in match.items())]
    return np.array([float(r[field]) for r in sorted(sel, key=lambda r: int(r["run"]))])


def greater(a: np.ndarray, b: np.ndarray) -> float:
    """One-sided Welch t-test p-value for mean(a) > mean(b) (independent runs); NaN with fewer
    than two runs on a side; 0 or 1 when both sides are constant."""
    if a.size < 2 or b.size < 2:
        return float("nan")
    if np.ptp(a) == 0 and np.ptp(b) == 0:
        return 0.0 if a.mean() > b.mean() else 1.0
    return float(stats.ttest_ind(a, b, equal_var=False, alternative="greater").pvalue)


def settings_table(rows: list[Row], settings: dict[str, dict[str, Any]]) -> list[Row]:
    """Per named setting (``values`` matches): runs, primary reward statistics, exploration
    goals and mean re-plan time."""
    out = []
    for name, match in settings.items():
        v = values(rows, **match)
        times = values(rows, "replan_mean_s", **match)
        out.append(
            {
                "setting": name,
                "runs": len(v),
                "mean_primary": float(v.mean()),
                "std": float(v.std(ddof=1)) if len(v) > 1 else float("nan"),
                "min": float(v.min()),
                "max": float(v.max()),
                "mean_goals": float(values(rows, "goals", **match).mean()),
                "mean_replan_s": float(np.nanmean(times)) if np.isfinite(times).any() else np.nan,
            }
        )
    return out


def tests_table(groups: dict[str, np.ndarray], pairs: list[tuple[str, str]]) -> list[Row]:
    """One-sided Welch tests ``a > b`` for the pairs whose groups exist."""
    return [
        {"claim": f"{a} > {b}", "p_one_sided": greater(groups[a], groups[b])}
        for a, b in pairs
        if a in groups and b in groups
    ]


def with_strip(opt: TeamOptions, name: str, method: str, **settings: Any) -> list[Task]:
    """``opt.runs`` tasks ``task(method, run, **settings)``; the first also draws its episode
    strip to ``opt.out / name``."""
    tasks = [task(method, r, **settings) for r in range(opt.runs)]
    tasks[0]["strip"] = str(opt.out / name)
    return tasks


def groups_of(
    rows: list[Row], settings: dict[str, dict[str, Any]], field: str = "primary"
) -> dict[str, np.ndarray]:
    """``field`` (default: the primary reward) of each named setting's runs (``values``
    matches)."""
    return {name: values(rows, field, **match) for name, match in settings.items()}


def summarise(
    opt: TeamOptions,
    rows: list[Row],
    settings: dict[str, dict[str, Any]],
    groups: dict[str, np.ndarray],
    pairs: list[tuple[str, str]],
    figure: str,
    title: str,
    intro: str,
    notes: Sequence[str] = (),
    figures: Sequence[str] = (),
) -> None:
    """Box plot ``figure``.png of each named setting's primary reward (``groups``) and
    summary.md: ``title``, ``intro`` and the total, the plot and ``figures`` (other PNGs in
    ``opt.out``), the settings table, one-sided Welch t-tests of ``pairs`` and ``notes``."""
    total = float(rows[0]["primary_total"])
    box(
        groups,
        opt.out / f"{figure}.png",
        "weighted primary parts observed",
        f"{title}, total {total:g}",
    )
    report(
        opt,
        title,
        f"{intro} Total weighted primary parts {total:g}.",
        [
            *(f"![{Path(f).stem}]({f})" for f in (f"{figure}.png", *figures)),
            settings_table(rows, settings),
            "One-sided Welch t-tests:",
            tests_table(groups, pairs),
            *notes,
        ],
    )


def report(opt: TeamOptions, title: str, intro: str, parts: list[str | list[Row]]) -> str:
    """Write summary.md (title, intro, then Markdown text or tables) and print it."""
    body = [p if isinstance(p, str) else markdown_table(p) for p in parts]
    text = f"# {title}\n\n{intro}\n\n" + "\n\n".join(body) + "\n"
    write_text(opt.out / "summary.md", text)
    print(text)
    return text
