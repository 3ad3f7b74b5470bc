"""Smoke tests of the placement experiments' quick settings (slow: minutes on 2 cores)."""

from __future__ import annotations

import pytest

from experiments import placement_pareto, placement_symmetry


@pytest.mark.slow
@pytest.mark.parametrize("module", [placement_pareto, placement_symmetry])
def test_quick_experiment_writes_its_outputs(module, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    module.main(["--quick"])
    folder = tmp_path / "results" / f"{module.__name__.split('.')[-1]}_quick"
    assert (folder / "summary.md").is_file()
    assert list(folder.glob("*.csv")) and list(folder.glob("*.png"))
    # One folder per run and settings: a full-scale run would not share it.
    assert all(run.name.endswith("-pop60-gen150-seed1") for run in (folder / "runs").iterdir())
