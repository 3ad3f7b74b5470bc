"""Figure output of the SOM planner's plotting helpers."""

from pathlib import Path

import pytest
from matplotlib.figure import Figure

from agents.som.generator import EnvConfig, random_environment
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.plotting import save_plan_figure

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _problem_and_plan():
    problem = random_environment(1, EnvConfig(size=200, n_nodes=5))
    return problem, SOMPlanner(SOMConfig(delta=0.05)).plan(problem).plan


def test_save_plan_figure_writes_the_file_and_no_temporaries(tmp_path):
    problem, plan = _problem_and_plan()
    target = tmp_path / "sub" / "plan.png"
    save_plan_figure(problem, plan, target)
    assert target.read_bytes()[:8] == PNG_MAGIC
    save_plan_figure(problem, None, str(tmp_path / "sub" / "plan.pdf"), title="problem only")
    assert (tmp_path / "sub" / "plan.pdf").read_bytes()[:5] == b"%PDF-"
    assert sorted(p.name for p in target.parent.iterdir()) == ["plan.pdf", "plan.png"]


def test_save_plan_figure_is_atomic_on_failure(tmp_path, monkeypatch):
    problem, plan = _problem_and_plan()
    target = tmp_path / "plan.png"
    target.write_bytes(b"previous figure")
    written = []

    def half_written(self, fname, *args, **kwargs):
        # A partial image, then the write fails (whether given a file name or a file object).
        if hasattr(fname, "write"):
            fname.write(b"truncated")
            written.append(str(fname.name))
        else:
            Path(fname).write_bytes(b"truncated")
            written.append(str(fname))
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", half_written)
    with pytest.raises(OSError, match="disk full"):
        save_plan_figure(problem, plan, target)
    assert written and written[0] != str(target)  # it wrote to a temporary, not the target
    assert target.read_bytes() == b"previous figure"  # the old figure is intact
    assert [p.name for p in tmp_path.iterdir()] == ["plan.png"]  # the temporary was removed
