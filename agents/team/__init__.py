"""Team agents for the online exploration world ([S] §7): the SOM re-planner, a greedy
baseline and the offline full-information reference. Importing this package registers the
``"pipeline"`` region model of :mod:`envs.team`."""

from agents.team.perception_model import PipelineRegionModel

__all__ = ["PipelineRegionModel"]
