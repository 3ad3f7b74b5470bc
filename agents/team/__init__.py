"""Team agents for the online exploration world ([S] §7): the SOM re-planner (horizons, adapt
or restart), the offline full-information reference, a greedy nearest-reward baseline and an
episode runner. Importing this package registers the ``"pipeline"`` region model of
:mod:`envs.team`."""

from agents.team.episode import EpisodeResult, run_episode
from agents.team.greedy import GreedyTeamAgent
from agents.team.perception_model import PipelineRegionModel
from agents.team.planner_agent import PlanRecord, SOMTeamAgent, TeamPlannerConfig

__all__ = [
    "EpisodeResult",
    "GreedyTeamAgent",
    "PipelineRegionModel",
    "PlanRecord",
    "SOMTeamAgent",
    "TeamPlannerConfig",
    "run_episode",
]
