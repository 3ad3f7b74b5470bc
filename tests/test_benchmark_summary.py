"""The scene benchmark's tables on fake runs, against hand-computed means, CIs and verdicts."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from experiments import benchmark_summary as bs
from experiments.harness import RunResult


def run(agent: str, scene: str, seed: int, value: float, seen: float | None = None) -> RunResult:
    return RunResult(agent, "x", scene, seed, 0.0, value, 2 * value, seen, 0.0, [], [], [], [])


def row(rows: list[dict], family: str, agent: str) -> dict:
    return next(r for r in rows if r["family"] == family and r["agent"] == agent)


def test_interval_is_scipys_student_t() -> None:
    values = [3.0, 5.0, 4.5, 7.0]
    low, high = stats.t.interval(0.95, 3, loc=np.mean(values), scale=stats.sem(values))
    assert bs.interval(values) == pytest.approx((high - low) / 2)
    assert np.isnan(bs.interval([2.0]))


def test_stratified_interval_by_hand() -> None:
    # a = s²/n: var(1, 2, 3)/3 = 1/3, var(2, 4)/2 = 1; Welch–Satterthwaite
    # dof = (4/3)² / ((1/3)²/2 + 1²/1) = 32/19; SE of the mean of two means = √(4/3)/2.
    expected = stats.t.ppf(0.975, 32 / 19) * np.sqrt(4 / 3) / 2
    assert bs.stratified_interval([[1.0, 2.0, 3.0], [2.0, 4.0]]) == pytest.approx(expected)
    assert np.isnan(bs.stratified_interval([[1.0, 2.0], [3.0]]))


def mixed() -> dict[str, list[RunResult]]:
    """Family f: round-robin and ours on 2 scenes × 3 seeds, the oracle on seed 0 only."""
    runs = []
    for s, scene in enumerate(("f_test_0", "f_test_1")):
        for seed in range(3):
            runs.append(run("round_robin", scene, seed, 10.0 + s + seed, seen=2.0 + seed))
            runs.append(run("ours", scene, seed, 20.0 + s + seed, seen=None if seed else 1.0))
        runs.append(run("greedy_oracle", scene, 0, 40.0 + 10 * s))
    return {"f": runs}


def test_mixed_run_counts_are_matched_by_scene_and_seed() -> None:
    rows = bs.summary_rows(mixed())
    rr, ours, oracle = (row(rows, "f", a) for a in ("round_robin", "ours", "greedy_oracle"))
    assert (rr["runs"], ours["runs"], oracle["runs"]) == (6, 6, 2)
    rr_values = [10, 11, 12, 11, 12, 13]
    assert rr["entropy_reduction_per_step"] == pytest.approx(np.mean(rr_values))
    sem = np.std(rr_values, ddof=1) / np.sqrt(6)
    assert rr["ci95"] == pytest.approx(stats.t.ppf(0.975, 5) * sem)
    # Against the oracle only seed 0 counts: round-robin (10 + 11)/2 over (40 + 50)/2.
    assert rr["vs_oracle"] == pytest.approx(10.5 / 45)
    assert ours["vs_oracle"] == pytest.approx(20.5 / 45)
    assert ours["vs_round_robin"] == pytest.approx(np.mean([20, 21, 22, 21, 22, 23]) / 11.5)
    # std (ddof 1) of (40, 50) = √50, n = 2: half-width t(0.975, 1) · 5.
    assert oracle["ci95"] == pytest.approx(stats.t.ppf(0.975, 1) * 5.0)
    assert bs.best_vs_round_robin(mixed()) == ("ours", pytest.approx(21.5 / 11.5))


def test_first_seen_over_the_runs_that_saw_it() -> None:
    rows = bs.summary_rows(mixed())
    rr, ours, oracle = (row(rows, "f", a) for a in ("round_robin", "ours", "greedy_oracle"))
    assert (rr["seen_runs"], ours["seen_runs"], oracle["seen_runs"]) == (6, 2, 0)
    assert rr["first_seen_time"] == pytest.approx(3.0)  # seeds 0, 1, 2 → 2, 3, 4 s
    assert ours["first_seen_time"] == pytest.approx(1.0)
    assert np.isnan(oracle["first_seen_time"])
    # Paired with round-robin where both saw it: seed 0 of both scenes, 1.0 − 2.0.
    assert ours["first_seen_minus_rr"] == pytest.approx(-1.0)
    assert np.isnan(oracle["first_seen_minus_rr"])


def test_all_rows_weight_families_equally() -> None:
    by_family = {
        "a": [run("round_robin", "a_test_0", s, v) for s, v in enumerate((1.0, 3.0))],
        "b": [run("round_robin", "b_test_0", s, v) for s, v in enumerate((10.0, 20.0, 30.0))],
    }
    total = row(bs.summary_rows(by_family), "all", "round_robin")
    assert total["runs"] == 5
    assert total["entropy_reduction_per_step"] == pytest.approx((2.0 + 20.0) / 2)
    assert total["ci95"] == pytest.approx(bs.stratified_interval([[1.0, 3.0], [10.0, 20.0, 30.0]]))


def family(name: str, values: dict[str, list[float]]) -> list[RunResult]:
    return [
        run(agent, f"{name}_test_{i}", 0, v)
        for agent, vs in values.items()
        for i, v in enumerate(vs)
    ]


def test_verdict_non_overlap_target_and_headroom() -> None:
    by_family = {
        # calibrated's CI (mean 13, ±2.5) lies above round-robin's and ours' (mean 10).
        "apart": family(
            "apart",
            {
                "round_robin": [10.0, 10.1, 9.9],
                "ours": [10.0, 10.2, 9.8],
                "calibrated": [13.0, 13.2, 12.8],
                "greedy_oracle": [20.0, 20.0, 20.0],
            },
        ),
        # calibrated is best but its CI overlaps ours'; round-robin reaches 96 % of the oracle.
        "close": family(
            "close",
            {
                "round_robin": [9.6, 9.6, 9.6],
                "ours": [9.0, 11.0, 10.0],
                "calibrated": [10.0, 10.5, 10.0],
                "greedy_oracle": [10.0, 10.0, 10.0],
            },
        ),
    }
    verdicts = {v["family"]: v for v in bs.verdict_rows(bs.summary_rows(by_family))}
    apart, close = verdicts["apart"], verdicts["close"]
    assert apart["best"] == "calibrated" == close["best"]
    assert (apart["above_ours"], apart["above_rr"], apart["reaches_1.15x"]) == ("yes",) * 3
    assert apart["best_vs_round_robin"] == pytest.approx(13.0 / 10.0)
    assert apart["rr_share_of_oracle"] == pytest.approx(0.5)
    assert apart["headroom"] == "headroom"
    assert close["above_ours"] == "no"  # 10.17 ± 0.72 against 10 ± 2.5
    assert close["above_rr"] == "no"  # round-robin's CI has width 0 at 9.6; 10.17 − 0.72 < 9.6
    assert close["reaches_1.15x"] == "no"
    assert close["rr_share_of_oracle"] == pytest.approx(0.96)
    assert close["headroom"] == bs.NO_WIN
    assert "all" in verdicts


def test_verdict_without_an_oracle_or_ours() -> None:
    by_family = {"f": family("f", {"round_robin": [1.0, 2.0], "random": [3.0, 3.5]})}
    (verdict,) = [v for v in bs.verdict_rows(bs.summary_rows(by_family)) if v["family"] == "f"]
    assert verdict["best"] == "random"
    assert verdict["above_ours"] == "n/a" and verdict["headroom"] == "no oracle"
    assert verdict["above_rr"] == "no"  # round-robin's CI with 2 runs is ± 6.35


def test_headroom_rows_share_columns_when_families_lack_agents() -> None:
    by_family = {
        "a": family("a", {"round_robin": [1.0], "greedy_oracle": [2.0], "learned": [1.5]}),
        "b": family("b", {"round_robin": [1.0], "greedy_oracle": [4.0]}),
    }
    table = {r["family"]: r for r in bs.headroom_rows(bs.summary_rows(by_family))}
    assert table["a"]["learned share"] == pytest.approx(0.75)
    assert np.isnan(table["b"]["learned share"])
    assert table["b"]["round_robin share"] == pytest.approx(0.25)
    assert list(table["a"]) == list(table["b"])


def test_verdict_judges_only_agents_with_a_ci() -> None:
    by_family = {
        "f": family("f", {"round_robin": [1.0, 1.2], "calibrated": [2.0, 2.2]})
        + [run("learned", "f_test_0", 0, 9.0)]  # one run, no CI: not judged
    }
    (verdict,) = [v for v in bs.verdict_rows(bs.summary_rows(by_family)) if v["family"] == "f"]
    assert verdict["best"] == "calibrated"
