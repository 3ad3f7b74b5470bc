"""Helpers of the scheduling experiments on hand-made results (no episodes run)."""

from __future__ import annotations

import pytest

from experiments.harness import RunResult
from experiments.kmax_sweep import conditions as kmax_conditions
from experiments.kmax_sweep import reduction_at
from experiments.scheduling_common import runs_of
from experiments.ucb_ablation import camera_usage


def _run(agent="a", env_id="ManySensor/LadderScan-v0", cameras=((0,), (0,), (1,))):
    entropy = [90.0, 80.0, 75.0]  # H_0 = 100 bits
    return RunResult(
        agent=agent,
        env_id=env_id,
        scene=env_id.split("/")[-1],
        seed=0,
        ig_per_step=sum(entropy) / 3,
        entropy_reduction_per_step=100.0 - sum(entropy) / 3,
        sc_per_step=0.0,
        object_first_seen_time=None,
        planning_time_per_step=0.0,
        map_entropy=entropy,
        surface_count=[0.0, 0.0, 0.0],
        sim_time=[0.5, 1.0, 1.5],
        cameras=[list(c) for c in cameras],
    )


def test_reduction_at_reads_the_last_step_completed_by_then():
    run = _run()
    assert reduction_at(run, 0.2) == pytest.approx(0.0)  # nothing inserted yet
    assert reduction_at(run, 0.5) == pytest.approx(10.0)
    assert reduction_at(run, 1.2) == pytest.approx(20.0)
    assert reduction_at(run, 9.0) == pytest.approx(25.0)


def test_kmax_conditions_cover_the_same_duration():
    for c in kmax_conditions(30.0):
        k = c.env_kwargs["k_max"]
        assert c.env_kwargs["episode_length"] * k * 0.45 >= 30.0
        assert (c.env_kwargs["episode_length"] - 1) * k * 0.45 < 30.0


def test_camera_usage():
    usage = camera_usage([_run(), _run(cameras=((2,), (3,), (4,)))])
    assert usage["distinct_cameras"] == pytest.approx(2.5)
    assert usage["top_camera_share"] == pytest.approx((2 / 3 + 1 / 3) / 2)


def test_runs_of_matches_agent_and_scene():
    results = [_run("a"), _run("b"), _run("a", "ManySensor/StairClimb-v0")]
    assert runs_of(results, {"agent": "a", "scene": "LadderScan-v0"}) == [results[0]]
