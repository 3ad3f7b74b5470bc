"""NSGA-II runs: seeded; a killed run resumed from its checkpoint equals an uninterrupted one."""

from __future__ import annotations

from dataclasses import asdict, replace

import numpy as np
import pytest

from placement.config import load_config
from placement.optimize import RunSettings, run_nsga2
from placement.pipeline import build
from placement.problem import PlacementProblem

SETTINGS = RunSettings(pop_size=16, generations=9, seed=7, checkpoint_every=3)


class Killed(Exception):
    """Stands in for the process being killed mid-run."""


class DiesAfter(PlacementProblem):
    """The same problem, raising :class:`Killed` on its n-th population evaluation."""

    def __init__(self, base: PlacementProblem, evaluations: int) -> None:
        super().__init__(base.model, base.symmetry, base.alpha)
        self.left = evaluations

    def _evaluate(self, x, out, *args, **kwargs) -> None:
        self.left -= 1
        if self.left < 0:
            raise Killed
        super()._evaluate(x, out, *args, **kwargs)


@pytest.fixture(scope="module")
def problem():
    pipeline = build(replace(load_config(), sphere_points=150))
    yield pipeline.problem
    pipeline.close()


def test_resume_after_a_kill_equals_an_uninterrupted_run(problem, tmp_path) -> None:
    counted = DiesAfter(problem, 10**9)
    whole = run_nsga2(counted, SETTINGS, tmp_path / "whole.pkl", progress=False)
    whole_evaluations = 10**9 - counted.left
    checkpoint = tmp_path / "killed.pkl"
    with pytest.raises(Killed):
        run_nsga2(DiesAfter(problem, 7), SETTINGS, checkpoint, progress=False)
    assert checkpoint.is_file()  # written at generation 6
    counted = DiesAfter(problem, 10**9)
    resumed = run_nsga2(counted, SETTINGS, checkpoint, resume=True, progress=False)
    # It went on from generation 6: only the last generations were evaluated, not all again
    # (a silent restart would give the same final population, with the same seed).
    assert 10**9 - counted.left == whole_evaluations - 6 == SETTINGS.generations - 6
    assert resumed.generations == whole.generations == SETTINGS.generations
    np.testing.assert_array_equal(resumed.x, whole.x)
    np.testing.assert_array_equal(resumed.f, whole.f)
    np.testing.assert_array_equal(resumed.initial_f, whole.initial_f)


def test_same_seed_same_result_other_seed_other_result(problem) -> None:
    a = run_nsga2(problem, SETTINGS, progress=False)
    b = run_nsga2(problem, SETTINGS, progress=False)
    c = run_nsga2(problem, replace(SETTINGS, seed=8), progress=False)
    np.testing.assert_array_equal(a.x, b.x)
    assert not np.array_equal(a.x, c.x)


def test_resume_refuses_other_settings_or_missing_checkpoint(problem, tmp_path) -> None:
    checkpoint = tmp_path / "run.pkl"
    run_nsga2(problem, replace(SETTINGS, generations=3), checkpoint, progress=False)
    with pytest.raises(ValueError, match="another problem, other settings or other code"):
        run_nsga2(problem, SETTINGS, checkpoint, resume=True, progress=False)
    with pytest.raises(ValueError, match="existing checkpoint"):
        run_nsga2(problem, SETTINGS, tmp_path / "none.pkl", resume=True, progress=False)


def test_resume_refuses_a_checkpoint_built_from_other_inputs(problem, tmp_path) -> None:
    checkpoint = tmp_path / "run.pkl"
    short = replace(SETTINGS, generations=3)
    inputs = {"config": {"alpha": 1.0e4}, "code_version": "tree A"}
    run_nsga2(problem, short, checkpoint, progress=False, inputs=inputs)
    resumed = run_nsga2(problem, short, checkpoint, resume=True, progress=False, inputs=inputs)
    assert resumed.generations == 3  # same inputs (compared after a JSON round trip): resumed
    for other in ({**inputs, "code_version": "tree B"}, {**inputs, "config": {"alpha": 1.0}}):
        with pytest.raises(ValueError, match="other code; run without resume"):
            run_nsga2(problem, short, checkpoint, resume=True, progress=False, inputs=other)


