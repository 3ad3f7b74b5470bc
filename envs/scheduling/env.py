"""``SensorSchedulingEnv``: choose which of a robot's K depth cameras to process each step.

Each step the agent picks at most ``k_max`` cameras (a ``MultiBinary(K)`` vector; the space is
:class:`~envs.scheduling.spaces.CameraSelection`, whose samples are always legal); the environment
acquires their depth frames at the robot's current configuration, inserts them into a
probabilistic occupancy map and advances the robot along the scene's trajectory by Δt.

- Reward: the map-entropy loss of the step, ``IG_{t-1} − IG_t`` in bits ([P] eq. 18).
- Time: ``time_mode="fixed"`` advances a fixed ``step_time``; ``"compute"`` advances
  ``t_plan + K_active·t_acq`` with ``t_plan`` declared through ``model.declare_planning_time``, a
  configured number of seconds, or measured as the agent's wall time between steps ([P] Figs. 15,
  19, Table 6). A measured t_plan makes episodes depend on the machine, as on a real robot.
- Episodes last ``episode_length`` steps (T) and then terminate; the last ``info`` carries an
  ``episode_summary`` with IG/S and SC/S (means of IG_t and SC_t over the T steps) and the time
  the object of interest was first seen.
- Model access for model-based schedulers: ``env.unwrapped.model`` (a
  :class:`~envs.scheduling.model.SchedulingModel`).
"""

from __future__ import annotations

import time as wallclock
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from envs.scheduling.config import resolve_config
from envs.scheduling.model import SchedulingModel
from envs.scheduling.observation import ObservationBuilder
from envs.scheduling.spaces import CameraSelection


