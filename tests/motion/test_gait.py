"""Gait generator: feet on the ground in stance, swing clearance, terrain, turning, limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import Delaunay
from scipy.spatial.transform import Rotation

from envs.motion import terrain as terrains
from envs.motion.gait import GaitSpec, Motion, generate
from envs.motion.model import MotionModel
from envs.motion.path import Path
from tests.motion.robots import SPECS

STRAIGHT = Path(np.array([[0.0, 0.0], [0.6, 0.0]]))


@pytest.fixture(scope="module")
def aliengo():
    model = MotionModel(SPECS["aliengo"]())
    yield model
    model.close()


@pytest.fixture(scope="module")
def laikago():
    model = MotionModel(SPECS["laikago"]())
    yield model
    model.close()


def _foot_heights(model: MotionModel, motion: Motion, terrain) -> np.ndarray:
    """(N, L) height of each foot's lowest point above the terrain below its target."""
    out = np.empty(motion.contacts.shape)
    for i in range(len(motion.times)):
        model.robot.set_configuration(
            motion.base_positions[i], motion.base_quaternions[i], motion.joint_angles[i]
        )
        ground = terrain.height(motion.feet[i, :, :2])
        out[i] = [model.foot_lowest(limb) for limb in model.limbs] - ground
    return out


def _check_feet(model, motion, terrain, swing_height):
    heights = _foot_heights(model, motion, terrain)
    stance = motion.contacts
    assert np.max(np.abs(heights[stance])) <= 0.01
    assert np.min(heights) >= -0.01  # no foot below the ground, swinging or not
    # Mid-swing (horizontal motion) the foot is well clear of the ground below it.
    lifted = heights[~stance]
    assert lifted.size and np.max(lifted) >= 0.9 * swing_height


@pytest.mark.parametrize("gait", ["crawl", "trot"])
def test_flat_walk_feet_on_ground_and_swing_clear(aliengo, gait):
    spec = GaitSpec(gait=gait, speed=0.3, step_length=0.15, swing_height=0.06)
    flat = terrains.flat()
    motion = generate(aliengo, STRAIGHT, flat, spec)
    _check_feet(aliengo, motion, flat, spec.swing_height)
    in_air = (~motion.contacts).sum(axis=1)
    if gait == "crawl":  # one leg at a time: statically stable
        assert in_air.max() == 1
    else:  # diagonal pairs
        pairs = {frozenset(np.flatnonzero(~c)) for c in motion.contacts if (~c).sum() == 2}
        names = [{aliengo.limbs[k] for k in pair} for pair in pairs]
        assert names and all(n in ({"FL", "RR"}, {"FR", "RL"}) for n in names)
    assert motion.base_positions[-1, 0] == pytest.approx(0.6)


def test_feet_stay_put_in_stance(aliengo):
    motion = generate(aliengo, STRAIGHT, terrains.flat(), GaitSpec(speed=0.3))
    for k in range(len(aliengo.limbs)):
        down = motion.contacts[:, k]
        starts = np.flatnonzero(down[1:] & down[:-1])
        moved = np.linalg.norm(motion.feet[starts + 1, k] - motion.feet[starts, k], axis=1)
        assert np.max(moved) < 1e-9


def test_slope_pitches_the_base_and_keeps_its_height(aliengo):
    angle = math.radians(12)
    ground = terrains.slope(angle)
    spec = GaitSpec(speed=0.3, stance_height=0.33)
    motion = generate(aliengo, STRAIGHT, ground, spec)
    _check_feet(aliengo, motion, ground, spec.swing_height)
    yaw, pitch, roll = Rotation.from_quat(motion.base_quaternions).as_euler("ZYX").T
    np.testing.assert_allclose(pitch, -angle, atol=math.radians(1))
    np.testing.assert_allclose(roll, 0.0, atol=1e-6)
    above = motion.base_positions[:, 2] - ground.height(motion.base_positions[:, :2])
    # The crawl sways the base up to ~8 cm fore and aft of the path (over each support
    # triangle) at the path point's height: tan(12 deg) * 8 cm ~ 1.7 cm either way.
    np.testing.assert_allclose(above, 0.33 / math.cos(angle), atol=0.025)


def test_stairs_raise_the_base_by_the_total_rise(aliengo):
    steps = terrains.stairs(start=0.3, rise=0.06, run=0.3, steps=3)
    path = Path(np.array([[0.0, 0.0], [1.4, 0.0]]))
    spec = GaitSpec(speed=0.3, step_length=0.15, stance_height=0.33, swing_height=0.05)
    motion = generate(aliengo, path, steps, spec)
    _check_feet(aliengo, motion, steps, spec.swing_height)
    z = motion.base_positions[:, 2]
    assert z[0] == pytest.approx(0.33, abs=0.01)
    assert z[-1] == pytest.approx(0.33 + 0.18, abs=0.01)
    # Climbs: pitch changes as feet land on a new tread move the base by millimetres only.
    assert np.all(np.diff(z) >= -0.01)
    under = z - steps.height(motion.feet.reshape(-1, 3)[:, :2]).reshape(-1, 4).mean(axis=1)
    assert np.all(np.abs(under - 0.33) < 0.06)


