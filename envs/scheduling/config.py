"""Configuration of the sensor-scheduling environment: defaults and validation."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

TIME_MODES = ("fixed", "compute")


def default_config() -> dict[str, Any]:
    """Defaults of :class:`~envs.scheduling.env.SensorSchedulingEnv` (units inline)."""
    return {
        "scene": "ladder_scan",  # shipped scene name or path to a scene file (JSON)
        "design": None,  # design file (JSON); None = the shipped default design
        "k_max": 1,  # cameras acquired and inserted per step, at most
        "resolution": 0.05,  # voxel edge δ (m)
        "map_size": 15.0,  # edge of the mapped cube, centred on the base at t = 0 (m)
        "episode_length": 100,  # T, steps per episode
        "noise": True,  # axial depth noise σ = λ_a z² on every acquisition
        "endpoint_model": "gaussian",  # "gaussian" ([P] eq. 6–7) or "fixed" (OctoMap's p_hit)
        "time_mode": "fixed",  # "fixed": Δt per step; "compute": Δt = t_plan + K·t_acq
        "step_time": 0.1,  # Δt of one step in "fixed" mode (s)
        "acquisition_time": 0.45,  # t_acq per camera in "compute" mode (s; [P] Table 8)
        "planning_time": "measured",  # "compute" mode t_plan: "measured" (agent wall time) or s
        "image_scale": 1.0,  # camera resolution factor (< 1 renders fewer pixels)
        "summary_rays": (4, 4),  # per-camera sparse ray grid (columns, rows) for observations
        "entropy_grid_cells": (8, 8, 4),  # coarse entropy grid around the base (x, y, z cells)
        "entropy_grid_extent": (4.0, 4.0, 2.0),  # size of that grid's box (m)
        "object_seen_fraction": 0.1,  # object of interest seen when this share of its voxels
        # has P ≥ P_occ
    }


def _require(condition: bool, key: str, allowed: str, value: Any) -> None:
    if not condition:
        raise ValueError(f"config '{key}' must be {allowed}, got {value!r}")


def _is_number(value: Any) -> bool:
    """A finite int or float (bools are not numbers here)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _is_count(value: Any) -> bool:
    """An int >= 1 (not a bool)."""
    return isinstance(value, int) and not isinstance(value, bool) and value >= 1


def _as_tuple(value: Any) -> tuple | None:
    """``value`` as a tuple if it is a list or tuple, else None."""
    return tuple(value) if isinstance(value, list | tuple) else None


def resolve_config(overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Defaults updated with ``overrides``, validated; errors name the key and allowed values."""
    config = default_config()
    for key, value in (overrides or {}).items():
        if key not in config:
            raise ValueError(f"unknown config key {key!r}; valid keys: {sorted(config)}")
        config[key] = value
    c = config
    _require(
        isinstance(c["scene"], str | os.PathLike) and str(c["scene"]) != "",
        "scene",
        "a shipped scene name or the path of a scene file",
        c["scene"],
    )
    for key in ("k_max", "episode_length"):
        _require(_is_count(c[key]), key, "an integer >= 1", c[key])
    for key in ("resolution", "map_size", "step_time", "acquisition_time"):
        _require(_is_number(c[key]) and c[key] > 0, key, "a positive finite number", c[key])
    _require(isinstance(c["noise"], bool), "noise", "true or false", c["noise"])
    _require(c["time_mode"] in TIME_MODES, "time_mode", f"one of {TIME_MODES}", c["time_mode"])
    planning = c["planning_time"]
    _require(
        planning == "measured" or (_is_number(planning) and planning >= 0),
        "planning_time",
        "'measured' or a finite number of seconds >= 0",
        planning,
    )
    _require(
        _is_number(c["image_scale"]) and 0 < c["image_scale"] <= 1,
        "image_scale",
        "a number in (0, 1]",
        c["image_scale"],
    )
    for key, n in (("summary_rays", 2), ("entropy_grid_cells", 3)):
        value = _as_tuple(c[key])
        _require(
            value is not None and len(value) == n and all(_is_count(v) for v in value),
            key,
            f"{n} positive integers",
            c[key],
        )
        c[key] = value
    extent = _as_tuple(c["entropy_grid_extent"])
    _require(
        extent is not None and len(extent) == 3 and all(_is_number(v) and v > 0 for v in extent),
        "entropy_grid_extent",
        "3 positive numbers (m)",
        c["entropy_grid_extent"],
    )
    c["entropy_grid_extent"] = extent
    _require(
        _is_number(c["object_seen_fraction"]) and 0 < c["object_seen_fraction"] <= 1,
        "object_seen_fraction",
        "a number in (0, 1]",
        c["object_seen_fraction"],
    )
    return config
