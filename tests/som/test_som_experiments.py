import csv

import numpy as np
import pytest

from experiments import som_common, som_example, som_joint_vs_sequential
from experiments.som_common import RunOptions, compare, paired_test, run_tasks


def test_run_tasks_resumes_and_writes_atomically(tmp_path):
    calls = []

    def fn(task):
        calls.append(task["key"])
        return [{"key": task["key"], "value": task["x"] * 2}]

    path = tmp_path / "out" / "rows.csv"
    tasks = [{"key": f"k{i}", "x": i} for i in range(4)]
    run_tasks(path, tasks[:2], fn)
    rows = run_tasks(path, tasks, fn)
    assert calls == ["k0", "k1", "k2", "k3"]  # the first two were not run again
    assert sorted(r["key"] for r in rows) == ["k0", "k1", "k2", "k3"]
    with path.open() as f:
        assert [int(r["value"]) for r in csv.DictReader(f)] == [0, 2, 4, 6]
    assert [p.name for p in path.parent.iterdir()] == ["rows.csv"]  # no temp files left


def test_run_tasks_reruns_tasks_of_other_parameters_or_code(tmp_path, monkeypatch):
    calls = []

    def fn(task):
        calls.append(task["key"])
        return [{"key": task["key"], "value": task["x"] * 2}]

    path = tmp_path / "rows.csv"
    run_tasks(path, [{"key": "a", "x": 1}, {"key": "b", "x": 2}], fn)
    rows = run_tasks(path, [{"key": "a", "x": 5}], fn)  # same key, other parameters
    assert calls == ["a", "b", "a"] and [int(r["value"]) for r in rows] == [10]
    assert sorted(r["key"] for r in som_common.read_rows(path)) == ["a", "b"]  # b is kept
    run_tasks(path, [{"key": "a", "x": 5}], fn)
    assert calls == ["a", "b", "a"]
    monkeypatch.setattr(som_common, "code_version", lambda paths: "an edited tree")
    run_tasks(path, [{"key": "a", "x": 5}], fn)
    assert calls == ["a", "b", "a", "a"]


def test_ray_backend_without_ray_is_a_clear_error(tmp_path, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray":
            raise ImportError("no ray")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    with pytest.raises(SystemExit, match="--backend local"):
        run_tasks(tmp_path / "r.csv", [{"key": "a"}], lambda t: [t], backend="ray")


def test_paired_test_is_one_sided():
    rng = np.random.default_rng(0)
    b = rng.normal(size=50)
    a = b + 0.5 + 0.1 * rng.normal(size=50)
    assert paired_test(a, b) < 1e-6
    assert paired_test(b, a) > 0.99
    assert paired_test(b, b) == 1.0


def test_compare_pairs_by_environment():
    rows = [
        {"env": e, "g": 1.0, "method": m, "ratio": v}
        for e, (x, y) in enumerate([(0.5, 0.4), (0.6, 0.55), (0.7, 0.6)])
        for m, v in (("a", x), ("b", y))
    ]
    (s,) = compare(rows, "g", ("a", "b"))
    assert s["n_envs"] == 3 and s["wins"] == 3 and s["mean_diff"] == pytest.approx(0.25 / 3)


def test_options_validate_and_name_the_output(capsys):
    opt = RunOptions.parse("som_x", "doc", ["--quick", "--sigma0", "4", "--delta", "0.002"])
    assert str(opt.out) == "results/som_x_s4_d0.002_quick"
    # Bad values are usage errors naming the option, before any environment is made.
    for argv, option in (
        (["--backend", "mpi"], "--backend"),
        (["--sigma0", "-1"], "--sigma0"),
        (["--sigma0", "inf"], "--sigma0"),
        (["--delta", "0"], "--delta"),
        (["--delta", "nan"], "--delta"),
        (["--n-envs", "0"], "--n-envs"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            RunOptions.parse("som_x", "doc", argv)
        assert exit_info.value.code == 2
        assert option in capsys.readouterr().err


def test_comparison_experiment_end_to_end_and_resumed(tmp_path):
    som_joint_vs_sequential.main(["--quick", "--n-envs", "1", "--out", str(tmp_path)])
    summaries = som_joint_vs_sequential.main(["--quick", "--n-envs", "2", "--out", str(tmp_path)])
    assert [s["n_envs"] for s in summaries["robots"]] == [2, 2, 2]
    assert {p.name for p in tmp_path.iterdir()} >= {"rows_robots.csv", "robots.png", "summary.md"}
    assert [s["robots"] for s in summaries["robots"]] == [2.0, 4.0, 6.0]
    assert "p_one_sided" in (tmp_path / "summary.md").read_text()
    assert som_common.read_rows(tmp_path / "rows_robots.csv")[0]["method"] == "joint"


def test_example_writes_figure_and_json(tmp_path):
    plan = som_example.plan_and_draw(seed=1, out=tmp_path)
    assert plan.reward > 0
    assert {p.name for p in tmp_path.iterdir()} == {"plan.png", "problem.json", "plan.json"}