def test_heading_follows_the_waypoints(aliengo):
    path = Path(np.array([[0.0, 0.0], [0.6, 0.0], [0.6, 0.6]]), turn_window=0.1)
    motion = generate(aliengo, path, terrains.flat(), GaitSpec("trot", speed=0.3))  # no sway
    yaw = Rotation.from_quat(motion.base_quaternions).as_euler("ZYX")[:, 0]
    xy = motion.base_positions[:, :2]
    first = (xy[:, 1] < 1e-9) & (xy[:, 0] < 0.45)
    second = (xy[:, 0] > 0.6 - 1e-9) & (xy[:, 1] > 0.15)
    np.testing.assert_allclose(yaw[first], 0.0, atol=1e-6)
    np.testing.assert_allclose(yaw[second], math.pi / 2, atol=1e-6)
    assert np.max(np.abs(np.diff(yaw))) < 0.2  # turns smoothly through the corner
    _check_feet(aliengo, motion, terrains.flat(), 0.06)


@pytest.mark.parametrize("duty", [0.75, 0.8, 0.9])
def test_crawl_keeps_the_base_over_its_support_polygon(aliengo, duty):
    """Static stability: the base's ground projection inside the hull of the feet down."""
    path = Path(np.array([[0.0, 0.0], [0.6, 0.0], [0.6, 0.4]]))
    motion = generate(aliengo, path, terrains.flat(), GaitSpec(speed=0.3, duty=duty))
    for i in range(len(motion.times)):
        down = motion.feet[i][motion.contacts[i]][:, :2]
        assert Delaunay(down).find_simplex(motion.base_positions[i, :2]) >= 0, motion.times[i]
    np.testing.assert_allclose(motion.base_positions[-1, :2], (0.6, 0.4), atol=1e-9)


def test_joint_limits_never_exceeded(aliengo):
    motion = generate(aliengo, STRAIGHT, terrains.flat(), GaitSpec(gait="trot", speed=0.4))
    for chain in aliengo.ik.chains.values():
        angles = motion.joint_angles[:, chain.columns]
        assert np.all(angles >= chain.lower) and np.all(angles <= chain.upper)


def test_unreachable_stance_height_is_an_error(aliengo):
    with pytest.raises(ValueError, match="unreachable"):
        generate(aliengo, STRAIGHT, terrains.flat(), GaitSpec(stance_height=0.8))


def test_y_up_robot_walks_on_its_feet(laikago):
    """Laikago's URDF base is y-up, z-forward: the canonical frame puts it on its feet."""
    motion = generate(laikago, STRAIGHT, terrains.flat(), GaitSpec(speed=0.3))
    heights = _foot_heights(laikago, motion, terrains.flat())
    assert np.max(np.abs(heights[0])) <= 0.01  # all four feet down at t = 0
    _check_feet(laikago, motion, terrains.flat(), 0.06)
    # Base forward axis (URDF +z) points along the walk, the up axis (URDF +y) up.
    rotation = Rotation.from_quat(motion.base_quaternions[0]).as_matrix()
    np.testing.assert_allclose(rotation[:, 2], (1, 0, 0), atol=1e-9)
    np.testing.assert_allclose(rotation[:, 1], (0, 0, 1), atol=1e-9)


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("gait", "gallop", "gait must be one of"),
        ("speed", 0.0, "speed must be"),
        ("duty", 0.6, "duty of a crawl"),
        ("step_length", math.inf, "step_length must be"),
    ],
)
def test_gait_spec_validation(field, value, match):
    with pytest.raises(ValueError, match=match):
        GaitSpec(**{field: value})


def test_gait_spec_from_dict_rejects_unknown_keys():
    with pytest.raises(ValueError, match=r"scene\.motion\.sped: unknown key"):
        GaitSpec.from_dict({"sped": 0.2}, "scene.motion")


def test_closest_in_polygon_against_a_dense_sample():
    from envs.motion.gait import closest_in_polygon

    rng = np.random.default_rng(3)
    triangle = np.array([[0.0, 0.0], [1.0, 0.2], [0.3, 0.9]])
    weights = rng.dirichlet(np.ones(3), 20000)
    dense = weights @ triangle
    for point in rng.uniform(-1, 2, (25, 2)):
        got = closest_in_polygon(triangle, point)
        best = dense[np.argmin(np.linalg.norm(dense - point, axis=1))]
        assert np.linalg.norm(got - point) <= np.linalg.norm(best - point) + 1e-12
        barycentric = np.linalg.solve(np.vstack([triangle.T, np.ones(3)]), [*got, 1.0])
        assert np.all(barycentric >= -1e-9)  # on the triangle