class SensorSchedulingEnv(gym.Env):
    """Many-camera acquisition scheduling on a moving robot (see module docstring).

    Args:
        render_mode: ``None`` or ``"rgb_array"``.
        config: overrides of :func:`~envs.scheduling.config.default_config`.
        **overrides: more config overrides (e.g. ``k_max=5``, ``design="my.json"``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        render_mode: str | None = None,
        config: dict[str, Any] | None = None,
        **overrides: Any,
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.config = resolve_config({**(config or {}), **overrides})
        self.model = SchedulingModel(self.config)
        self.n_cameras = self.model.n_cameras
        self.k_max = self.model.k_max
        self.action_space = CameraSelection(self.n_cameras, self.k_max)
        self._observer = ObservationBuilder(self.model)
        self.observation_space = self._observer.space
        self._activations = np.zeros(self.n_cameras, dtype=np.int64)
        self._last_used = np.full(self.n_cameras, -1, dtype=np.int64)
        self._history: dict[str, list[float]] = {"map_entropy": [], "surface_count": []}
        self._first_seen: float | None = None
        self._last_step_end = wallclock.perf_counter()
        self._active: tuple[int, ...] = ()
        self._reset_done = False

    # ---------------------------------------------------------------------------- API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        self.model.reset()
        self._activations[:] = 0
        self._last_used[:] = -1
        self._history = {"map_entropy": [], "surface_count": []}
        self._first_seen = None
        self._active = ()
        self._reset_done = True
        observation = self._observer.observe(self._activations, self._last_used)
        self._last_step_end = wallclock.perf_counter()
        return observation, self._info(planning_time=None, step_time=0.0, results=[])

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        started = wallclock.perf_counter()
        if not self._reset_done:
            # Gymnasium's wrappers enforce this only through gym.make; without a reset the
            # noise generator is unseeded and the episode unreproducible.
            raise RuntimeError("call reset() before step()")
        if self.model.step_index >= self.config["episode_length"]:
            raise RuntimeError("the episode is over: call reset() before step()")
        selected = self.validate_action(action)
        planning_time = self._planning_time(started)
        entropy_before = self.model.grid.entropy
        results = []
        for k in selected:
            frame = self.model.acquire(int(k), self.np_random)
            results.append(self.model.insert(frame))
        reward = entropy_before - self.model.grid.entropy
        self._activations[selected] += 1
        self._last_used[selected] = self.model.step_index
        self._active = tuple(int(k) for k in selected)
        step_time = self._step_duration(planning_time, len(selected))
        self.model.step_index += 1
        self.model.move_to(self.model.time + step_time)
        self._history["map_entropy"].append(self.model.grid.entropy)
        self._history["surface_count"].append(float(self.model.grid.surface_count))
        if self._first_seen is None and (
            self.model.object_seen_fraction() >= self.config["object_seen_fraction"]
        ):
            self._first_seen = self.model.time
        terminated = self.model.step_index >= self.config["episode_length"]
        observation = self._observer.observe(self._activations, self._last_used)
        info = self._info(planning_time, step_time, results)
        if terminated:
            info["episode_summary"] = self.episode_summary()
        self._last_step_end = wallclock.perf_counter()
        return observation, float(reward), terminated, False, info

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        from envs.scheduling.render import render_rgb

        return render_rgb(self.model, self._active)

    def close(self) -> None:
        self.model.close()

    # -------------------------------------------------------------------- helpers
    def validate_action(self, action: Any) -> NDArray[np.int64]:
        """Indices of the cameras an action selects; ``ValueError`` naming what is wrong."""
        mask = np.asarray(action)
        if mask.shape != (self.n_cameras,):
            raise ValueError(
                f"action must have shape ({self.n_cameras},) (one entry per camera), "
                f"got {mask.shape}"
            )
        if not np.all((mask == 0) | (mask == 1)):
            raise ValueError(f"action entries must be 0 or 1, got {np.unique(mask).tolist()}")
        selected = np.flatnonzero(mask)
        if len(selected) > self.k_max:
            raise ValueError(
                f"action selects {len(selected)} cameras but k_max = {self.k_max} allows at most "
                f"{self.k_max}"
            )
        return selected

    def _planning_time(self, started: float) -> float | None:
        """t_plan of this step: declared by the agent, else the configured value, else the
        agent's measured wall time since the last step. Fixed time mode uses no t_plan and
        reports only a declared one, so its ``info`` stays deterministic."""
        declared = self.model.take_declared_planning_time()
        if declared is not None or self.config["time_mode"] == "fixed":
            return declared
        planning = self.config["planning_time"]
        return started - self._last_step_end if planning == "measured" else float(planning)

    def _step_duration(self, planning_time: float | None, n_active: int) -> float:
        if self.config["time_mode"] == "fixed":
            return self.config["step_time"]
        return planning_time + n_active * self.config["acquisition_time"]

    def _info(self, planning_time: float | None, step_time: float, results: list) -> dict[str, Any]:
        grid = self.model.grid
        return {
            "map_entropy": grid.entropy,
            "surface_count": grid.surface_count,
            "cameras": self._active,
            "points": tuple(r.n_points - r.n_skipped for r in results),
            "sim_time": self.model.time,
            "step_time": step_time,
            "planning_time": planning_time,
            "object_seen": self._first_seen is not None,
            "object_first_seen_time": self._first_seen,
        }

    def episode_summary(self) -> dict[str, Any]:
        """IG/S and SC/S over the steps so far ([P] eqs. 19–21), steps, first-seen time."""
        history = self._history
        return {
            "steps": len(history["map_entropy"]),
            "ig_per_step": float(np.mean(history["map_entropy"]))
            if history["map_entropy"]
            else 0.0,
            "sc_per_step": float(np.mean(history["surface_count"]))
            if history["surface_count"]
            else 0.0,
            "final_map_entropy": self.model.grid.entropy,
            "final_surface_count": self.model.grid.surface_count,
            "object_first_seen_time": self._first_seen,
            "sim_time": self.model.time,
        }

    @property
    def history(self) -> dict[str, list[float]]:
        """Per-step IG_t (bits) and SC_t (voxels) of the current episode."""
        return {k: list(v) for k, v in self._history.items()}
