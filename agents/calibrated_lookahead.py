"""The non-myopic planner fed by the calibrated scheduler's predictions.

:class:`CalibratedLookaheadScheduler` is :class:`~agents.calibrated.CalibratedScheduler` (same
camera and pixel draws, same return model, same exploration and learning) whose choice is the
first step of a plan over the next H steps of the robot's known motion, found by the beam
search of :mod:`agents.lookahead` (SCHEDULING_RESULTS §8):

1. the sampled pixels of every sampled camera are cast at the camera's pose now and at the next
   H − 1 acquisition times (:func:`agents.lookahead.rays_at`, the robot's body posed there for
   self-occlusion where ``future_self_occlusion``);
2. each ray's calibrated prediction is split voxel by voxel
   (:func:`agents.visibility_voxels.ray_visibility_voxels`: visibility-weighted expected loss,
   footprint share — the switches ``visibility`` and ``footprint``), times the ray's pixel-block
   return probability (``return_model``; the camera's current belief, also for future views)
   and the pixels per ray, so a view's value is its predicted frame entropy loss in bits and
   step 0's values are the calibrated scheduler's predictions;
3. the plan maximises ``Σ_h γ^h r_h`` plus step 0's exploration bonus, each voxel credited to
   its first view in the plan only; cameras never used rank first at step 0
   (``unused_first``), by information.

With ``horizon = 1`` it chooses what :class:`~agents.calibrated.CalibratedScheduler` chooses
(up to exact ties of the score). The cost is about ``2·H`` times the calibrated act's ray walks
(every view is walked twice: count, then fill) plus the future poses.
"""

from __future__ import annotations

import time as wallclock
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.calibrated import CalibratedScheduler, CalibratedSettings
from agents.lookahead import (
    PlanSettings,
    SearchSettings,
    Views,
    beam_search,
    marginal,
    rays_at,
    step_duration,
    views_from_entries,
)
from agents.sampling import CameraRays, a_expj_sample, sample_camera_rays
from agents.visibility_voxels import ray_visibility_voxels
from envs.scheduling.model import SchedulingModel


@dataclass(frozen=True)
class CalibratedLookaheadSettings(CalibratedSettings, PlanSettings):
    """:class:`~agents.calibrated.CalibratedSettings` plus the plan's
    (:class:`~agents.lookahead.PlanSettings`; ``horizon = 1``: the calibrated scheduler);
    ``tie_break`` must be ``information``."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.validate_plan(self.tie_break)


class CalibratedLookaheadScheduler(CalibratedScheduler):
    """Calibrated predictions, planned over H steps of the known motion (module docstring).

    After each ``act``, besides the calibrated scheduler's attributes, ``last_plan`` holds the
    camera indices planned for each of the next H steps.
    """

    name = "calibrated_lookahead"
    settings_class = CalibratedLookaheadSettings
    settings: CalibratedLookaheadSettings

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        self._last_planning = 0.0
        self.last_plan: tuple[tuple[int, ...], ...] = ()

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        started = wallclock.perf_counter()
        s = self.settings
        self._learn_from_last_step(model)
        self._step += 1
        m = min(s.n_sampled_cameras, self.n_cameras)
        # The calibrated scheduler's draws, in its order (camera sample, then pixels).
        cameras = a_expj_sample(np.ones(self.n_cameras), m, self.rng)
        fraction = min(1.0, max(s.pixel_fraction, s.min_rays / self._n_pixels))
        rays = sample_camera_rays(model, cameras, fraction, s.self_occlusion, self.rng)
        step = step_duration(model, self.k_max, self._last_planning)
        views = self._views(model, cameras, rays, model.time + step * np.arange(1, s.horizon))
        information = marginal(views, 0, np.zeros(views.n_voxels, bool))
        unused = self._uses[cameras] == 0
        bonus = self.exploration_bonus(cameras, information)
        if s.unused_first:
            bonus = np.where(unused, 0.0, bonus)  # they rank first through the search's priority
        search = SearchSettings(s.horizon, s.discount, s.beam_width, self.k_max)
        plan = beam_search(views, bonus, unused if s.unused_first else None, search)
        shown = np.where(unused, np.inf, bonus) if s.unused_first else bonus
        for name, values in (
            ("last_information", information),
            ("last_bonus", shown),
            ("last_scores", information + shown),
        ):
            full = np.full(self.n_cameras, np.nan)
            full[cameras] = values
            setattr(self, name, full)
        best = np.array(plan[0], dtype=np.int64)
        chosen = cameras[best]
        self.last_plan = tuple(tuple(int(c) for c in cameras[list(p)]) for p in plan)
        self._uses[chosen] += 1
        self._remember(model, chosen, best, information, rays)
        self._last_planning = wallclock.perf_counter() - started
        return self._mask(chosen)

    def _views(
        self,
        model: SchedulingModel,
        cameras: NDArray[np.int64],
        rays: CameraRays,
        future: NDArray[np.float64],
    ) -> Views:
        """Every sampled camera's predicted loss per voxel now (``rays``) and at the scene
        times ``future`` (H − 1,), s."""
        s = self.settings
        n_cams, n_rays = rays.pixels.shape
        local = model.pixel_directions().reshape(-1, 3)[rays.pixels]  # (M, n_rays, 3)
        now = rays.occluded_from
        if now is None:  # self-occlusion off
            now = np.full(len(rays.origins), np.inf)
        origins, ends, occluded = [rays.origins], [rays.ends], [now]
        for t in future:
            occlusion = s.self_occlusion and s.future_self_occlusion
            o, d, hit = rays_at(model, cameras, local, rays.lengths, float(t), occlusion)
            origins.append(o)
            ends.append(o + d * rays.lengths[:, None])
            occluded.append(hit)
        intrinsics = model.intrinsics
        entries = ray_visibility_voxels(
            model.grid,
            np.concatenate(origins),
            np.concatenate(ends),
            np.concatenate(occluded),
            s.visibility,
            s.unknown_hazard,
            1.0 / (intrinsics.fx * intrinsics.fy) if s.footprint else None,
        )
        # Bits per entry: the ray's share × its block's return probability × pixels per ray.
        per_ray = np.full((n_cams, n_rays), self._n_pixels / n_rays)
        if s.return_model:
            blocks = self.returns.block_of_pixels(rays.pixels)
            per_ray = per_ray * self.returns.rate(cameras[:, None], blocks)
        ray = entries.ray_of_entry()
        weight = entries.gains * np.tile(per_ray.reshape(-1), s.horizon)[ray]
        return views_from_entries(
            ray, entries.ids, weight, (s.horizon, n_cams, n_rays), np.ones(n_cams)
        )
