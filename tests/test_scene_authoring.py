"""Scene authoring: the JSON schema agrees with the loader, the CLI, the shipped example."""

from __future__ import annotations

import copy
import importlib.resources
import json
from pathlib import Path

import gymnasium as gym
import jsonschema
import numpy as np
import pytest

import envs  # noqa: F401  (registers the environments)
from envs.scenes import load_scene, scene_path, shipped_scene_names
from envs.scenes.cli import main, starter_scene
from tests.test_scene_pose import DELETE, _set
from tests.test_scene_pose import SCENE as POSE_SCENE

FOLDER = importlib.resources.files("envs.scenes")
SCHEMA = json.loads((FOLDER / "scene.schema.json").read_text())
EXAMPLE = Path(str(FOLDER / "examples" / "corridor_turn.json"))


def _validator() -> jsonschema.Draft202012Validator:
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    return jsonschema.Draft202012Validator(SCHEMA)


def _every_scene_file() -> list[Path]:
    return [scene_path(n) for n in shipped_scene_names()] + [EXAMPLE]


@pytest.mark.parametrize("path", _every_scene_file(), ids=lambda p: p.name)
def test_every_shipped_scene_validates_against_the_schema_and_loads(path: Path) -> None:
    _validator().validate(json.loads(path.read_text()))
    load_scene(path)


def _pose() -> dict:
    return copy.deepcopy(POSE_SCENE)


def _static() -> dict:
    data = {k: v for k, v in _pose().items() if k != "trajectory"}
    data["robot"] = {"base_position": [0, 0, 0.4], "base_yaw": 0.3, "posture": "crawl"}
    return data


def _posture_only() -> dict:
    """A base path with the legs held in a posture: no joint names, no joint angles."""
    data = _pose()
    trajectory = data["trajectory"]
    del trajectory["joint_names"]
    trajectory["posture"] = "stand"
    for frame in trajectory["keyframes"]:
        del frame["joint_angles"]
    return data


def _edit(make, path: tuple, value) -> dict:
    return _set(make(), path, DELETE if value is None else value)


KF = ("trajectory", "keyframes")
# Files the schema can judge (no norms, time order or label look-ups): the loader must agree.
CASES = {
    "good trajectory": _pose(),
    "good static": _static(),
    "good starter": starter_scene("mine"),
    "good posture only": _posture_only(),
    "posture only with a bad posture": _edit(_posture_only, ("trajectory", "posture"), 7),
    "unknown top key": _edit(_pose, ("rotation",), [0, 0, 0]),
    "unknown trajectory key": _edit(_pose, ("trajectory", "loop"), True),
    "unknown keyframe key": _edit(_pose, (*KF, 3, "yaw"), 0.1),
    "unknown robot key": _edit(_static, ("robot", "orientation"), [0, 0, 0]),
    "box with radius": _edit(_pose, ("geometry", 0, "radius"), 0.2),
    "cylinder with size": _edit(_pose, ("geometry", 1, "size"), [1, 1, 1]),
    "both orientations": _edit(_pose, (*KF, 1, "base_yaw"), 0.2),
    "no orientation": _edit(_pose, (*KF, 0, "base_yaw"), None),
    "robot without orientation": _edit(_static, ("robot", "base_yaw"), None),
    "short quaternion": _edit(_pose, (*KF, 1, "base_quaternion"), [0, 0, 1]),
    "string time": _edit(_pose, (*KF, 1, "time"), "1"),
    "no time": _edit(_pose, (*KF, 1, "time"), None),
    "boolean yaw": _edit(_pose, (*KF, 0, "base_yaw"), True),
    "two-vector position": _edit(_pose, (*KF, 0, "base_position"), [0, 0]),
    "no geometry": _edit(_pose, ("geometry",), None),
    "empty geometry": _edit(_pose, ("geometry",), []),
    "sphere": _edit(_pose, ("geometry", 0, "kind"), "sphere"),
    "zero radius": _edit(_pose, ("geometry", 1, "radius"), 0),
    "negative size": _edit(_pose, ("geometry", 0, "size"), [1, -1, 1]),
    "empty label": _edit(_pose, ("geometry", 0, "label"), ""),
    "numeric description": _edit(_pose, ("description",), 4),
    "schema version 2": _edit(_pose, ("schema_version",), 2),
    "no name": _edit(_pose, ("name",), None),
    "robot and trajectory": {**_pose(), "robot": _static()["robot"]},
    "neither robot nor trajectory": _edit(_pose, ("trajectory",), None),
    "string cyclic": _edit(_pose, ("trajectory", "cyclic"), "yes"),
    "posture map with a string": _edit(_static, ("robot", "posture"), {"FL_hip_roll": "a"}),
    "numeric posture": _edit(_static, ("robot", "posture"), 3),
    "empty keyframes": _edit(_pose, (*KF,), []),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_schema_and_loader_agree(tmp_path, name: str) -> None:
    data = CASES[name]
    schema_ok = _validator().is_valid(data)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    try:
        load_scene(path)
        loader_ok = True
    except ValueError:
        loader_ok = False
    assert schema_ok == loader_ok == name.startswith("good")


def test_cli_new_writes_a_scene_that_checks_clean(tmp_path, capsys) -> None:
    path = tmp_path / "mine.json"
    assert main(["new", "mine", "-o", str(path)]) == 0
    assert main(["new", "mine", "-o", str(path)]) == 2  # no silent overwrite
    _validator().validate(json.loads(path.read_text()))
    assert main(["check", str(path)]) == 0
    assert "0 errors, 0 warnings" in capsys.readouterr().out


def test_cli_check_reports_errors_and_warnings_with_exit_codes(tmp_path, capsys) -> None:
    data = starter_scene("bad")
    data["trajectory"]["keyframes"][1]["time"] = 0.05  # 2.5 m in 50 ms
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    assert main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "error: scene.trajectory.keyframes[1]: the base moves at 50 m/s" in out
    assert "shorter than the episode" in out  # and the warning, in the same run
    data["trajectory"]["keyframes"][1]["yaw"] = 0.0
    path.write_text(json.dumps(data))
    assert main(["check", str(path)]) == 1
    assert "scene.trajectory.keyframes[1].yaw: unknown key" in capsys.readouterr().out
    assert main(["check", "surprise_valve", "--episode-length", "20"]) == 0
    assert "much longer than the episode" in capsys.readouterr().out


def test_cli_show_writes_a_png(tmp_path) -> None:
    out = tmp_path / "views" / "corridor.png"
    assert main(["show", str(EXAMPLE), "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


def test_the_example_runs_through_gym_make() -> None:
    env = gym.make(
        "ManySensor/LadderScan-v0",
        scene=str(EXAMPLE),
        episode_length=3,
        k_max=20,
        image_scale=0.3,
        resolution=0.1,
    )
    try:
        env.reset(seed=0)
        assert env.unwrapped.model.scene.name == "corridor_turn"
        _, reward, *_ = env.step(np.ones(20, dtype=np.int8))
        assert reward > 0
    finally:
        env.close()


def test_the_readme_example_is_the_shipped_example() -> None:
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme.split("## Your own scene", 1)[1]
    block = section.split("```json\n", 1)[1].split("```", 1)[0]
    assert json.loads(block) == json.loads(EXAMPLE.read_text())
