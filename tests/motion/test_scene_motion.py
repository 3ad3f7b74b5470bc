"""Scene files with a ``motion`` field, generated for the robot they are loaded for."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from envs.motion.model import MotionModel
from envs.scenes import load_scene
from envs.scenes.scene_motion import SceneMotion, UndescribedRobot
from tests.motion.robots import aliengo, laikago

GROUND = {"kind": "box", "size": [8, 8, 0.1], "position": [0, 0, -0.05], "label": "ground"}
PLATFORM = {"kind": "box", "size": [1.0, 1.0, 0.1], "position": [1.0, 0.5, 0.05], "label": "step"}
BEAM = {"kind": "box", "size": [0.2, 2.0, 0.05], "position": [1.0, 0.0, 1.5], "label": "beam"}


def _write(tmp_path, motion, geometry=(GROUND, PLATFORM, BEAM)):
    path = tmp_path / "scene.json"
    scene = {"schema_version": 1, "name": "t", "geometry": list(geometry), "motion": motion}
    path.write_text(json.dumps(scene))
    return path


def _feet_above_ground(model, scene, time, terrain):
    scene.apply(model.robot, time)
    heights = []
    for limb, chain in model.ik.chains.items():
        point = chain.contact_position(model.robot)
        heights.append(model.foot_lowest(limb) - terrain.height(point[None, :2])[0])
    return np.array(heights)


@pytest.fixture(scope="module")
def laikago_model():
    model = MotionModel(laikago())
    yield model
    model.close()


def test_y_up_robot_placed_by_a_scene_stands_on_its_feet(tmp_path, laikago_model):
    """Laikago (URDF base y-up, z-forward) standing on a raised platform, turned 0.3 rad."""
    motion = {"gait": "stand", "position": [1.0, 0.5], "heading": 0.3, "ground_ceiling": 1.0}
    path = _write(tmp_path, motion)
    scene = load_scene(path, robot=laikago())

    terrain = SceneMotion.from_dict(motion).terrain(scene.primitives)
    heights = _feet_above_ground(laikago_model, scene, 0.0, terrain)
    assert np.all(np.abs(heights) <= 0.01)
    rotation = Rotation.from_quat(scene.configuration(0.0).base_quaternion).as_matrix()
    up, forward = rotation[:, 1], rotation[:, 2]  # URDF +y and +z in the world
    np.testing.assert_allclose(up, (0, 0, 1), atol=1e-9)
    np.testing.assert_allclose(forward, (math.cos(0.3), math.sin(0.3), 0), atol=1e-9)


def test_walking_scene_keeps_stance_feet_on_the_scene_ground(tmp_path):
    motion = {
        "gait": "crawl",
        "waypoints": [[-0.5, 0.5], [1.6, 0.5], [1.6, 1.5]],
        "speed": 0.3,
        "ground_ceiling": 1.0,
    }
    description = aliengo()
    scene = load_scene(_write(tmp_path, motion), robot=description)

    terrain = SceneMotion.from_dict(motion).terrain(scene.primitives)
    model = MotionModel(description)
    try:
        times = np.linspace(0.0, scene.trajectory.duration, 40)
        lowest = [np.min(_feet_above_ground(model, scene, t, terrain)) for t in times]
    finally:
        model.close()
    # At every sample at least one foot is down and none is in the ground (the 10 cm platform
    # is crossed, the beam above 1 m ceiling is not ground).
    assert np.all(np.array(lowest) > -0.01) and np.all(np.array(lowest) < 0.01)
    end = scene.configuration(scene.trajectory.duration)
    np.testing.assert_allclose(end.base_position[:2], (1.6, 1.5), atol=1e-9)
    yaw = Rotation.from_quat(end.base_quaternion).as_euler("ZYX")[0]
    assert yaw == pytest.approx(math.pi / 2, abs=1e-6)


@pytest.mark.parametrize(
    ("motion", "match"),
    [
        ({"gait": "crawl", "waypoints": [[0, 0], [1, 0]], "sped": 1}, r"scene\.motion\.sped"),
        ({"gait": "hop", "waypoints": [[0, 0], [1, 0]]}, r"scene\.motion\.gait must be one of"),
        ({"gait": "crawl", "waypoints": [[0, 0]]}, r"scene\.motion\.waypoints"),
        ({"gait": "crawl", "waypoints": [[0, 0], [1, 0]], "position": [0, 0]}, "only for gait"),
        ({"gait": "stand", "speed": 0.2}, r"scene\.motion \(gait 'stand'\)\.speed: unknown"),
        ({"gait": "trot", "waypoints": [[0, 0], [1, 0]], "speed": -1}, r"speed must be"),
        ({"gait": "stand", "stance_height": 3.0}, "scene.motion for aliengo: unreachable"),
    ],
)
def test_bad_motion_fields_name_their_path(tmp_path, motion, match):
    with pytest.raises(ValueError, match=match):
        load_scene(_write(tmp_path, motion, [GROUND]), robot=aliengo())


def test_a_scene_gives_exactly_one_motion_source(tmp_path):
    path = tmp_path / "scene.json"
    data = {"schema_version": 1, "name": "t", "geometry": [GROUND], "motion": {"gait": "stand"}}
    data["trajectory"] = {"joint_names": [], "keyframes": [{"time": 0, "base_position": [0, 0, 0]}]}
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="exactly one of the fields"):
        load_scene(path)


def test_motion_needs_a_described_robot(tmp_path):
    with pytest.raises(ValueError, match="no robot description"):
        load_scene(_write(tmp_path, {"gait": "stand"}), robot=UndescribedRobot("x", "x.urdf"))


def test_motion_defaults_to_the_shipped_robot(tmp_path):
    scene = load_scene(_write(tmp_path, {"gait": "stand"}, [GROUND]))
    assert scene.trajectory.joint_names[0] == "FL_hip_roll"


def test_env_generates_a_scene_motion_for_the_robot_carrying_the_cameras(tmp_path, laikago_model):
    """The env builds a y-up laikago (one camera) on a scene with a ``stand`` motion: the
    motion is generated for laikago, whose feet are on the ground at t = 0."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the environments)

    description = tmp_path / "laikago.json"
    description.write_text(json.dumps(laikago().content()))
    design = tmp_path / "design.json"
    design.write_text(
        json.dumps(
            {
                "schema_version": 1,
                "name": "one-camera",
                "robot": "laikago",
                "robot_description": "laikago.json",
                "robot_digest": laikago().digest(),
                "sensors": [
                    {
                        "name": "front",
                        "link": "chassis",
                        "position": [0.0, 0.15, 0.35],
                        "quaternion": [0.0, 0.0, 0.0, 1.0],
                    }
                ],
            }
        )
    )
    scene = _write(tmp_path, {"gait": "stand", "position": [0.0, 0.0]}, [GROUND])
    env = gym.make("ManySensor/LadderScan-v0", design=str(design), scene=str(scene), k_max=1)
    try:
        env.reset(seed=0)
        robot = env.unwrapped.model.robot
        assert robot.description.name == "laikago"
        laikago_model.robot.set_configuration(
            robot.base_position, robot.base_orientation, robot.joint_angles
        )
        heights = [laikago_model.foot_lowest(limb) for limb in laikago_model.limbs]
        assert np.all(np.abs(heights) <= 0.01)
    finally:
        env.close()
