"""The scene benchmark's tables: means with 95 % CIs, ratios on matched runs, verdicts, headroom.

Input: runs per family (:class:`~experiments.harness.RunResult`, any agents, any run counts).
A *run key* is (scene, seed). Agents may have been run on different keys (the oracle on fewer
seeds, say), so every ratio between two agents is taken on the keys both have (per key the
mean of its runs, then the mean over the common keys), while an agent's own mean and CI use
all its runs. With equal key sets this is the plain ratio of means.

- :func:`summary_rows`: per (family, agent) the mean entropy reduction per step (bits) with
  its 95 % Student-t CI over the runs, × round-robin, × oracle, SC/S, the object's first-seen
  time (mean over the runs that saw it, how many did, and the paired difference to
  round-robin on the keys where both saw it); per agent an ``all`` row: the mean of its family
  means with a stratified CI (each family weighted equally, Welch–Satterthwaite degrees of
  freedom), the means of the family ratios.
- :func:`verdict_rows`: per family and overall, the best non-oracle scheduler against ours and
  round-robin (is its CI entirely above theirs?), and the headroom flag where round-robin
  reaches ≥ 95 % of the greedy oracle ("little headroom, no win claimed").
- :func:`best_vs_round_robin`: the headline, over every matched run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import stats

from experiments.harness import RunResult

REFERENCE, ORACLE, OURS = "round_robin", "greedy_oracle", "ours"
# Learned policies (the headline leaves them out): the RL scheduler and the learned branch's.
LEARNED = ("rl", "learned", "learned_sampled")
HEADROOM_AGENTS = ("round_robin", "random", "ours", "calibrated")
LITTLE_HEADROOM = 0.95  # round-robin's share of the oracle above which no win is claimed
TARGET = 1.15  # issue 19: the best non-oracle scheduler's entropy reduction over round-robin's
NO_WIN = "little headroom, no win claimed"


def interval(values: Sequence[float]) -> float:
    """Half-width of the 95 % Student-t confidence interval of the mean (nan for one value)."""
    x = np.asarray(values, dtype=float)
    if len(x) < 2:
        return float("nan")
    return float(stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x)))


def stratified_interval(groups: Sequence[Sequence[float]]) -> float:
    """Half-width of the 95 % CI of the mean of the group means (each group weighted 1/G):
    standard error ``√(Σ s_g²/n_g) / G``, Student t with Welch–Satterthwaite degrees of
    freedom; nan if a group has fewer than two values."""
    if not groups or any(len(g) < 2 for g in groups):
        return float("nan")
    a = np.array([np.var(g, ddof=1) / len(g) for g in groups])
    if a.sum() == 0:
        return 0.0
    dof = a.sum() ** 2 / np.sum(a**2 / (np.array([len(g) for g in groups]) - 1))
    return float(stats.t.ppf(0.975, dof) * np.sqrt(a.sum()) / len(groups))


def _by_key(runs: Sequence[RunResult], metric: str) -> dict[tuple[str, int], float]:
    """Per run key (scene, seed): the mean of ``metric`` over its runs."""
    keyed: dict[tuple[str, int], list[float]] = {}
    for r in runs:
        keyed.setdefault((r.scene, r.seed), []).append(getattr(r, metric))
    return {k: float(np.mean(v)) for k, v in keyed.items()}


def matched_ratio(runs: Sequence[RunResult], reference: Sequence[RunResult]) -> float:
    """Mean entropy reduction per step of ``runs`` over ``reference``'s, on their common keys
    (nan if none or the reference's mean is 0)."""
    mine = _by_key(runs, "entropy_reduction_per_step")
    base = _by_key(reference, "entropy_reduction_per_step")
    common = sorted(set(mine) & set(base))
    denominator = float(np.mean([base[k] for k in common])) if common else 0.0
    if not denominator:
        return float("nan")
    return float(np.mean([mine[k] for k in common])) / denominator


def first_seen_minus_reference(runs: Sequence[RunResult], reference: Sequence[RunResult]) -> float:
    """Mean of (first-seen time − the reference's), s, over the keys where both saw the
    object (nan if there are none); negative = seen earlier."""
    mine = _by_key(
        [r for r in runs if r.object_first_seen_time is not None], "object_first_seen_time"
    )
    base = _by_key(
        [r for r in reference if r.object_first_seen_time is not None], "object_first_seen_time"
    )
    common = sorted(set(mine) & set(base))
    return float(np.mean([mine[k] - base[k] for k in common])) if common else float("nan")


def _agent_row(family: str, agent: str, runs: list[RunResult], by_agent: Mapping) -> dict:
    values = [r.entropy_reduction_per_step for r in runs]
    seen = [r.object_first_seen_time for r in runs if r.object_first_seen_time is not None]
    reference, oracle = by_agent.get(REFERENCE, []), by_agent.get(ORACLE, [])
    return {
        "family": family,
        "agent": agent,
        "runs": len(runs),
        "entropy_reduction_per_step": float(np.mean(values)),
        "ci95": interval(values),
        "vs_round_robin": matched_ratio(runs, reference),
        "vs_oracle": matched_ratio(runs, oracle),
        "sc_per_step": float(np.mean([r.sc_per_step for r in runs])),
        "first_seen_time": float(np.mean(seen)) if seen else float("nan"),
        "seen_runs": len(seen),
        "first_seen_minus_rr": first_seen_minus_reference(runs, reference),
    }


def summary_rows(by_family: Mapping[str, Sequence[RunResult]]) -> list[dict[str, Any]]:
    """One row per (family, agent) plus an ``all`` row per agent (module docstring)."""
    rows, values = [], {}
    for family, results in by_family.items():
        by_agent: dict[str, list[RunResult]] = {}
        for r in results:
            by_agent.setdefault(r.agent, []).append(r)
        for agent, runs in by_agent.items():
            rows.append(_agent_row(family, agent, runs, by_agent))
            values.setdefault(agent, []).append([r.entropy_reduction_per_step for r in runs])
    for agent in dict.fromkeys(r["agent"] for r in rows):
        own = [r for r in rows if r["agent"] == agent]
        seen = sum(r["seen_runs"] for r in own)
        row = {"family": "all", "agent": agent, "runs": sum(r["runs"] for r in own)}
        for key in ("entropy_reduction_per_step", "vs_round_robin", "vs_oracle", "sc_per_step"):
            row[key] = float(np.mean([r[key] for r in own]))
        row["ci95"] = stratified_interval(values[agent])
        row["first_seen_time"] = (
            sum(r["first_seen_time"] * r["seen_runs"] for r in own if r["seen_runs"]) / seen
            if seen
            else float("nan")
        )
        row["seen_runs"] = seen
        differences = [
            r["first_seen_minus_rr"] for r in own if np.isfinite(r["first_seen_minus_rr"])
        ]
        row["first_seen_minus_rr"] = float(np.mean(differences)) if differences else float("nan")
        rows.append(row)
    return rows


def _bounds(row: Mapping[str, Any] | None) -> tuple[float, float]:
    if row is None:
        return float("nan"), float("nan")
    mean, half = row["entropy_reduction_per_step"], row["ci95"]
    return mean - half, mean + half


def _above(best: Mapping[str, Any], other: Mapping[str, Any] | None) -> str:
    """'yes' if ``best``'s CI lies entirely above ``other``'s, 'no' if not, 'n/a' without
    ``other`` or a CI."""
    low, _ = _bounds(best)
    _, high = _bounds(other)
    if other is None or not (np.isfinite(low) and np.isfinite(high)):
        return "n/a"
    return "yes" if low > high else "no"


def verdict_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per family (and ``all``): the best non-oracle, non-reference agent (by its ratio to
    round-robin on matched runs, among those with a CI where any has one), whether its 95 %
    CI is entirely above ours' and round-robin's, the issue's 1.15× target, round-robin's
    share of the oracle and the headroom flag."""
    table = []
    for family in dict.fromkeys(r["family"] for r in rows):
        own = {r["agent"]: r for r in rows if r["family"] == family}
        eligible = [a for a in own if a not in (ORACLE, REFERENCE)]
        # Only an agent with a CI (two runs or more) can be judged, where there is one.
        judged = [a for a in eligible if np.isfinite(own[a]["ci95"])]
        eligible = judged or eligible
        if not eligible:
            continue
        # Ranked on matched runs (round-robin's keys) where there are any, else by the mean.
        best = max(
            eligible,
            key=lambda a: (
                np.nan_to_num(own[a]["vs_round_robin"], nan=-np.inf),
                own[a]["entropy_reduction_per_step"],
            ),
        )
        share = own[REFERENCE]["vs_oracle"] if REFERENCE in own else float("nan")
        if not np.isfinite(share):
            headroom = "no oracle"
        else:
            headroom = NO_WIN if share >= LITTLE_HEADROOM else "headroom"
        low, high = _bounds(own[best])
        ratio = own[best]["vs_round_robin"]
        table.append(
            {
                "family": family,
                "best": best,
                "best_vs_round_robin": ratio,
                "best_ci": f"{low:.0f}–{high:.0f}",
                "ours_ci": "–" if OURS not in own else "{:.0f}–{:.0f}".format(*_bounds(own[OURS])),
                "rr_ci": "–"
                if REFERENCE not in own
                else "{:.0f}–{:.0f}".format(*_bounds(own[REFERENCE])),
                "above_ours": "n/a" if best == OURS else _above(own[best], own.get(OURS)),
                "above_rr": _above(own[best], own.get(REFERENCE)),
                f"reaches_{TARGET}x": "n/a"
                if not np.isfinite(ratio)
                else ("yes" if ratio >= TARGET else "no"),
                "rr_share_of_oracle": share,
                "headroom": headroom,
            }
        )
    return table


def headroom_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per family: the oracle's entropy reduction per step and each agent's share of it (nan
    where a family lacks the agent: every row has the same columns)."""
    everyone = dict.fromkeys(r["agent"] for r in rows if r["agent"] != ORACLE)
    agents = [a for a in HEADROOM_AGENTS if a in everyone]
    agents += [a for a in everyone if a not in HEADROOM_AGENTS]
    table = []
    for family in dict.fromkeys(r["family"] for r in rows):
        own = {r["agent"]: r for r in rows if r["family"] == family}
        if ORACLE not in own:
            continue
        entry: dict[str, Any] = {
            "family": family,
            "oracle [bits/step]": own[ORACLE]["entropy_reduction_per_step"],
        }
        for agent in agents:
            entry[f"{agent} share"] = own[agent]["vs_oracle"] if agent in own else float("nan")
        table.append(entry)
    return table


def best_vs_round_robin(by_family: Mapping[str, Sequence[RunResult]]) -> tuple[str, float]:
    """The best eligible agent (not the oracle, a learned policy or round-robin) and its mean
    entropy reduction per step over round-robin's, over every run (matched run keys, the
    family in the key)."""
    results = [
        RunResult(**{**r.__dict__, "scene": f"{family}/{r.scene}"})
        for family, runs in by_family.items()
        for r in runs
    ]
    by_agent: dict[str, list[RunResult]] = {}
    for r in results:
        by_agent.setdefault(r.agent, []).append(r)
    eligible = [a for a in by_agent if a not in (ORACLE, REFERENCE, *LEARNED)]
    if REFERENCE not in by_agent or not eligible:
        raise ValueError(f"best_vs_round_robin needs {REFERENCE} and another eligible agent")
    ratios = {a: matched_ratio(by_agent[a], by_agent[REFERENCE]) for a in eligible}
    best = max(eligible, key=lambda a: np.nan_to_num(ratios[a], nan=-np.inf))
    return best, ratios[best]
