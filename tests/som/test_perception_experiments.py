import csv

import numpy as np
import pytest

from agents.som import PathMode, Robot, SOMConfig, SOMPlanner
from agents.som.io import problem_from_dict
from experiments import som_perception, som_perception_decmcts, som_perception_validation
from experiments.som_perception_common import SCENARIOS, full_coverage_budget, problem_data
from tests.som.perception_scene import small_scene


def _problem(robots):
    small = small_scene()
    return small.perception.problem(robots, small.scene.bounds)


def test_scenarios_are_the_four_of_fig10():
    assert [(s.clutter, len(s.speeds)) for s in SCENARIOS] == [
        ("low", 1),
        ("medium", 2),
        ("high", 3),
        ("high", 5),
    ]
    b = SCENARIOS[1].robots(10.0)
    assert [r.budget for r in b] == [10.0, 20.0]
    assert [r.speed for r in SCENARIOS[2].robots(10.0)] == [2.0, 1.5, 1.0]


def test_fig10_task_plans_a_feasible_closed_loop():
    prob = _problem([Robot(1.0, 30.0)])
    data = problem_data(prob)
    assert problem_from_dict(data).total_reward == prob.total_reward
    task = {
        "key": "a_t0",
        "scenario": "a",
        "trial": 0,
        "problem": data,
        "sigma0": 1.0,
        "delta": 0.01,
    }
    (row,) = som_perception.run_task(task)
    assert 0 < row["reward"] <= row["total"] == prob.total_reward
    assert row["ratio"] == row["reward"] / row["total"]


def test_full_coverage_budget_is_just_enough():
    def problem_for(budget):
        return _problem([Robot(1.0, budget), Robot(1.0, budget)])

    def config(seed):
        return SOMConfig(seed=seed, delta=0.01)

    budget = full_coverage_budget(problem_for, (0,), 5.0, config, refinements=3)
    prob = problem_for(budget)
    assert SOMPlanner(config(0)).plan(prob).plan.reward == prob.total_reward
    # A budget below the search's lower bracket does not cover everything.
    low = problem_for(budget / 1.15)
    assert SOMPlanner(config(0)).plan(low).plan.reward < low.total_reward


def test_decmcts_and_validation_tasks_run_on_a_perceived_problem():
    starts = ((10.0, 12.0), (12.0, 12.0))
    prob = _problem([Robot(1.0, 25.0, PathMode.FIXED_START, start=s) for s in starts])
    base = {
        "trial": 0,
        "problem": problem_data(prob),
        "sigma0": 1.0,
        "delta": 0.01,
        "mcts": {"rounds": 2, "iterations": 10},
    }
    (som,) = som_perception_decmcts.run_task({"key": "s", "method": "som", "prm": 0, **base})
    (mc,) = som_perception_decmcts.run_task({"key": "m", "method": "decmcts", "prm": 30, **base})
    assert 0 < som["reward"] <= prob.total_reward and 0 <= mc["reward"] <= prob.total_reward
    (row,) = som_perception_validation.run_task(
        {
            "key": "p0",
            "trial": 0,
            "budget": 30.0,
            "sigma0": 1.0,
            "delta": 0.01,
            "problem": problem_data(_problem([Robot(1.0, 30.0)])),
        }
    )
    path = som_perception_validation._path(row["path"])
    assert path.shape[1] == 2 and len(path) >= 1 and row["reward"] > 0


@pytest.mark.slow
def test_quick_fig10_run_writes_its_outputs_and_the_headline(tmp_path, capsys):
    out = tmp_path / "sp"
    summary = som_perception.main(["--quick", "--n-envs", "1", "--out", str(out)])
    assert len(summary) == 4
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("mean_reward_fraction=")
    frac = float(last.split("=")[1])
    assert frac == pytest.approx(np.mean([s["fraction"] for s in summary]), abs=1e-4)
    for name in ("rows.csv", "summary.md", "fig10.png", "fig8_region.png", "scan_high.npz"):
        assert (out / name).exists()
    with (out / "rows.csv").open() as f:
        assert len(list(csv.DictReader(f))) == 4


@pytest.mark.slow
def test_quick_fig11_and_fig9_runs(tmp_path):
    rows = som_perception_decmcts.main(["--quick", "--n-envs", "1", "--out", str(tmp_path / "d")])
    assert [r["prm_vertices"] for r in rows] == [50, 200]
    s = som_perception_validation.main(["--quick", "--n-envs", "4", "--out", str(tmp_path / "v")])
    assert 0 <= s["r2"] <= 1 and (tmp_path / "v" / "fig9.png").exists()
