"""Objective (2): decoding, child expansion in f_n, and the task-coverage penalty's ranking."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from placement.config import load_config
from placement.coverage import CoverageResult
from placement.pipeline import build
from placement.select import pareto_indices, pick_by_count


@pytest.fixture(scope="module")
def pipeline():
    p = build(replace(load_config(), sphere_points=200))
    yield p
    p.close()


def _result(sphere: np.ndarray, task: np.ndarray) -> CoverageResult:
    n = len(sphere)
    return CoverageResult(
        sphere_per_config=sphere[:, None],
        sphere_per_task=sphere[:, None],
        sphere=sphere,
        task_seen=np.zeros((n, 0), bool),
        task_per_task=task[:, None],
        task=task,
    )


@settings(max_examples=60, deadline=None)
@given(
    count=st.integers(0, 48),
    spheres=st.lists(st.floats(0, 1), min_size=2, max_size=12),
    seen=st.lists(st.integers(0, 8), min_size=1, max_size=12),
)
def test_penalty_ranks_incomplete_task_coverage_below_complete(pipeline, count, spheres, seen):
    full = np.array(spheres)
    partial = np.resize(np.array(spheres[::-1]), len(seen))
    sphere = np.concatenate([full, partial])
    task = np.concatenate([np.ones(len(full)), np.array(seen) / 9.0])
    f = pipeline.problem.objectives(np.full(len(sphere), count), _result(sphere, task))
    ranks = NonDominatedSorting().do(f, return_rank=True)[1]
    assert ranks[len(full) :].min() > ranks[: len(full)].max()
    # Every complete design beats every incomplete one on the second objective.
    assert f[: len(full), 1].max() < f[len(full) :, 1].min()


def test_objectives_are_count_and_minus_weighted_coverage(pipeline) -> None:
    """Objective (2): f = (sensor count, −(sphere + α·task)), so more coverage is better at equal
    count, and a task set without points (NaN) adds nothing."""
    alpha = pipeline.problem.alpha
    sphere = np.array([0.2, 0.8, 0.5, 0.5])
    task = np.array([1.0, 1.0, 0.5, np.nan])
    f = pipeline.problem.objectives(np.array([3, 3, 7, 7]), _result(sphere, task))
    np.testing.assert_array_equal(f[:, 0], [3, 3, 7, 7])
    np.testing.assert_allclose(f[:, 1], [-0.2 - alpha, -0.8 - alpha, -0.5 - alpha / 2, -0.5])
    assert f[1, 1] < f[0, 1]  # at equal count and task coverage, more sphere coverage wins


def test_decode_expands_children_and_counts_them(pipeline) -> None:
    problem, symmetry = pipeline.problem, pipeline.symmetry
    x = np.zeros((1, problem.n_var))
    x[0, : symmetry.n_parents] = 0.0
    x[0, 0] = 0.7  # use the first parent only
    x[0, symmetry.n_parents + 0] = 0.4  # its pitch (roll is fixed, not a variable)
    x[0, symmetry.n_parents + 1] = -0.1  # its yaw
    active, theta = problem.decode(x)
    orbit = np.flatnonzero(symmetry.group == 0)
    np.testing.assert_array_equal(np.flatnonzero(active[0]), orbit)
    np.testing.assert_allclose(theta[0, orbit], symmetry.f_mult[orbit] * [0.0, 0.4, -0.1])
    count, _ = problem.coverage(x)
    assert count[0] == len(orbit)
    assert problem.n_var == symmetry.n_parents * 3
    assert np.all(problem.xl[symmetry.n_parents :: 2] == pytest.approx(np.radians(-65)))


def test_front_and_pick_by_count() -> None:
    f = np.array([[4, -3.0], [4, -2.0], [8, -5.0], [2, -1.0], [8, -5.0], [6, -4.5], [6, -1.0]])
    front = pareto_indices(f)
    assert f[front].tolist() == [[2, -1.0], [4, -3.0], [6, -4.5], [8, -5.0]]
    assert pick_by_count(f, 6) == 5
    with pytest.raises(ValueError, match=r"no design with 5 sensors.*\[2, 4, 6, 8\]"):
        pick_by_count(f, 5)
