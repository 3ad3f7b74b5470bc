"""IK on described chains against forward kinematics (pybullet_data robots and the shipped one)."""

from __future__ import annotations

import numpy as np
import pytest

from envs.motion.ik import IKError, LimbIK
from envs.robot import Robot
from tests.motion.robots import SPECS


@pytest.fixture(scope="module", params=sorted(SPECS))
def solver(request):
    spec = SPECS[request.param]()
    with Robot(spec.urdf) as robot:
        yield LimbIK(robot, spec.limbs)


def _random_pose(rng):
    quaternion = rng.normal(size=4)
    return rng.uniform(-1, 1, 3), quaternion / np.linalg.norm(quaternion)


def test_jacobian_matches_finite_differences(solver):
    rng = np.random.default_rng(1)
    robot = solver.robot
    q = solver.clamp(rng.uniform(-1, 1, len(robot.joint_names)))
    position, quaternion = _random_pose(rng)
    robot.set_configuration(position, quaternion, q)
    for chain in solver.chains.values():
        point, jac = chain.jacobian(robot.link_poses())
        for k, column in enumerate(chain.columns):
            h = 1e-4  # central differences; PyBullet's link states carry ~1e-7 m of rounding
            ends = []
            for step in (h, -h):
                shifted = q.copy()
                shifted[column] += step
                robot.set_configuration(joint_angles=shifted)
                ends.append(chain.contact_position(robot))
            robot.set_configuration(joint_angles=q)
            np.testing.assert_allclose(jac[:, k], (ends[0] - ends[1]) / (2 * h), atol=2e-3)


def test_round_trip_through_forward_kinematics(solver):
    """Targets from FK of a random configuration are reached; FK of the answer confirms it."""
    rng = np.random.default_rng(2)
    robot = solver.robot
    n = len(robot.joint_names)
    for _ in range(8):
        truth = solver.clamp(rng.uniform(-1.2, 1.2, n))
        position, quaternion = _random_pose(rng)
        robot.set_configuration(position, quaternion, truth)
        targets = solver.contact_positions()
        seed = solver.clamp(truth + rng.normal(0.0, 0.15, n))
        result = solver.solve(position, quaternion, targets, seed)
        robot.set_configuration(position, quaternion, np.zeros(n))  # forget the solver's state
        robot.set_configuration(joint_angles=result.joint_angles)
        for name, chain in solver.chains.items():
            assert np.linalg.norm(chain.contact_position(robot) - targets[name]) <= 1e-3


def test_unreachable_target_raises_and_is_flagged(solver):
    robot = solver.robot
    n = len(robot.joint_names)
    limb = next(iter(solver.chains))
    far = {limb: np.array([5.0, 0.0, 0.0])}
    with pytest.raises(IKError, match=limb):
        solver.solve((0, 0, 0), (0, 0, 0, 1), far, np.zeros(n))
    result = solver.solve((0, 0, 0), (0, 0, 0, 1), far, np.zeros(n), strict=False)
    assert not result.reached and result.errors[limb] > 1.0


def test_joint_limits_are_enforced():
    """Aliengo's knee cannot straighten past -0.646 rad: a target needing it is refused, and
    the best effort stays inside the limits."""
    spec = SPECS["aliengo"]()
    with Robot(spec.urdf) as robot:
        solver = LimbIK(robot, spec.limbs[:1])
        chain = solver.chains["FR"]
        n = len(robot.joint_names)
        q = np.zeros(n)
        q[chain.columns] = (0.0, 0.0, -0.646)
        robot.set_configuration((0, 0, 0), (0, 0, 0, 1), q)
        reach = np.linalg.norm(chain.contact_position(robot) - robot.link_pose("FR_upper")[0])
        target = robot.link_pose("FR_upper")[0] + np.array([0.0, 0.0, -(reach + 0.02)])
        with pytest.raises(IKError):
            solver.solve((0, 0, 0), (0, 0, 0, 1), {"FR": target}, q)
        result = solver.solve((0, 0, 0), (0, 0, 0, 1), {"FR": target}, q, strict=False)
        angles = result.joint_angles[chain.columns]
        assert np.all(angles >= chain.lower) and np.all(angles <= chain.upper)
        assert angles[2] == pytest.approx(-0.646, abs=1e-3)


def test_unknown_limb_is_an_error(solver):
    with pytest.raises(ValueError, match="unknown limbs"):
        solver.solve((0, 0, 0), (0, 0, 0, 1), {"tail": (0, 0, 0)}, solver.robot.joint_angles)
