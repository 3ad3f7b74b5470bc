"""Shared machinery of the SOM experiments: resumable CSV rows, local/ray fan-out, paired
one-sided t-tests, box plots and Markdown reports, all written atomically.

Every experiment is a list of independent tasks (dicts of JSON-able parameters with a unique
``key``); ``run_tasks`` skips the tasks whose rows are already in the CSV, made from the same
parameters by the same code (each row carries a ``task_digest``), runs the rest with progress
output and rewrites the CSV (temporary file + os.replace) after each finished task, so an
interrupted run resumes where it stopped.
"""

from __future__ import annotations

import argparse
import csv
import functools
import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402
from tqdm import tqdm  # noqa: E402

from agents.som.generator import EnvConfig, random_environment  # noqa: E402
from agents.som.plan import Plan  # noqa: E402
from agents.som.planner import SOMConfig  # noqa: E402
from agents.som.problem import Problem  # noqa: E402
from envs.cli_types import positive_float, positive_int  # noqa: E402
from envs.provenance import ROOT, code_version  # noqa: E402
from envs.result_files import markdown_table, save_figure, write_csv, write_text  # noqa: E402
from experiments.backends import BACKENDS, map_tasks  # noqa: E402

Row = dict[str, Any]
Task = dict[str, Any]

# The SOM planner and every SOM experiment module (their task functions and method tables).
SOM_CODE = (
    "agents/som",
    *(p.relative_to(ROOT).as_posix() for p in sorted(ROOT.glob("experiments/som_*.py"))),
)


@dataclass(frozen=True)
class RunOptions:
    """Command-line options common to the SOM experiments."""

    quick: bool
    backend: str
    out: Path
    n_envs: int | None
    sigma0: float
    delta: float

    def som_config(self, seed: int, **kw: Any) -> SOMConfig:
        return SOMConfig(sigma0=self.sigma0, delta=self.delta, seed=seed, **kw)

    @property
    def settings(self) -> str:
        return f"sigma0 = {self.sigma0:g}, delta = {self.delta:g}"

    @classmethod
    def parse(
        cls,
        name: str,
        description: str,
        argv: list[str] | None = None,
        n_envs: str | None = "number of random environments",
    ) -> RunOptions:
        """The shared options; ``n_envs`` is the help of ``--n-envs``, None where the
        experiment has no such count (the option is then refused)."""
        ap = argparse.ArgumentParser(prog=f"python -m experiments.{name}", description=description)
        ap.add_argument("--quick", action="store_true", help="small settings for a smoke run")
        ap.add_argument("--backend", choices=BACKENDS, default="local")
        ap.add_argument("--out", type=Path, default=None, help=f"default results/{name}")
        if n_envs is not None:
            ap.add_argument("--n-envs", type=positive_int, default=None, help=n_envs)
        ap.add_argument(
            "--sigma0", type=positive_float, default=1.0, help="SOM sigma0 ([S] §5.2: 1)"
        )
        ap.add_argument("--delta", type=float, default=0.001, help="SOM delta ([S] §5.2: 0.001)")
        a = ap.parse_args(argv)
        try:
            SOMConfig(sigma0=a.sigma0, delta=a.delta)  # validates both
        except ValueError as error:
            ap.error(str(error).replace("SOMConfig.", "--"))
        tag = "" if (a.sigma0, a.delta) == (1.0, 0.001) else f"_s{a.sigma0:g}_d{a.delta:g}"
        out = a.out or Path("results") / (name + tag + ("_quick" if a.quick else ""))
        return cls(a.quick, a.backend, out, getattr(a, "n_envs", None), a.sigma0, a.delta)


def read_rows(path: Path) -> list[Row]:
    if not path.exists():
        return []
    with path.open() as f:
        return [dict(r) for r in csv.DictReader(f)]


def write_rows(path: Path, rows: list[Row]) -> None:
    """Write ``rows`` as CSV atomically, with the union of their keys as columns."""
    fields: list[str] = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    write_csv(path, rows, fields)


def task_digest(task: Task, code: str) -> str:
    """Short digest of a task's parameters (JSON) and the code version that runs it."""
    text = json.dumps(task, sort_keys=True, default=str) + code
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def run_tasks(
    csv_path: Path,
    tasks: list[Task],
    fn: Callable[[Task], list[Row]],
    backend: str = "local",
    code_paths: tuple[str, ...] = SOM_CODE,
) -> list[Row]:
    """Run the tasks that have no rows in the CSV from the same parameters and code (the files
    under ``code_paths``); returns the rows of all the tasks (old and new) as read back from the
    CSV, i.e. with string values.

    Rows of a task's key made from other parameters or by other code are dropped and the task
    rerun (the count is printed); rows of keys not in ``tasks`` are kept.
    """
    code = code_version(code_paths)
    digests = {t["key"]: task_digest(t, code) for t in tasks}
    stored = read_rows(csv_path)
    rows = [
        r for r in stored if digests.get(r["key"], r.get("task_digest")) == r.get("task_digest")
    ]
    if len(rows) < len(stored):
        print(f"{len(stored) - len(rows)} rows in {csv_path} came from other settings or code")
    done = {r["key"] for r in rows}
    todo = [t for t in tasks if t["key"] not in done]
    results = map_tasks(fn, todo, backend)
    for _, new in tqdm(results, total=len(todo), desc=csv_path.parent.name, unit="task"):
        rows.extend({**r, "task_digest": digests[r["key"]]} for r in new)
        write_rows(csv_path, rows)
    keys = {t["key"] for t in tasks}
    # Re-read so that resumed and fresh rows alike come back as CSV strings.
    return [r for r in read_rows(csv_path) if r["key"] in keys]


