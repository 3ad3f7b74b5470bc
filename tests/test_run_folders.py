"""Summaries over stored runs of several folders: settings checks, digests, read-only inputs."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import pytest

from experiments import scene_benchmark
from experiments.harness import RunResult
from experiments.run_folders import coverage_warnings, family_of, load_run_folders

SETTINGS = {"episode_length": 100, "image_scale": 0.5, "k_max": 1, "resolution": 0.1}


def store(
    folder: Path,
    agent: str,
    scene: str,
    seed: int,
    value: float,
    code: str = "a" * 64,
    scheduler: str | None = None,
    settings: dict | None = None,
    env: dict | None = None,
    scene_digest: str | None = None,
    planning: float = 0.1,
) -> None:
    result = RunResult(
        agent, "ManySensor/Scene-v0", scene, seed, 1.0, value, 3.0, None, planning,
        [1.0], [2.0], [0.1], [[0]],
    )  # fmt: skip
    provenance = {
        "code": code,
        "env_id": "ManySensor/Scene-v0",
        "env_kwargs": {**SETTINGS, **(env or {}), "scene": scene_digest or f"sha256:{scene}"},
        "scheduler": scheduler or agent,
        "seed": seed,
        "settings": settings or {},
    }
    path = folder / "runs" / f"{agent}__{scene}__seed{seed}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"provenance": provenance, "result": asdict(result)}))


def two_folders(tmp_path: Path) -> tuple[Path, Path]:
    lead, mine = tmp_path / "lead", tmp_path / "mine"
    for seed in range(3):
        for scene in ("reveal_test_0", "room_test_1"):
            store(lead, "round_robin", scene, seed, 10.0 + seed)
            store(lead, "calibrated", scene, seed, 13.0 + seed)
    for scene in ("reveal_test_0", "room_test_1"):
        store(mine, "round_robin", scene, 0, 10.0, code="b" * 64, planning=0.2)  # same result
        store(
            mine, "metric_proximity_count", scene, 0, 11.0, code="b" * 64,
            scheduler="information_gain", settings={"metric": "proximity_count"},
        )  # fmt: skip
    return lead, mine


def test_family_of_benchmark_scenes() -> None:
    assert family_of("reveal_test_12") == "reveal"
    assert family_of("my_family_test_0") == "my_family"
    with pytest.raises(ValueError, match="not a benchmark scene"):
        family_of("LadderScan")


def test_loads_both_folders_and_reports_their_digests(tmp_path: Path) -> None:
    lead, mine = two_folders(tmp_path)
    by_family, settings, reports = load_run_folders([lead, mine])
    assert settings == {"env_id": "ManySensor/Scene-v0", **SETTINGS}
    assert sorted(by_family) == ["reveal", "room"]
    agents = [r.agent for r in by_family["reveal"]]
    assert agents.count("round_robin") == 3  # seed 0 of `mine` duplicates lead's: kept once
    assert agents.count("metric_proximity_count") == 1
    origin = {(Path(r.folder).name, r.agent): r for r in reports}
    assert origin["lead", "calibrated"].code == ("a" * 64,)
    assert origin["mine", "round_robin"].code == ("b" * 64,)
    assert origin["mine", "round_robin"].duplicates == 2
    assert origin["mine", "metric_proximity_count"].scheduler == "information_gain"
    warnings = coverage_warnings(by_family)
    assert any(
        "metric_proximity_count has 1 runs, 1 of them on round-robin's 3" in w for w in warnings
    )


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"env": {"episode_length": 40}}, "settings"),
        ({"env": {"image_scale": 0.25}}, "settings"),
        ({"env": {"k_max": 2}}, "settings"),
        ({"env": {"resolution": 0.05}}, "settings"),
        ({"scene_digest": "sha256:harder"}, "other contents"),  # e.g. another difficulty
        ({"settings": {"visibility": False}}, "agent 'calibrated'"),
        ({"value": 99.0}, "differs from the one in"),
    ],
)
def test_refuses_to_mix(tmp_path: Path, change: dict, message: str) -> None:
    lead, mine = two_folders(tmp_path)
    store(mine, "calibrated", "reveal_test_0", 0, change.pop("value", 13.0), **change)
    with pytest.raises(ValueError, match=message):
        load_run_folders([lead, mine])


def test_runs_without_provenance_are_refused(tmp_path: Path) -> None:
    lead, _ = two_folders(tmp_path)
    (lead / "runs" / "old.json").write_text(json.dumps({"agent": "round_robin"}))
    with pytest.raises(ValueError, match="no provenance"):
        load_run_folders([lead])


def test_cli_summarises_without_touching_the_run_folders(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    lead, mine = two_folders(tmp_path)
    before = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*")}
    out = tmp_path / "combined"
    ratio = scene_benchmark.main(["--runs-from", str(lead), str(mine), "--out", str(out)])
    assert capsys.readouterr().out.strip().splitlines()[-1] == f"best_vs_round_robin={ratio:.4f}"
    assert ratio == pytest.approx(14.0 / 11.0)  # calibrated over round-robin, every run
    assert {p: p.stat().st_mtime_ns for p in before} == before
    assert not (lead / "summary.md").exists()
    text = (out / "summary.md").read_text()
    assert "a" * 12 in text and "b" * 12 in text and "Where the runs came from" in text
    assert (out / "verdict.csv").is_file()


def test_cli_rejects_run_options_and_outputs_inside_a_run_folder(tmp_path: Path) -> None:
    lead, mine = two_folders(tmp_path)
    for argv in (
        ["--runs-from", str(lead), "--out", str(tmp_path / "o"), "--scenes", "3"],
        ["--runs-from", str(lead)],
        ["--runs-from", str(lead), "--out", str(lead / "summary")],
        ["--runs-from", str(tmp_path / "nowhere"), "--out", str(tmp_path / "o")],
    ):
        with pytest.raises(SystemExit):
            scene_benchmark.parse(argv)
