"""``experiments.eval_rl --quick`` on a tiny trained model, then the comparison notebook runs
top to bottom on its results."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from agents.rl.common.trainer import train
from experiments import eval_rl
from tests.test_rl_training import tiny_config

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK = ROOT / "experiments" / "notebooks" / "compare_agents.ipynb"


def test_eval_rl_quick_then_notebook(tmp_path: Path, monkeypatch) -> None:
    run_dir = tmp_path / "ppo_run"
    train(tiny_config("ppo", reference_agents=["round_robin"]), run_dir, progress=False)
    out = tmp_path / "compare"
    eval_rl.main(
        [
            "--models",
            str(run_dir),
            "--sampled",
            "--agents",
            "round_robin",
            "random",
            "--quick",
            "--out",
            str(out),
        ]
    )
    with (out / "summary.csv").open() as handle:
        rows = {r["agent"]: r for r in csv.DictReader(handle)}
    assert set(rows) == {"ppo", "ppo_sampled", "round_robin", "random"}
    assert all(int(r["seeds"]) == 2 for r in rows.values())
    assert len(list((out / "runs").glob("ppo__LadderScan-v0__seed*.json"))) == 2
    stored = json.loads((out / "runs" / "ppo__LadderScan-v0__seed0.json").read_text())
    assert len(stored["result"]["map_entropy"]) == 40  # --quick episodes
    assert set(stored["provenance"]["settings"]) == {"model"}  # the deterministic policy
    for name in ("curves_step.png", "curves_time.png", "summary.md", "training_curves.png"):
        assert (out / name).exists(), name

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    monkeypatch.setenv("COMPARE_AGENTS_RESULTS", str(out))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    NotebookClient(
        notebook, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}
    ).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = json.dumps([o.get("data", {}).get("text/markdown", "") for o in outputs])
    assert "ppo_sampled" in text and "round_robin" in text
