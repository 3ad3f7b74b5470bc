"""The scheduling CLIs take scene files next to registered names and label runs by their name."""

from __future__ import annotations

import argparse
import csv
import json
import re
from pathlib import Path

import pytest

from envs.scenes.cli import starter_scene
from experiments import compare_schedulers, render_episode
from experiments.scheduling_common import scene_targets


def _scene_file(folder: Path, name: str, wall_y: float = 1.2) -> Path:
    data = starter_scene(name)
    data["geometry"][1]["position"][1] = wall_y
    path = folder / f"{name}.json"
    path.write_text(json.dumps(data))
    return path


def _parser() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(prog="test")


def test_scene_targets_mix_names_and_files(tmp_path) -> None:
    a, b = _scene_file(tmp_path, "hall"), _scene_file(tmp_path, "yard", 2.0)
    targets = scene_targets(["LadderScan", str(a), str(b)], _parser())
    assert [t.label for t in targets] == ["LadderScan-v0", "hall", "yard"]
    assert targets[1].env_id == "ManySensor/Scene-v0"
    assert targets[1].env_kwargs == {"scene": str(a.resolve())}
    assert len(scene_targets(["all"], _parser(), allow_all=True)) == 3


@pytest.mark.parametrize(
    ("values", "message"),
    [
        (["Nowhere"], "neither one of"),
        (["all"], "neither one of"),  # only where the CLI allows it
        (["missing.json"], "missing.json"),
        (["BROKEN"], r"scene\.geometry\[1\]\.rotation: unknown key"),
        (["SAME", "SAME2"], r"several scenes are named \['hall'\]"),
    ],
)
def test_bad_scene_entries_are_usage_errors(tmp_path, capsys, values, message: str) -> None:
    data = starter_scene("broken")
    data["geometry"][1]["rotation"] = [0, 0, 1]
    (tmp_path / "broken.json").write_text(json.dumps(data))
    _scene_file(tmp_path, "hall")
    (tmp_path / "b").mkdir()
    _scene_file(tmp_path / "b", "hall", 2.0)
    files = {
        "BROKEN": str(tmp_path / "broken.json"),
        "SAME": str(tmp_path / "hall.json"),
        "SAME2": str(tmp_path / "b" / "hall.json"),
    }
    with pytest.raises(SystemExit):
        scene_targets([files.get(v, v) for v in values], _parser())
    assert re.search(message, capsys.readouterr().err)


@pytest.mark.slow  # two full-size maps and the plots: about a minute
def test_compare_schedulers_runs_two_scene_files_labelled_by_name(tmp_path) -> None:
    a, b = _scene_file(tmp_path, "hall"), _scene_file(tmp_path, "yard", 2.0)
    out = tmp_path / "out"
    compare_schedulers.main(
        [
            "--scenes",
            str(a),
            str(b),
            "--agents",
            "round_robin",
            "--seeds",
            "1",
            "--episode-length",
            "2",
            "--out",
            str(out),
        ]
    )
    with open(out / "summary.csv") as f:
        assert [row["scene"] for row in csv.DictReader(f)] == ["hall", "yard"]
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        "round_robin__hall__seed0.json",
        "round_robin__yard__seed0.json",
    ]


@pytest.mark.slow  # rendering the map: about a minute
def test_render_episode_takes_a_scene_file(tmp_path) -> None:
    path = _scene_file(tmp_path, "hall")
    out = tmp_path / "hall.gif"
    render_episode.main(["--scene", str(path), "--steps", "2", "--out", str(out)])
    assert out.read_bytes()[:6] == b"GIF89a"
