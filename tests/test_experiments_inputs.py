"""Bad command lines of the scheduling experiments fail at parse time, naming the option, and
designs compared by mapping are recorded by their contents (no episodes are run here)."""

from __future__ import annotations

import dataclasses
import importlib
from pathlib import Path

import pytest

from envs.design import load_design, save_design
from envs.rig import default_design_path
from experiments.designs_mapping import conditions, design_files
from experiments.harness import AgentSpec, RunSpec

BAD_ARGS = [
    ("compare_schedulers", ["--seeds", "0"], "--seeds"),
    ("compare_schedulers", ["--seeds", "-1"], "--seeds"),
    ("compare_schedulers", ["--episode-length", "-2"], "--episode-length"),
    ("compare_schedulers", ["--k-max", "0"], "--k-max"),
    ("compare_schedulers", ["--k-max", "50"], "--k-max"),
    ("compare_schedulers", ["--scenes", "Nope"], "--scenes"),
    ("compare_schedulers", ["--agents", "nope"], "--agents"),
    ("compare_schedulers", ["--backend", "slurm"], "--backend"),
    ("sampling_grid", ["--scenes", "Nope"], "--scenes"),
    ("sampling_grid", ["--seeds", "0"], "--seeds"),
    ("sampling_grid", ["--image-scale", "2"], "--image-scale"),
    ("kmax_sweep", ["--duration", "-5"], "--duration"),
    ("kmax_sweep", ["--scenes", "Nope"], "--scenes"),
    ("priors", ["--m", "0"], "--m"),
    ("priors", ["--scenes", "Nope"], "--scenes"),
    ("designs_mapping", ["--scenes", "Nope"], "--scenes"),
    ("ucb_ablation", ["--scenes", "Nope"], "--scenes"),
    ("ucb_ablation", ["--episode-length", "0"], "--episode-length"),
    ("surprise_valve", ["--agents", "nope"], "--agents"),
    ("surprise_valve", ["--seeds", "0"], "--seeds"),
    ("ucb_diagnostics", ["--seeds", "0"], "--seeds"),
    ("render_episode", ["--steps", "0"], "--steps"),
    ("render_episode", ["--env", "Nope"], "--env"),
    ("render_episode", ["--out", "episode.png"], "--out"),
    ("demo", ["--seed", "-1"], "--seed"),
    ("placement_sensitivity", ["--sensors", "0"], "--sensors"),
    ("placement_sensitivity", ["--seed", "-1"], "--seed"),
    ("placement_sensitivity", ["--backend", "slurm"], "--backend"),
    ("placement_pareto", ["--seed", "-1"], "--seed"),
    ("placement_symmetry", ["--sensors", "3"], "--sensors"),  # it picks no design
    ("placement_coverage", ["--design", "/nonexistent.json"], "--design"),
    ("som_greedy", ["--sigma0", "inf"], "--sigma0"),
    ("som_convergence", ["--delta", "0"], "--delta"),
    ("som_convergence", ["--n-envs", "1"], "--n-envs"),  # one environment, trials fixed
]


@pytest.mark.parametrize(("module", "argv", "option"), BAD_ARGS)
def test_bad_input_is_an_argparse_error(
    module: str, argv: list[str], option: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    main = importlib.import_module(f"experiments.{module}").main
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--out", str(tmp_path / "out")])
    assert exit_info.value.code == 2  # argparse's usage error, before any episode
    assert option in capsys.readouterr().err
    assert not (tmp_path / "out" / "runs").exists()


def _extra_design(path: Path, name: str) -> Path:
    design = load_design(default_design_path())
    return save_design(dataclasses.replace(design, name=name), path)


def test_an_edited_design_file_is_not_reused(tmp_path: Path) -> None:
    extra = _extra_design(tmp_path / "mine.json", "first")

    def provenance() -> dict:
        files = design_files(tmp_path / "designs", [], [extra])
        (condition,) = [c for c in conditions(files) if c.params["design"] == "mine"]
        return RunSpec(
            condition.agent, "ManySensor/LadderScan-v0", 0, condition.env_kwargs
        ).provenance()

    before = provenance()
    assert provenance() == before  # unchanged file: the stored run is reused
    _extra_design(extra, "second")
    assert provenance() != before  # edited file: its runs are redone


def test_a_moved_design_file_is_reused(tmp_path: Path) -> None:
    """Runs record a design by its contents: the same file elsewhere (a moved checkout or
    results folder) matches, a different design does not."""
    agent = AgentSpec("rr", "round_robin")

    def provenance(path: Path) -> dict:
        return RunSpec(agent, "ManySensor/LadderScan-v0", 0, {"design": str(path)}).provenance()

    here = _extra_design(tmp_path / "here" / "d.json", "d")
    moved = tmp_path / "there" / "d.json"
    moved.parent.mkdir()
    moved.write_text(here.read_text())
    assert provenance(moved) == provenance(here)
    assert provenance(default_design_path()) != provenance(here)


def test_design_names_must_be_unique(tmp_path: Path) -> None:
    a = _extra_design(tmp_path / "a" / "x.json", "a")
    b = _extra_design(tmp_path / "b" / "x.json", "b")
    with pytest.raises(ValueError, match="'x'"):
        design_files(tmp_path / "designs", [], [a, b])
    with pytest.raises(ValueError, match="'default'"):
        design_files(tmp_path / "designs", [], [_extra_design(tmp_path / "default.json", "d")])


PLACEMENT_BAD_ARGS = [
    (["optimize", "--pop", "0"], "--pop"),
    (["optimize", "--generations", "-1"], "--generations"),
    (["optimize", "--checkpoint-every", "0"], "--checkpoint-every"),
    (["optimize", "--seed", "-1"], "--seed"),
    (["optimize", "--tasks", "nosuchtask"], "--tasks"),
    (["optimize", "--config", "/nonexistent.json"], "--config"),
    (["select", "--sensors", "0"], "--sensors"),
]


@pytest.mark.parametrize(("argv", "option"), PLACEMENT_BAD_ARGS)
def test_placement_cli_bad_input_is_an_argparse_error(
    argv: list[str], option: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from placement.cli import main

    out = ["--out", str(tmp_path / "run")] if argv[0] == "optimize" else []
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, *out])
    assert exit_info.value.code == 2
    assert option in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_placement_cli_refuses_resume_without_checkpoint_and_select_without_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from placement.cli import main

    for argv, option in (
        (["optimize", "--resume", "--out", str(tmp_path)], "--resume"),
        (["select", "--run", str(tmp_path)], "--run"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 2 and option in capsys.readouterr().err
