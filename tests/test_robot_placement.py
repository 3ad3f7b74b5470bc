"""Placement on robots other than the shipped one: symmetry report, blocked candidates, tasks."""

from __future__ import annotations

import warnings

import pytest

from envs.robot import Robot
from placement.candidates import candidate_search
from placement.config import load_config
from placement.symmetry import build_symmetry
from tests.toy_robots import two_legged


def symmetry_of(path, tolerance):
    config = load_config(robot=path)
    with Robot(path) as robot:
        candidates, _ = candidate_search(robot, config.candidates, None, config.reference_posture)
        return candidates, build_symmetry(
            robot, candidates, config.symmetry_planes, config.reference_posture, tolerance
        )


def test_symmetry_report_on_a_mirrored_mesh_with_a_1mm_asymmetry(tmp_path) -> None:
    path = two_legged(tmp_path, asymmetry=0.001)
    candidates, strict = symmetry_of(path, 1e-4)
    legs = sum(c.link.endswith("_leg") for c in candidates)
    (plane,) = strict.report
    assert plane.plane == "y" and plane.candidates == len(candidates)
    assert plane.matched == len(candidates) - legs  # only the trunk mirrors within 0.1 mm
    _, scaled = symmetry_of(path, None)  # default: scaled to the robot's size
    (plane,) = scaled.report
    assert plane.matched == len(candidates)
    assert plane.max_error == pytest.approx(0.001, abs=1e-5)
    assert 0.001 < plane.tolerance < 0.05
    assert scaled.n_parents == (len(candidates) + _self_mirrored(candidates)) // 2


def _self_mirrored(candidates) -> int:
    """Candidates on the plane y = 0 (trunk +-x and +-z face centres), their own images."""
    return sum(c.link == "trunk" and abs(c.position[1]) < 1e-9 for c in candidates)


def test_a_plane_that_matches_nothing_warns(tmp_path) -> None:
    path = two_legged(tmp_path, trunk_x=0.023, symmetry_planes=["x", "y"])
    with pytest.warns(UserWarning, match="plane x: 0/.*its constraint does nothing"):
        symmetry_of(path, None)


def test_candidates_inside_another_link_are_dropped_and_counted(tmp_path) -> None:
    path = two_legged(tmp_path, leg_inside=0.13, hip_y=0.1)  # legs through the trunk
    config = load_config(robot=path)
    with Robot(path) as robot:
        kept, dropped = candidate_search(robot, config.candidates, None, "zero")
    assert dropped, "the legs' upper faces lie inside the trunk"
    assert all(c.link.endswith("_leg") and b.link == "trunk" for c, b in dropped)
    assert all(b.inside or b.distance < config.candidates.clearance for _, b in dropped)
    positions = {(c.link, c.face, tuple(c.position)) for c, _ in dropped}
    assert not any((c.link, c.face, tuple(c.position)) in positions for c in kept)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        clean = load_config(robot=two_legged(tmp_path))
        with Robot(clean.robot) as robot:
            assert candidate_search(robot, clean.candidates, None, "zero")[1] == []


# Objectives of 16 seeded random individuals on the shipped problem, computed with the code
# before robot descriptions existed (main at 3aa86dd): the shipped problem must be unchanged.
STORED_F = [[22.0, -2222.7804847222], [34.0, -4445.2307194444], [22.0, -0.667875],
            [20.0, -2222.7384847222], [20.0, -1111.7512986111], [34.0, -2223.0337097222],
            [16.0, -0.5413625], [32.0, -8889.5589888889], [32.0, -4445.2094194444],
            [20.0, -0.636675], [28.0, -4445.1467694444], [28.0, -5556.2711805556],
            [26.0, -0.785675], [26.0, -0.71575], [8.0, -0.35025], [40.0, -0.7656125]]  # fmt: skip


def test_shipped_problem_and_table2_are_unchanged() -> None:
    import numpy as np

    from envs.design import load_design
    from envs.rig import default_design_path
    from experiments.placement_common import evaluate
    from placement.pipeline import build

    pipeline = build(load_config())
    try:
        assert (len(pipeline.candidates), pipeline.symmetry.n_parents) == (48, 13)
        assert pipeline.blocked == [] and pipeline.unseeable == []
        problem = pipeline.problem
        x = np.random.default_rng(7).uniform(problem.xl, problem.xu, (16, problem.n_var))
        out: dict = {}
        problem._evaluate(x, out)
        np.testing.assert_allclose(out["F"], STORED_F, rtol=0, atol=1e-9)
    finally:
        pipeline.close()
    # placement/RESULTS.md Table 2, "ours (20)": spherical per task and All, task coverage 100 %.
    config = load_config()
    (result,) = evaluate([load_design(default_design_path())], config.optimisation_tasks, config)
    np.testing.assert_allclose(
        np.round(100 * result.sphere_per_task[0], 2), [87.75, 84.22, 87.87, 88.35]
    )
    assert round(100 * float(result.sphere[0]), 2) == 87.05
    assert float(result.task[0]) == 1.0


def test_task_points_no_candidate_can_see_are_reported(tmp_path) -> None:
    from dataclasses import replace

    from placement.pipeline import build
    from placement.tasks import posture_task, save_task

    path = two_legged(tmp_path)
    config = load_config(robot=path)
    # The point sits at the middle of each leg box: inside it, 2.5 cm from any of its faces.
    effectors = tuple(replace(e, point=(0.0, 0.0, -0.15)) for e in config.end_effectors)
    with Robot(path) as robot:
        stand = posture_task(robot, "zero", effectors)
    lifted = replace(stand.configurations[0], contacts=(False, True))
    task = replace(stand, name="lift_left", configurations=(stand.configurations[0], lifted))
    task_file = save_task(task, tmp_path / "lift_left.json")
    strict = replace(config, end_effectors=effectors, self_hit_tolerance=0.01)
    with pytest.warns(UserWarning, match="1 of 1 task points can be seen by no candidate"):
        pipeline = build(strict, tasks=[str(task_file)])
    assert pipeline.unseeable == [("lift_left", 0, "L")]
    pipeline.close()
    derived = replace(strict, self_hit_tolerance=None)  # from the leg's size: the point shows
    pipeline = build(derived, tasks=[str(task_file)])
    assert pipeline.unseeable == [] and pipeline.config.self_hit_tolerance > 0.3
    pipeline.close()