def paired_test(a: np.ndarray, b: np.ndarray) -> float:
    """One-sided paired t-test p-value for mean(a) > mean(b) ([S] §5.2)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2 or np.all(a == b):
        return 1.0
    return float(stats.ttest_rel(a, b, alternative="greater").pvalue)


def compare(
    rows: list[Row], group: str, methods: tuple[str, str], value: str = "ratio"
) -> list[Row]:
    """Per value of ``group``: mean of ``value`` for both methods (paired by env) and p-value."""
    out = []
    for g in sorted({float(r[group]) for r in rows}):
        sel = [r for r in rows if float(r[group]) == g]
        by = {m: {r["env"]: float(r[value]) for r in sel if r["method"] == m} for m in methods}
        envs = sorted(set(by[methods[0]]) & set(by[methods[1]]))
        a = np.array([by[methods[0]][e] for e in envs])
        b = np.array([by[methods[1]][e] for e in envs])
        out.append(
            {
                group: g,
                "n_envs": len(envs),
                f"mean_{methods[0]}": float(a.mean()) if envs else float("nan"),
                f"mean_{methods[1]}": float(b.mean()) if envs else float("nan"),
                "mean_diff": float((a - b).mean()) if envs else float("nan"),
                "wins": int(np.sum(a > b)),
                "ties": int(np.sum(a == b)),
                "p_one_sided": paired_test(a, b),
            }
        )
    return out


def boxplot(
    rows: list[Row],
    group: str,
    methods: tuple[str, ...],
    path: Path,
    xlabel: str,
    value: str = "ratio",
    ylabel: str = "reward / total reward",
) -> None:
    """Side-by-side box plots per group value, as in [S] Fig. 6."""
    groups = sorted({float(r[group]) for r in rows})
    fig, ax = plt.subplots(figsize=(7, 4))
    width = 0.8 / len(methods)
    for j, m in enumerate(methods):
        data = [
            [float(r[value]) for r in rows if r["method"] == m and float(r[group]) == g]
            for g in groups
        ]
        pos = np.arange(len(groups)) + (j - (len(methods) - 1) / 2) * width
        bp = ax.boxplot(
            data, positions=pos, widths=width * 0.9, patch_artist=True, showfliers=False
        )
        for patch in bp["boxes"]:
            patch.set_facecolor(f"C{j}")
            patch.set_alpha(0.6)
        ax.plot([], [], color=f"C{j}", lw=6, alpha=0.6, label=m)
    ax.set_xticks(np.arange(len(groups)), [f"{g:g}" for g in groups])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


# -- paired two-method comparisons over random environments ([S] Fig. 6) ----------------------

Method = Callable[[Problem, SOMConfig], Plan]


@dataclass(frozen=True)
class Sweep:
    """One axis of a comparison: ``env(value)`` gives the environment config for each value.
    ``env`` must be a module-level function so tasks can be shipped to ray workers."""

    group: str
    label: str
    values: tuple[float, ...]
    quick_values: tuple[float, ...]
    env: Callable[[float], EnvConfig]


def _comparison_task(task: Task, sweep: Sweep, methods: dict[str, Method]) -> list[Row]:
    problem = random_environment(task["env"], sweep.env(task["value"]))
    cfg = SOMConfig(sigma0=task["sigma0"], delta=task["delta"], seed=task["env"])
    total = problem.total_reward
    rows = []
    for name, method in methods.items():
        plan = method(problem, cfg)
        rows.append(
            {
                "key": task["key"],
                "env": task["env"],
                sweep.group: task["value"],
                "method": name,
                "reward": plan.reward,
                "total": total,
                "ratio": plan.reward / total,
            }
        )
    return rows


def run_comparison(
    name: str,
    title: str,
    doc: str,
    sweeps: list[Sweep],
    methods: dict[str, Method],
    argv: list[str] | None = None,
) -> dict[str, list[Row]]:
    """Run every sweep over the environments for both methods; write rows.csv per sweep, a box
    plot per sweep and summary.md with one-sided paired t-tests (first method > second)."""
    opt = RunOptions.parse(name, doc, argv)
    n_envs = opt.n_envs or (8 if opt.quick else 100)
    pair = tuple(methods)
    assert len(pair) == 2, "a comparison has exactly two methods"
    text = [
        f"# {title}\n\n{n_envs} random environments ([S] §5.2 generator) per setting, "
        f"{opt.settings}; ratio = reward / total reward; p = one-sided paired t-test for "
        f"{pair[0]} > {pair[1]}.\n"
    ]
    summaries = {}
    for sweep in sweeps:
        values = sweep.quick_values if opt.quick else sweep.values
        tasks = [
            {
                "key": f"{sweep.group}{v:g}_e{e}",
                "env": e,
                "value": v,
                "sigma0": opt.sigma0,
                "delta": opt.delta,
            }
            for v in values
            for e in range(n_envs)
        ]
        fn = functools.partial(_comparison_task, sweep=sweep, methods=methods)
        rows = run_tasks(opt.out / f"rows_{sweep.group}.csv", tasks, fn, opt.backend)
        summary = compare(rows, sweep.group, pair)  # type: ignore[arg-type]
        boxplot(rows, sweep.group, pair, opt.out / f"{sweep.group}.png", sweep.label)
        text.append(
            f"\n## {sweep.label}\n\n![{sweep.group}]({sweep.group}.png)\n\n"
            + markdown_table(summary)
        )
        summaries[sweep.group] = summary
        print(f"{sweep.label}\n{markdown_table(summary)}")
    write_text(opt.out / "summary.md", "".join(text))
    return summaries
