"""Online multi-robot exploration and active perception world ([S] §7).

``TeamExplorationEnv`` (PettingZoo parallel API, one agent per robot) and
``CentralisedTeamEnv`` (Gymnasium, joint action; registered as
``ManySensor/TeamExploration-v0``). Their region model comes from a registry:
``import agents.team`` registers the point-cloud pipeline of [S] §6.1 under ``"pipeline"``.
"""

from envs.team.config import DENSITIES, ScenePlacement, TeamConfig
from envs.team.env import TeamExplorationEnv
from envs.team.regions import (
    EXPLORATION,
    PRIMARY,
    Region,
    RegionModel,
    make_region_model,
    register_region_model,
)
from envs.team.world import TeamWorld
from envs.team.wrapper import CentralisedTeamEnv

__all__ = [
    "DENSITIES",
    "EXPLORATION",
    "PRIMARY",
    "CentralisedTeamEnv",
    "Region",
    "RegionModel",
    "ScenePlacement",
    "TeamConfig",
    "TeamExplorationEnv",
    "TeamWorld",
    "make_region_model",
    "register_region_model",
]
