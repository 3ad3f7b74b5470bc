"""The calibration experiment's statistics and its prediction recorder."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from agents import make_scheduler
from experiments.calibration import (
    AGENTS,
    PredictionRecorder,
    confidence_interval,
    realised_gains,
)
from experiments.harness import RunResult
from tests.test_calibrated import FORWARD, UP, FakeModel


def test_confidence_interval_matches_scipy() -> None:
    values = [3.0, 5.0, 4.5, 7.0]
    low, high = stats.t.interval(0.95, 3, loc=np.mean(values), scale=stats.sem(values))
    assert confidence_interval(values) == pytest.approx((high - low) / 2)
    assert confidence_interval([2.0]) == 0.0


def test_realised_gains_are_the_entropy_drops() -> None:
    entropy = [90.0, 85.0, 84.0]
    initial = 100.0
    result = RunResult(
        agent="a",
        env_id="e",
        scene="s",
        seed=0,
        ig_per_step=float(np.mean(entropy)),
        entropy_reduction_per_step=initial - float(np.mean(entropy)),
        sc_per_step=0.0,
        object_first_seen_time=None,
        planning_time_per_step=0.0,
        map_entropy=entropy,
        surface_count=[0.0] * 3,
        sim_time=[0.1, 0.2, 0.3],
        cameras=[[0], [0], [0]],
    )
    np.testing.assert_allclose(realised_gains(result), [10.0, 5.0, 1.0])


def test_recorder_keeps_the_chosen_cameras_prediction() -> None:
    model = FakeModel([FORWARD, UP])
    recorder = PredictionRecorder(make_scheduler("calibrated", pixel_fraction=0.5))
    recorder.reset(model, seed=0)
    mask = recorder.act({}, model)
    chosen = int(np.flatnonzero(mask)[0])
    assert recorder.predicted == [recorder.inner.last_information[chosen]]


def test_every_volumetric_metric_is_an_agent() -> None:
    metrics = {a.settings["metric"] for a in AGENTS.values() if a.scheduler == "information_gain"}
    assert metrics == {
        "occlusion_aware",
        "unobserved_voxel",
        "rear_side_voxel",
        "rear_side_entropy",
        "proximity_count",
    }
