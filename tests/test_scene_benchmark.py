"""The scene benchmark: a seconds-scale run end to end, its tables, and the real --quick."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from agents.episodes import AgentSpec, RunSpec, run_episode
from envs.scenes.procedural import scene_file
from experiments import scene_benchmark
from experiments.harness import RunResult

TINY = ["--scenes", "1", "--seeds", "2", "--episode-length", "3", "--resolution", "0.2"]
TINY += ["--image-scale", "0.1"]


@pytest.fixture(autouse=True)
def scene_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch) -> None:  # noqa: ANN001
    monkeypatch.setenv("MANY_SENSOR_SCENE_CACHE", str(tmp_path_factory.getbasetemp() / "scenes"))


def test_tiny_benchmark_writes_tables_and_resumes(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    argv = [*TINY, "--families", "reveal", "--agents", "round_robin", "random", "greedy_oracle"]
    ratio = scene_benchmark.main([*argv, "--out", str(tmp_path)])
    printed = capsys.readouterr().out.strip().splitlines()
    assert printed[-1] == f"best_vs_round_robin={ratio:.4f}"
    for name in ("summary.csv", "summary.md", "curves_step.png", "scenes/reveal_test_0.json"):
        assert (tmp_path / name).is_file()
    rows = list(csv.DictReader((tmp_path / "summary.csv").open()))
    by_agent = {r["agent"]: r for r in rows if r["family"] == "reveal"}
    assert float(by_agent["round_robin"]["vs_round_robin"]) == pytest.approx(1.0)
    assert float(by_agent["greedy_oracle"]["vs_oracle"]) == pytest.approx(1.0)
    # Random is the only eligible agent here, so the headline is its ratio to round-robin.
    expected = float(by_agent["random"]["entropy_reduction_per_step"]) / float(
        by_agent["round_robin"]["entropy_reduction_per_step"]
    )
    assert ratio == pytest.approx(expected, rel=1e-6)
    assert "Headroom" in (tmp_path / "summary.md").read_text()
    runs = sorted(p.name for p in (tmp_path / "runs").glob("*.json"))
    assert len(runs) == 6 and "greedy_oracle__reveal_test_0__seed1.json" in runs
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "runs").glob("*.json")}
    scene_benchmark.main([*argv, "--out", str(tmp_path)])  # resumes: nothing rerun
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps


def _run(agent: str, family: str, value: float) -> RunResult:
    return RunResult(agent, "x", family, 0, 0.0, value, 1.0, None, 0.0, [], [], [], [])


def test_summary_and_headroom_against_hand_computed_means() -> None:
    by_family = {
        "a": [_run("round_robin", "a", 2.0), _run("round_robin", "a", 4.0)]
        + [_run("ours", "a", 6.0), _run("ours", "a", 6.0)]
        + [_run("greedy_oracle", "a", 12.0), _run("greedy_oracle", "a", 12.0)],
    }
    rows = scene_benchmark.summary_rows(by_family)
    ours = next(r for r in rows if r["agent"] == "ours" and r["family"] == "a")
    assert ours["vs_round_robin"] == pytest.approx(2.0)
    assert ours["vs_oracle"] == pytest.approx(0.5)
    rr = next(r for r in rows if r["agent"] == "round_robin" and r["family"] == "a")
    # t(0.975, 1) = 12.706; std (ddof 1) of (2, 4) = √2; n = 2.
    assert rr["ci95"] == pytest.approx(12.7062 * 2**0.5 / 2**0.5, rel=1e-4)
    headroom = scene_benchmark.headroom_rows(rows)
    assert headroom[0]["round_robin share"] == pytest.approx(0.25)
    assert scene_benchmark.best_vs_round_robin(by_family) == ("ours", pytest.approx(2.0))


def test_procedural_env_pinned_to_a_scene_runs_as_its_scene_file() -> None:
    settings = {"episode_length": 3, "resolution": 0.2, "image_scale": 0.1}
    agent = AgentSpec("random", "random")
    path = scene_file("ladder", "test", 1)
    pinned = run_episode(
        RunSpec(
            agent,
            "ManySensor/Procedural-v0",
            4,
            {**settings, "family": "ladder", "split": "test", "scene_seed": 1},
        )
    )
    as_file = run_episode(
        RunSpec(agent, scene_benchmark.CARRIER_ENV, 4, {**settings, "scene": str(path)})
    )
    assert pinned.map_entropy == as_file.map_entropy
    assert pinned.cameras == as_file.cameras
    assert as_file.scene == "ladder_test_1"


def test_bad_arguments_are_rejected(capsys) -> None:  # noqa: ANN001
    for argv in (["--difficulty", "2"], ["--agents", "random"], ["--families", "volcano"]):
        with pytest.raises(SystemExit):
            scene_benchmark.parse(argv)
    assert "difficulty" in capsys.readouterr().err


@pytest.mark.slow
def test_quick_benchmark_prints_its_headline_last(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    ratio = scene_benchmark.main(["--quick", "--out", str(tmp_path)])
    assert capsys.readouterr().out.strip().splitlines()[-1] == f"best_vs_round_robin={ratio:.4f}"
    assert ratio > 0


def test_an_unrankable_agent_list_is_refused_before_any_run(capsys) -> None:  # noqa: ANN001
    for agents in (["round_robin"], ["round_robin", "greedy_oracle", "learned", "learned_sampled"]):
        with pytest.raises(SystemExit):
            scene_benchmark.parse(["--agents", *agents])
        assert "best_vs_round_robin" in capsys.readouterr().err
    benchmark, *_ = scene_benchmark.parse(["--agents", "round_robin", "learned", "calibrated"])
    assert benchmark.agents == ("round_robin", "learned", "calibrated")
