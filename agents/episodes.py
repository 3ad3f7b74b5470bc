"""One scheduler episode on a scheduling environment, and the specification that names it.

:func:`run_episode` is what the evaluation harness (:mod:`experiments.harness`, many runs,
stored and resumed) and the RL trainer's periodic evaluation share, so both measure an agent the
same way: the paper's metrics (IG/S and SC/S, bits and voxels per step), the entropy reduction
per step ``H_0 - IG/S`` (bits), the time the object of interest was first seen (s) and the
planning time per step (s), with the per-step curves.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from agents import make_scheduler
from agents.base import Scheduler
from envs.design import load_design
from envs.provenance import code_version, json_values
from envs.scenes import read_scene


@dataclass(frozen=True)
class AgentSpec:
    """A scheduler by registry name (:data:`agents.SCHEDULERS`) with settings, under a label."""

    label: str
    scheduler: str
    settings: Mapping[str, Any] = field(default_factory=dict)

    def build(self) -> Scheduler:
        return make_scheduler(self.scheduler, **dict(self.settings))


@dataclass(frozen=True)
class RunSpec:
    """One episode: agent × environment id × seed, with environment overrides.

    A ``scene`` override (a scene file or shipped scene name) is read once per spec: the run is
    labelled by the scene's own ``name`` and recorded by its file's content digest.
    """

    agent: AgentSpec
    env_id: str
    seed: int
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)

    @cached_property
    def _scene_file(self) -> tuple[str, str] | None:
        """(name, content digest) of the ``scene`` override; None without one."""
        if self.env_kwargs.get("scene") is None:
            return None
        scene, digest = read_scene(self.env_kwargs["scene"])
        return scene.name, digest

    @property
    def scene(self) -> str:
        """What tables call the scene: its own ``name`` when the spec gives a scene, else the
        environment id's (``LadderScan-v0`` of ``ManySensor/LadderScan-v0``)."""
        scene_file = self._scene_file
        return self.env_id.split("/")[-1] if scene_file is None else scene_file[0]

    @property
    def key(self) -> str:
        return f"{self.agent.label}__{self.scene}__seed{self.seed}"

    def provenance(self) -> dict[str, Any]:
        """What a stored run must match to be reused: the full specification (JSON values)
        and the code version. Design and scene files are recorded by their contents, not their
        paths, so an edited file is rerun (a file that no longer loads is an error) and a moved
        checkout (or results folder) reuses its runs."""
        env_kwargs = dict(self.env_kwargs)
        if env_kwargs.get("design") is not None:
            env_kwargs["design"] = design_digest(env_kwargs["design"])
        if self._scene_file is not None:
            env_kwargs["scene"] = self._scene_file[1]
        spec = {
            "scheduler": self.agent.scheduler,
            "settings": dict(self.agent.settings),
            "env_id": self.env_id,
            "seed": self.seed,
            "env_kwargs": env_kwargs,
            "code": code_version(),
        }
        return json_values(spec)


def design_digest(path: str | Path) -> str:
    """``sha256:<hex>`` of the design file's contents as loaded (key order and formatting do
    not count); a malformed file raises :func:`envs.design.load_design`'s error."""
    # The robot description's path as the file gives it (relative to it), not as resolved here.
    folder = Path(path).resolve().parent
    text = json.dumps(load_design(path).to_dict(folder), sort_keys=True)
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


@dataclass
class RunResult:
    """Metrics and per-step curves of one episode (``scene``: :attr:`RunSpec.scene`)."""

    agent: str
    env_id: str
    scene: str
    seed: int
    ig_per_step: float
    entropy_reduction_per_step: float
    sc_per_step: float
    object_first_seen_time: float | None
    planning_time_per_step: float
    map_entropy: list[float]
    surface_count: list[float]
    sim_time: list[float]
    cameras: list[list[int]]


def run_episode(spec: RunSpec, agent_factory: Callable[[], Scheduler] | None = None) -> RunResult:
    """Run one episode. The agent's planning time is measured; the env is told the agent's
    declared time, else the measured one where its config asks for ``"measured"``."""
    env = gym.make(spec.env_id, **dict(spec.env_kwargs))
    try:
        agent = agent_factory() if agent_factory is not None else spec.agent.build()
        observation, info = env.reset(seed=spec.seed)
        model = env.unwrapped.model
        agent.reset(model, seed=spec.seed)
        initial_entropy = info["map_entropy"]
        # A configured t_plan (seconds) stands unless the agent declares its own.
        measured_planning = model.config["planning_time"] == "measured"
        planning, sim_time, cameras = [], [], []
        terminated = truncated = False
        while not (terminated or truncated):
            start = time.perf_counter()
            action = agent.act(observation, model)
            measured = time.perf_counter() - start
            declared = agent.declared_planning_time()
            planning.append(measured)
            if declared is None and measured_planning:
                declared = measured  # the act alone, without the harness's own overhead
            if declared is not None:
                model.declare_planning_time(declared)
            observation, _, terminated, truncated, info = env.step(action)
            sim_time.append(info["sim_time"])
            cameras.append(list(info["cameras"]))
        summary = info["episode_summary"]
        history = env.unwrapped.history
    finally:
        env.close()
    return RunResult(
        agent=spec.agent.label,
        env_id=spec.env_id,
        scene=spec.scene,
        seed=spec.seed,
        ig_per_step=summary["ig_per_step"],
        entropy_reduction_per_step=initial_entropy - summary["ig_per_step"],
        sc_per_step=summary["sc_per_step"],
        object_first_seen_time=summary["object_first_seen_time"],
        planning_time_per_step=float(np.mean(planning)),
        map_entropy=history["map_entropy"],
        surface_count=history["surface_count"],
        sim_time=sim_time,
        cameras=cameras,
    )
