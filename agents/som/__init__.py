"""SOM team planner for multi-robot active perception ([S] Best, Faigl, Fitch) and its baselines."""

from agents.som.config import SOMConfig
from agents.som.plan import Plan
from agents.som.planner import EpochInfo, SOMPlanner, SOMResult
from agents.som.problem import Node, PathMode, Problem, Robot

__all__ = [
    "EpochInfo",
    "Node",
    "PathMode",
    "Plan",
    "Problem",
    "Robot",
    "SOMConfig",
    "SOMPlanner",
    "SOMResult",
]
