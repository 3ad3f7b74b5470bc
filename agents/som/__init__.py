"""SOM team planner for multi-robot active perception ([S] Best, Faigl, Fitch) and its baselines.

Everything a user needs to state a problem, plan and check the plan::

    from agents.som import Node, Problem, Robot, SOMConfig, SOMPlanner, PostOptConfig
"""

from agents.som.config import PostOptConfig, SOMConfig, freeze_epoch
from agents.som.geometry import GeometryBackend, Regions, make_backend
from agents.som.io import load_plan, load_problem, save_plan, save_problem
from agents.som.plan import Plan, path_cost
from agents.som.planner import SOMPlanner
from agents.som.problem import OBSERVE_TOL, Credit, Node, PathMode, Problem, Robot
from agents.som.results import EpochInfo, SOMResult

__all__ = [
    "OBSERVE_TOL",
    "Credit",
    "EpochInfo",
    "GeometryBackend",
    "Node",
    "PathMode",
    "Plan",
    "PostOptConfig",
    "Problem",
    "Regions",
    "Robot",
    "SOMConfig",
    "SOMPlanner",
    "SOMResult",
    "freeze_epoch",
    "load_plan",
    "load_problem",
    "make_backend",
    "path_cost",
    "save_plan",
    "save_problem",
]
