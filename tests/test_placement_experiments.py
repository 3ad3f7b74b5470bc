"""Smoke tests of the placement experiments' quick settings (slow: minutes on 2 cores)."""

from __future__ import annotations

import pytest

from experiments import placement_pareto, placement_symmetry


@pytest.mark.slow
@pytest.mark.parametrize("module", [placement_pareto, placement_symmetry])
def test_quick_experiment_writes_its_outputs(module, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    module.main(["--quick"])
    folder = tmp_path / "results" / module.__name__.split(".")[-1]
    assert (folder / "summary.md").is_file()
    assert list(folder.glob("*.csv"))
