"""Named agent specifications shared by the experiments: one name, one scheduler with settings.

:data:`AGENT_SPECS` maps a label to its :class:`~agents.episodes.AgentSpec`:

- every registered scheduler (:data:`agents.SCHEDULERS`) under its own name, default settings;
- ``calibrated_no_visibility`` … ``calibrated_thompson``: the calibrated scheduler with one
  switch changed (:data:`CALIBRATED_ABLATIONS`, ``agents/SCHEDULING_RESULTS.md`` §9b);
- ``metric_<m>``: the ``information_gain`` scheduler (ours' settings: UCB1, index ties, M = 20,
  F = 1 %) with volumetric information metric ``m`` of :mod:`agents.info_gain` in place of
  [P] eq. 13, one per metric that is not a stopping variant of eq. 13 (:data:`METRIC_AGENTS`).

A stored run records its agent's scheduler and settings, so a label keeps one meaning: change a
variant by adding a new label, not by editing an old one.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from agents import SCHEDULERS
from agents.episodes import AgentSpec
from agents.info_gain import METRICS, STOPPING_METRICS

CALIBRATED_ABLATIONS: Mapping[str, Mapping[str, Any]] = MappingProxyType(
    {
        "calibrated_no_visibility": {"visibility": False},
        "calibrated_no_return_model": {"return_model": False},
        "calibrated_no_footprint": {"footprint": False},
        "calibrated_index_ties": {"tie_break": "index"},
        "calibrated_no_exploration": {"exploration": "none"},
        "calibrated_thompson": {"exploration": "thompson", "exploration_scale": 0.5},
    }
)
METRIC_AGENTS: tuple[str, ...] = tuple(f"metric_{m}" for m in METRICS if m not in STOPPING_METRICS)

AGENT_SPECS: Mapping[str, AgentSpec] = MappingProxyType(
    {
        **{name: AgentSpec(name, name) for name in SCHEDULERS},
        **{
            label: AgentSpec(label, "calibrated", dict(settings))
            for label, settings in CALIBRATED_ABLATIONS.items()
        },
        **{
            label: AgentSpec(label, "information_gain", {"metric": label.removeprefix("metric_")})
            for label in METRIC_AGENTS
        },
    }
)


def agent_spec(name: str) -> AgentSpec:
    """The catalogue's agent ``name``; an unknown name is an error listing the known ones."""
    if name not in AGENT_SPECS:
        raise ValueError(f"unknown agent {name!r}; known agents: {sorted(AGENT_SPECS)}")
    return AGENT_SPECS[name]
