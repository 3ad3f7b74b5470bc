"""Simulated world: robot, depth cameras, ray casting, occupancy map, Gymnasium environments.

Importing this package registers the sensor-scheduling environments::

    import gymnasium as gym
    import envs  # noqa: F401

    env = gym.make("ManySensor/LadderScan-v0", k_max=1)
"""

import os

import numba
from gymnasium.envs.registration import register

from envs.kernel_cache import refresh_kernel_cache

refresh_kernel_cache()  # before any cached kernel loads

# Vector environments fork worker processes; GNU OpenMP, numba's default threading layer here,
# crashes a forked child once the parent has run a parallel kernel. Choose a fork-safe layer
# (TBB when installed, as the project declares; else numba's workqueue) unless the user picked one.
if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "forksafe"

SCHEDULING_SCENES = {
    "LadderScan": "ladder_scan",
    "SurpriseValve": "surprise_valve",
    "StairClimb": "stair_climb",
}

for _name, _scene in SCHEDULING_SCENES.items():
    register(
        id=f"ManySensor/{_name}-v0",
        entry_point="envs.scheduling.env:SensorSchedulingEnv",
        kwargs={"scene": _scene},
    )

# Any scene file: gym.make(SCENE_FILE_ENV_ID, scene="my_scene.json") (README "Your own scene").
SCENE_FILE_ENV_ID = "ManySensor/Scene-v0"
# No default scene: without scene= the config refuses to build rather than fall back to one.
register(
    id=SCENE_FILE_ENV_ID,
    entry_point="envs.scheduling.env:SensorSchedulingEnv",
    kwargs={"scene": None},
)

# Procedural scenes, a new one per reset (envs.scheduling.procedural).
register(
    id="ManySensor/Procedural-v0",
    entry_point="envs.scheduling.procedural:ProceduralSchedulingEnv",
)

# Online multi-robot exploration ([S] §7); needs a registered region model (import agents.team).
register(id="ManySensor/TeamExploration-v0", entry_point="envs.team.wrapper:CentralisedTeamEnv")
