"""Stored experiment results are reused only for the same specification and code version."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import agents.episodes as episodes_module
import experiments.harness as harness
from envs.provenance import ROOT, SCHEDULING_CODE, code_files, code_version
from experiments.harness import AgentSpec, RunSpec, run_all

FAST = {"image_scale": 0.4, "resolution": 0.1}


def _spec(steps: int, scheduler: str = "round_robin", **settings: object) -> RunSpec:
    return RunSpec(
        AgentSpec("rr" if scheduler == "round_robin" else "agent", scheduler, settings),
        "ManySensor/LadderScan-v0",
        0,
        {"episode_length": steps, **FAST},
    )


def test_same_spec_and_code_is_reused(tmp_path: Path, episodes: list[str]) -> None:
    first = run_all([_spec(3)], tmp_path, progress=False)
    again = run_all([_spec(3)], tmp_path, progress=False)
    assert episodes == ["rr__LadderScan-v0__seed0"]
    assert again == first and len(first[0].map_entropy) == 3


def test_other_env_overrides_under_the_same_key_are_rerun(
    tmp_path: Path, episodes: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    run_all([_spec(3)], tmp_path, progress=False)
    longer = run_all([_spec(4)], tmp_path, progress=False)
    assert len(episodes) == 2 and len(longer[0].map_entropy) == 4
    assert "1 stored runs" in capsys.readouterr().out
    stored = json.loads((tmp_path / "runs" / "rr__LadderScan-v0__seed0.json").read_text())
    assert stored["provenance"]["env_kwargs"]["episode_length"] == 4


def test_other_settings_or_code_are_rerun(
    tmp_path: Path, episodes: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    run_all([_spec(2, "kriegel", n_sampled_cameras=3)], tmp_path, progress=False)
    run_all([_spec(2, "kriegel", n_sampled_cameras=4)], tmp_path, progress=False)
    assert len(episodes) == 2
    monkeypatch.setattr(episodes_module, "code_version", lambda: "an edited tree")
    run_all([_spec(2, "kriegel", n_sampled_cameras=4)], tmp_path, progress=False)
    assert len(episodes) == 3


def test_runs_stored_without_provenance_are_rerun(tmp_path: Path, episodes: list[str]) -> None:
    (result,) = run_all([_spec(2)], tmp_path, progress=False)
    path = tmp_path / "runs" / "rr__LadderScan-v0__seed0.json"
    path.write_text(json.dumps(json.loads(path.read_text())["result"]))  # the old format
    assert harness.load_runs(tmp_path) == [result]  # the old format still reads
    (rerun,) = run_all([_spec(2)], tmp_path, progress=False)
    assert len(episodes) == 2 and rerun.map_entropy == result.map_entropy
    assert [r.map_entropy for r in harness.load_runs(tmp_path)] == [result.map_entropy]


def test_different_runs_sharing_a_key_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="share the key 'rr__LadderScan-v0__seed0'"):
        run_all([_spec(2), _spec(3)], tmp_path, progress=False)


def test_code_version_covers_sources_and_data_but_not_caches() -> None:
    names = {path.relative_to(ROOT).as_posix() for path in code_files(SCHEDULING_CODE)}
    assert {"agents/info_gain.py", "envs/assets/warec_like.urdf", "experiments/harness.py"} <= names
    assert "envs/scenes/ladder_scan.json" in names
    assert not any("__pycache__" in name or name.endswith(".md") for name in names)
    assert len(code_version()) == 64 and code_version() != code_version(("agents/som",))
    with pytest.raises(FileNotFoundError, match="nowhere"):
        code_files(("nowhere",))


def test_placement_runs_are_reused_only_from_the_same_code(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import experiments.placement_common as common
    from placement.optimize import RunSettings
    from placement.runs import RunSpec as PlacementSpec

    spec = PlacementSpec(RunSettings(pop_size=8, generations=2, seed=0, checkpoint_every=1))
    stored_code = {"code_version": common.code_version(common.PLACEMENT_CODE)}
    calls: list[bool] = []
    monkeypatch.setattr(common, "load_run", lambda folder: (spec, dict(stored_code), {}))
    monkeypatch.setattr(common, "execute", lambda s, folder, resume: calls.append(resume))
    (tmp_path / "checkpoint.pkl").write_bytes(b"")
    common.ensure_run(tmp_path, spec)  # interrupted: no run.json yet
    (tmp_path / "run.json").write_text("{}")
    common.ensure_run(tmp_path, spec)  # finished by this code: reused
    stored_code["code_version"] = "an older tree"
    # Finished by other code: not reused. Its checkpoint is offered for resuming, and the
    # checkpoint's own fingerprint (code version included) decides; see test_placement_optimize.
    common.ensure_run(tmp_path, spec)
    assert calls == [True, True]
