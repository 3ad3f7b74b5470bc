"""The shared catalogue of named agents: every name resolves, builds and acts within k_max."""

from __future__ import annotations

import numpy as np
import pytest

from agents import SCHEDULERS
from agents.catalogue import AGENT_SPECS, METRIC_AGENTS, agent_spec
from agents.episodes import RunSpec, run_episode
from experiments import calibration, scene_benchmark

TINY = {"episode_length": 3, "resolution": 0.2, "image_scale": 0.1, "k_max": 2}


def test_metric_agents_are_the_five_volumetric_metrics() -> None:
    assert {AGENT_SPECS[a].settings["metric"] for a in METRIC_AGENTS} == {
        "occlusion_aware",
        "unobserved_voxel",
        "rear_side_voxel",
        "rear_side_entropy",
        "proximity_count",
    }
    assert all(AGENT_SPECS[a].scheduler == "information_gain" for a in METRIC_AGENTS)
    assert all(AGENT_SPECS[name].scheduler == name for name in SCHEDULERS)
    assert all(label == spec.label for label, spec in AGENT_SPECS.items())


def test_experiments_share_the_catalogue() -> None:
    # Not copies: the calibration experiment's agents are the catalogue's objects.
    assert all(calibration.AGENTS[name] is AGENT_SPECS[name] for name in calibration.AGENTS)
    benchmark, *_ = scene_benchmark.parse(["--agents", "round_robin", *METRIC_AGENTS])
    assert benchmark.agents == ("round_robin", *METRIC_AGENTS)


def test_unknown_agent_names_the_known_ones() -> None:
    with pytest.raises(ValueError, match="metric_occlusion_aware"):
        agent_spec("metric_nonsense")
    with pytest.raises(SystemExit):
        scene_benchmark.parse(["--agents", "round_robin", "metric_nonsense"])


@pytest.mark.parametrize("name", [*METRIC_AGENTS, "calibrated_no_visibility"])
def test_named_agents_run_a_few_steps_within_k_max(name: str) -> None:
    result = run_episode(RunSpec(agent_spec(name), "ManySensor/LadderScan-v0", 1, TINY))
    assert result.agent == name and len(result.cameras) == 3
    assert all(1 <= len(step) <= 2 for step in result.cameras)
    assert np.isfinite(result.entropy_reduction_per_step)


def test_calibration_experiment_runs_catalogue_agents(tmp_path) -> None:  # noqa: ANN001
    argv = ["--seeds", "1", "--episode-length", "2", "--image-scale", "0.1"]
    argv += ["--calibration-seeds", "0", "--scenes", "SurpriseValve", "--out", str(tmp_path)]
    calibration.main([*argv, "--agents", "round_robin", "metric_proximity_count"])
    summary = (tmp_path / "summary.csv").read_text()
    assert "metric_proximity_count" in summary and "SurpriseValve" in summary
