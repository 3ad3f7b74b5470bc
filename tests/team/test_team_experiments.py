"""Command lines of the team experiments and their statistics helper."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from experiments.team_common import TeamOptions, greater, groups_of, summarise, task, with_strip


@pytest.mark.parametrize("args", [["--runs", "0"], ["--backend", "dask"], ["--nope"]])
def test_bad_options_are_argparse_errors(args):
    with pytest.raises(SystemExit):
        TeamOptions.parse("team_horizons", "", args)


def test_quick_defaults_and_out(tmp_path):
    opt = TeamOptions.parse("team_horizons", "", ["--quick"])
    assert opt.runs == 2 and opt.out.name == "team_horizons_quick"
    assert TeamOptions.parse("x", "", ["--out", str(tmp_path), "--runs", "3"]).runs == 3


def test_task_keys_are_unique_per_setting():
    keys = {
        task(m, r, d, h, a, s, dl)["key"]
        for m in ("som", "greedy")
        for r in range(2)
        for d in ("low", "high")
        for h in (15.0, 0.0)
        for a in (True, False)
        for s in (1.0, 2.0)
        for dl in (0.002, 0.004)
    }
    assert len(keys) == 2 * 2 * 2 * 2 * 2 * 2 * 2
    fast = task("som", 0, fast_replan=True)
    assert fast["key"] not in keys and fast["key"] != task("som", 0)["key"]


def test_greater_is_scipys_one_sided_welch_test():
    a, b = np.array([3.0, 4.0, 5.0, 6.0]), np.array([1.0, 2.0, 2.5, 4.0])
    want = stats.ttest_ind(a, b, equal_var=False).pvalue / 2  # a's mean is the larger
    assert greater(a, b) == pytest.approx(want)
    assert greater(b, a) == pytest.approx(1 - want)
    assert np.isnan(greater(a[:1], b))
    assert greater(np.full(3, 2.0), np.full(3, 1.0)) == 0.0


def test_episode_strip_draws_one_panel_per_snapshot(tiny, tmp_path):
    from matplotlib.image import imread

    from agents.team.episode import run_episode
    from agents.team.planner_agent import SOMTeamAgent, TeamPlannerConfig
    from envs.team import TeamExplorationEnv
    from experiments.team_plots import Recorder, strip

    env = TeamExplorationEnv(tiny)
    agent = SOMTeamAgent(TeamPlannerConfig(delta=0.02, replan_every=3))
    rec = Recorder((0, 3))
    run_episode(env, agent, rec)
    rec.snap(env.world, agent)
    assert [s.step for s in rec.snapshots][:2] == [0, 3] and len(rec.snapshots) == 3
    assert all(len(s.planned) == tiny.n_robots for s in rec.snapshots)
    strip(env.world, rec.snapshots, tmp_path / "three.png", "tiny")
    strip(env.world, rec.snapshots[:1], tmp_path / "one.png", "tiny")
    three, one = imread(tmp_path / "three.png"), imread(tmp_path / "one.png")
    assert three.shape[0] > 2.5 * one.shape[0]  # panels stacked vertically


def test_summarise_writes_the_plot_the_table_and_the_tests(tmp_path):
    opt = TeamOptions.parse("x", "", ["--out", str(tmp_path), "--runs", "3"])
    tasks = with_strip(opt, "strip.png", "som", horizon=15.0)
    assert [t["run"] for t in tasks] == [0, 1, 2] and "strip" in tasks[0]
    assert all("strip" not in t for t in tasks[1:])
    rewards = {"a": [10.0, 12.0, 11.0], "b": [5.0, 9.0, 4.0]}
    rows = [
        {
            "method": m,
            "run": r,
            "primary": v,
            "primary_total": 40.0,
            "goals": 1.0,
            "replan_mean_s": 0.1,
        }
        for m, vs in rewards.items()
        for r, v in enumerate(vs)
    ]
    settings = {"A": {"method": "a"}, "B": {"method": "b"}}
    groups = groups_of(rows, settings)
    assert list(groups["B"]) == rewards["b"]
    summarise(opt, rows, settings, groups, [("A", "B")], "fig", "Title", "Intro.", ["a note"])
    text = (tmp_path / "summary.md").read_text()
    assert (tmp_path / "fig.png").stat().st_size > 0
    assert "Total weighted primary parts 40." in text and "a note" in text
    assert "| A | 3 | 11" in text
    assert f"{greater(groups['A'], groups['B']):.4g}" in text
