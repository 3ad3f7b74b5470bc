"""Stored scheduling runs are keyed by the scene file's content and labelled by its name."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from envs.scenes import load_scene, read_scene
from experiments.harness import AgentSpec, RunSpec, run_all, summarise

FAST = {"image_scale": 0.3, "resolution": 0.1, "episode_length": 2, "map_size": 6.0}
ENV_ID = "ManySensor/LadderScan-v0"


def _scene_file(folder: Path, name: str, crate_x: float = -1.2, indent: int = 1) -> Path:
    data = load_scene("demo_stairs").to_dict()
    data["name"] = name
    crate = next(p for p in data["geometry"] if p["label"] == "crate")
    crate["position"][0] = crate_x
    path = folder / f"{name}_file.json"
    path.write_text(json.dumps(data, indent=indent))
    return path


def _spec(path: Path) -> RunSpec:
    return RunSpec(AgentSpec("rr", "round_robin"), ENV_ID, 0, {**FAST, "scene": str(path)})


def test_digest_follows_content_not_formatting(tmp_path: Path) -> None:
    path = _scene_file(tmp_path, "mine")
    _, digest = read_scene(path)
    path.write_text(json.dumps(json.loads(path.read_text()), indent=4, sort_keys=True))
    assert read_scene(path)[1] == digest
    _scene_file(tmp_path, "mine", crate_x=-1.1)
    assert read_scene(path)[1] != digest


def test_an_edited_scene_file_is_rerun_and_a_broken_one_refused(
    tmp_path: Path, episodes: list[str]
) -> None:
    path = _scene_file(tmp_path, "mine")
    (first,) = run_all([_spec(path)], tmp_path / "out", progress=False)
    assert first.scene == "mine" and episodes == ["rr__mine__seed0"]
    _scene_file(tmp_path, "mine", indent=3)  # only the formatting changes: reused
    run_all([_spec(path)], tmp_path / "out", progress=False)
    assert len(episodes) == 1
    _scene_file(tmp_path, "mine", crate_x=1.0)  # the crate moves in front of the robot: rerun
    (edited,) = run_all([_spec(path)], tmp_path / "out", progress=False)
    assert len(episodes) == 2 and edited.map_entropy != first.map_entropy
    path.write_text("{}")  # no longer a scene: an error naming the file, not the old result
    with pytest.raises(ValueError, match=f"{path.name}.*schema_version"):
        run_all([_spec(path)], tmp_path / "out", progress=False)


def test_two_scene_files_through_one_env_id_are_two_rows(
    tmp_path: Path, episodes: list[str]
) -> None:
    specs = [_spec(_scene_file(tmp_path, "near")), _spec(_scene_file(tmp_path, "far", 3.0))]
    results = run_all(specs, tmp_path / "out", progress=False)
    assert [r.scene for r in results] == ["near", "far"]
    assert [row["scene"] for row in summarise(results)] == ["near", "far"]
    assert sorted(p.name for p in (tmp_path / "out" / "runs").iterdir()) == [
        "rr__far__seed0.json",
        "rr__near__seed0.json",
    ]


def test_two_different_files_with_one_name_are_refused_saying_why(tmp_path: Path) -> None:
    (tmp_path / "b").mkdir()
    a, b = _scene_file(tmp_path, "same"), _scene_file(tmp_path / "b", "same", crate_x=2.0)
    with pytest.raises(ValueError, match=r"differ in env_kwargs\.scene.*distinct 'name's"):
        run_all([_spec(a), _spec(b)], tmp_path / "out", progress=False)


def test_the_scene_file_env_needs_a_scene() -> None:
    import gymnasium as gym

    import envs

    with pytest.raises(ValueError, match="config 'scene' must be a shipped scene name"):
        gym.make(envs.SCENE_FILE_ENV_ID)