def test_a_run_checkpoints_its_config_tasks_and_code(tmp_path, monkeypatch) -> None:
    import placement.runs as runs

    spec = runs.RunSpec(RunSettings(pop_size=8, generations=2, seed=0, checkpoint_every=1))
    inputs = spec.inputs(load_config())
    assert inputs["code_version"] == runs.code_version(runs.PLACEMENT_CODE)
    assert inputs["config"]["alpha"] == load_config().alpha and inputs["symmetric"] is True
    assert replace(spec, symmetric=False).inputs(load_config()) != inputs
    seen = []

    def optimiser(*args, **kwargs):
        seen.append(kwargs["inputs"])
        raise Killed

    monkeypatch.setattr(runs, "run_nsga2", optimiser)
    with pytest.raises(Killed):
        runs.execute(spec, tmp_path, resume=True, progress=False)
    assert seen == [inputs]  # what the checkpoint is stamped with and checked against


def _stale_run(folder, spec) -> None:
    """A finished run of ``spec`` by older code, plus a checkpoint (its own or a newer one)."""
    import json

    folder.mkdir(parents=True, exist_ok=True)
    info = {
        "settings": asdict(spec.settings),
        "config_path": None,
        "tasks": None,
        "symmetric": True,
        "code_version": "older tree",
    }
    (folder / "run.json").write_text(json.dumps(info))
    np.savez(folder / "population.npz", x=np.zeros((1, 2)), f=np.zeros((1, 2)))
    (folder / "checkpoint.pkl").write_bytes(b"checkpoint")


def test_ensure_run_resumes_a_checkpoint_beside_a_stale_run(tmp_path, monkeypatch) -> None:
    # An interrupted re-run under the current code leaves the older code's run.json in place;
    # its checkpoint must be resumed (the fingerprint guards against another run's).
    import experiments.placement_common as common
    from placement.runs import RunSpec

    spec = RunSpec(RunSettings(pop_size=8, generations=2, seed=1, checkpoint_every=50))
    calls = []

    def execute(spec_, folder, resume):
        calls.append(resume)

    monkeypatch.setattr(common, "execute", execute)
    _stale_run(tmp_path / "a", spec)
    common.ensure_run(tmp_path / "a", spec)
    assert calls == [True]

    def refuses(spec_, folder, resume):
        calls.append(resume)
        if resume:
            raise ValueError(f"{folder}: checkpoint is of another problem, other settings ...")

    calls.clear()
    monkeypatch.setattr(common, "execute", refuses)
    _stale_run(tmp_path / "b", spec)
    common.ensure_run(tmp_path / "b", spec)
    assert calls == [True, False]  # the finished older run's checkpoint: start afresh


def test_a_store_killed_halfway_leaves_no_finished_run(tmp_path, monkeypatch) -> None:
    """run.json marks a finished run; a kill between the new populations and the new run.json
    must not leave the older run.json beside them."""
    import json
    from types import SimpleNamespace

    import placement.runs as runs

    (tmp_path / "run.json").write_text(json.dumps({"settings": {"seed": 1}}))
    result = SimpleNamespace(
        x=np.ones((2, 3)), f=np.ones((2, 2)), initial_x=np.ones((2, 3)), initial_f=np.ones((2, 2))
    )

    def coverage(x):
        return np.ones(len(x)), SimpleNamespace(sphere=np.ones(len(x)), task=np.ones(len(x)))

    pipeline = SimpleNamespace(problem=SimpleNamespace(coverage=coverage))

    def killed(*args, **kwargs):
        raise Killed

    monkeypatch.setattr(runs, "write_csv", killed)  # dies after population.npz is written
    spec = runs.RunSpec(RunSettings(pop_size=8, generations=2, seed=2, checkpoint_every=1))
    with pytest.raises(Killed):
        runs.store(tmp_path, spec, pipeline, result, (0.0, 0.0, 0.0))
    assert (tmp_path / "population.npz").is_file()
    assert not (tmp_path / "run.json").exists()
    with pytest.raises(ValueError, match="not a finished run: run.json is missing"):
        runs.load_run(tmp_path)
