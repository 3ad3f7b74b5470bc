"""A calibrated information scheduler: [P]'s sampling planner with each measured failure fixed.

``agents/SCHEDULING_RESULTS.md`` §1 found three reasons why [P]'s planner (``ours``) ties with
round-robin; each has a switch here, so that it can be ablated:

1. ``visibility``: the predicted information of a ray is its *visibility-weighted expected
   entropy loss* in bits (:mod:`agents.visibility_gain`): a voxel behind likely-occupied voxels
   is unlikely to be reached, and a ray through known-free space to the range limit returns
   nothing. Off: the sum of [P] eq. 13 up to the first voxel believed occupied.
2. ``return_model``: each ray's loss is multiplied by the probability that its pixel block
   returns a point at all, learned from that camera's own past frames
   (:mod:`agents.return_model`), so a camera facing open sky predicts ~0 after one empty frame
   instead of keeping the largest predicted information forever.
3. ``tie_break`` / ``unused_first`` / ``exploration``: unused cameras may go first
   (``unused_first``), ordered by predicted information (``tie_break="information"``) instead
   of by index; afterwards exploration is a bonus on the information's own scale —
   ``exploration_scale · spread · √(2 ln t / n_k)`` with ``spread`` the max − min of this
   step's predicted gains — instead of UCB1's unitless counts, which outweighed the
   information differences in 90–99 % of [P]'s choices.

Predictions are per camera in bits of map entropy (mean ray loss × pixels per image), the same
unit as the realised entropy reduction of the step, so predicted and realised gains can be
compared directly: after each step, ``calibration`` holds (predicted, realised) of the last
acquisition (:mod:`experiments.calibration` reports their rank correlation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.base import Scheduler
from agents.ray_fingerprints import ray_fingerprints
from agents.return_model import ReturnModel, ReturnModelSettings, observe_returns
from agents.sampling import a_expj_sample, sample_camera_rays
from agents.visibility_gain import ray_gains
from envs.scheduling.model import SchedulingModel

TIE_BREAKS = ("index", "information")
EXPLORATIONS = ("none", "spread", "thompson")
RATIO_FLOOR = 0.05  # realised/predicted ratios below this count as this (log of 0)
RATIO_PRIOR_STRENGTH = 1.0  # pseudo-acquisitions of the prior log-ratio 0 (predictions calibrated)


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class CalibratedSettings:
    """Settings of a :class:`CalibratedScheduler` (see the module docstring for the switches).

    Attributes:
        n_sampled_cameras: M, cameras scored per step (capped at K; all by default).
        pixel_fraction: F in (0, 1], share of each sampled camera's pixels cast per step.
        min_rays: at least this many rays per camera (or every pixel), >= 1: at low image
            resolutions F alone leaves too few rays to rank the cameras (at image scale 0.25,
            F = 1 % is 24 rays). At full resolution F = 1 % is 383 rays, so the default
            changes nothing there.
        self_occlusion: the robot's body ends the rays it blocks.
        visibility: visibility-weighted expected loss (else [P] eq. 13 summed to the first
            voxel believed occupied).
        footprint: weight each voxel by the share of it one pixel's ray stands for, so that a
            camera's prediction is its frame's entropy loss (bits); else every ray counts each
            voxel fully, as if rays never shared voxels.
        unknown_hazard: per-voxel stopping probability of an unknown voxel, in (0, 1].
        return_model: multiply by the learned per-block return probability.
        return_blocks: (columns, rows) of pixel blocks of the return model.
        return_memory: the return model's per-frame forgetting factor in (0, 1].
        return_frame_weight: pseudo-observations one frame is worth per block, > 0.
        probe_near: m; probe voxels nearer than this to the camera are ignored (every ray of a
            camera crosses them), >= 0.
        unused_first: cameras never acquired go before the others.
        tie_break: order among equal scores: ``information`` (most predicted first) or
            ``index``.
        exploration: ``spread`` (bonus on the information's scale), ``thompson`` (the
            prediction times a draw of the camera's realised/predicted ratio) or ``none``.
        exploration_scale: c >= 0: the spread bonus's factor, or the standard deviation of one
            acquisition's log ratio for ``thompson``.
    """

    n_sampled_cameras: int = 20
    pixel_fraction: float = 0.01
    min_rays: int = 120
    self_occlusion: bool = True
    visibility: bool = True
    footprint: bool = True
    unknown_hazard: float = 0.05
    return_model: bool = True
    return_blocks: tuple[int, int] = (4, 4)
    return_memory: float = 0.8
    return_frame_weight: float = 16.0
    probe_near: float = 0.3
    unused_first: bool = True
    tie_break: str = "information"
    exploration: str = "spread"
    exploration_scale: float = 0.1

    def __post_init__(self) -> None:
        m = self.n_sampled_cameras
        if not (isinstance(m, int) and not isinstance(m, bool) and m >= 1):
            raise ValueError(f"n_sampled_cameras must be an integer >= 1, got {m!r}")
        f = self.pixel_fraction
        if not (_number(f) and 0 < f <= 1):
            raise ValueError(f"pixel_fraction must be in (0, 1], got {f!r}")
        r = self.min_rays
        if not (isinstance(r, int) and not isinstance(r, bool) and r >= 1):
            raise ValueError(f"min_rays must be an integer >= 1, got {r!r}")
        for name in ("self_occlusion", "visibility", "footprint", "return_model", "unused_first"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false, got {getattr(self, name)!r}")
        h = self.unknown_hazard
        if not (_number(h) and 0 < h <= 1):
            raise ValueError(f"unknown_hazard must be in (0, 1], got {h!r}")
        if not (_number(self.probe_near) and self.probe_near >= 0):
            raise ValueError(f"probe_near must be a number of metres >= 0, got {self.probe_near!r}")
        if self.tie_break not in TIE_BREAKS:
            raise ValueError(f"tie_break must be one of {TIE_BREAKS}, got {self.tie_break!r}")
        if self.exploration not in EXPLORATIONS:
            raise ValueError(f"exploration must be one of {EXPLORATIONS}, got {self.exploration!r}")
        c = self.exploration_scale
        if not (_number(c) and c >= 0):
            raise ValueError(f"exploration_scale must be a finite number >= 0, got {c!r}")
        blocks = self.return_blocks
        if isinstance(blocks, list):  # from a JSON file
            object.__setattr__(self, "return_blocks", tuple(blocks))
        self.return_settings()  # validates the return model's settings

    @classmethod
    def from_overrides(cls, overrides: dict[str, Any]) -> CalibratedSettings:
        """Settings from keyword overrides; an unknown key is an error naming the valid ones."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise ValueError(
                f"calibrated: unknown setting {unknown[0]!r}; valid settings: {sorted(known)}"
            )
        return cls(**overrides)

    def return_settings(self) -> ReturnModelSettings:
        return ReturnModelSettings(
            blocks=self.return_blocks,
            frame_weight=self.return_frame_weight,
            memory=self.return_memory,
        )


@dataclass(frozen=True)
class _Pending:
    """What the last step acquired, to learn from once its frames are in the map."""

    cameras: NDArray[np.int64]
    predicted: float  # bits, sum over the acquired cameras
    entropy_before: float
    starts: NDArray[np.float64]  # (P, 3) probe rays of the acquired cameras
    ends: NDArray[np.float64]
    camera_of_probe: NDArray[np.int64]  # (P,)
    block_of_probe: NDArray[np.int64]  # (P,)
    fingerprints: NDArray[np.float64]  # (P,) before the insertion


class CalibratedScheduler(Scheduler):
    """Visibility-weighted, return-model-corrected information scheduler (module docstring).

    After each ``act``: ``last_information`` (K,) is each sampled camera's predicted gain in
    bits (NaN if not sampled), ``last_bonus`` (K,) its exploration bonus (inf for unused
    cameras with ``unused_first``), ``last_scores`` (K,) their sum. ``calibration`` lists one
    (predicted, realised) pair in bits per past step whose outcome is known.
    """

    name = "calibrated"
    settings_class: type[CalibratedSettings] = CalibratedSettings

    def __init__(self, settings: CalibratedSettings | None = None, **overrides: Any) -> None:
        super().__init__()
        base = {} if settings is None else dict(settings.__dict__)
        self.settings = self.settings_class.from_overrides({**base, **overrides})
        self.last_information: NDArray[np.float64] = np.zeros(0)
        self.last_bonus: NDArray[np.float64] = np.zeros(0)
        self.last_scores: NDArray[np.float64] = np.zeros(0)
        self.calibration: list[tuple[float, float]] = []

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        intrinsics = model.intrinsics
        self._n_pixels = intrinsics.width * intrinsics.height
        self.returns = ReturnModel(
            self.n_cameras, (intrinsics.height, intrinsics.width), self.settings.return_settings()
        )
        self._uses = np.zeros(self.n_cameras, dtype=np.int64)
        self._log_ratio_sum = np.zeros(self.n_cameras)
        self._ratio_count = np.zeros(self.n_cameras)
        self._step = 0
        self._pending: _Pending | None = None
        self.calibration = []

    def information(
        self, model: SchedulingModel, cameras: NDArray[np.int64]
    ) -> tuple[NDArray[np.float64], Any]:
        """Predicted gain (bits) of each of ``cameras`` now, and the rays it was computed on."""
        s = self.settings
        fraction = min(1.0, max(s.pixel_fraction, s.min_rays / self._n_pixels))
        rays = sample_camera_rays(model, cameras, fraction, s.self_occlusion, self.rng)
        intrinsics = model.intrinsics
        gains, _ = ray_gains(
            model.grid,
            rays.origins,
            rays.ends,
            rays.occluded_from,
            s.visibility,
            s.unknown_hazard,
            1.0 / (intrinsics.fx * intrinsics.fy) if s.footprint else None,
        )
        gains = gains.reshape(len(cameras), -1)
        if s.return_model:
            blocks = self.returns.block_of_pixels(rays.pixels)
            gains = gains * self.returns.rate(cameras[:, None], blocks)
        return gains.mean(axis=1) * self._n_pixels, rays

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        s = self.settings
        self._learn_from_last_step(model)
        self._step += 1
        m = min(s.n_sampled_cameras, self.n_cameras)
        cameras = a_expj_sample(np.ones(self.n_cameras), m, self.rng)
        information, rays = self.information(model, cameras)
        uses = self._uses[cameras]
        bonus = self.exploration_bonus(cameras, information)
        if s.unused_first:
            bonus = np.where(uses == 0, np.inf, bonus)
        score = information + bonus
        for name, values in (
            ("last_information", information),
            ("last_bonus", bonus),
            ("last_scores", score),
        ):
            full = np.full(self.n_cameras, np.nan)
            full[cameras] = values
            setattr(self, name, full)
        keys = (cameras, -score) if s.tie_break == "index" else (cameras, -information, -score)
        best = np.lexsort(keys)[: self.k_max]
        chosen = cameras[best]
        self._uses[chosen] += 1
        self._remember(model, chosen, best, information, rays)
        return self._mask(chosen)

    def exploration_bonus(
        self, cameras: NDArray[np.int64], information: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """(M,) exploration bonus (bits) of the sampled ``cameras`` with predicted gains
        ``information`` (M,), before ``unused_first``; Thompson sampling draws from ``rng``."""
        s, m = self.settings, len(cameras)
        uses = self._uses[cameras]
        bonus = np.zeros(m)
        if s.exploration == "spread" and m > 1:
            spread = float(information.max() - information.min())
            counts = np.maximum(uses, 1)
            bonus = s.exploration_scale * spread * np.sqrt(2 * math.log(self._step) / counts)
        elif s.exploration == "thompson":
            # A draw of each camera's realised/predicted ratio: log-normal around its mean log
            # ratio so far (prior 0), narrower with every acquisition.
            count = self._ratio_count[cameras] + RATIO_PRIOR_STRENGTH
            mean = self._log_ratio_sum[cameras] / count
            draw = np.exp(mean + s.exploration_scale * self.rng.standard_normal(m) / np.sqrt(count))
            bonus = information * (draw - 1.0)
        return bonus

    def _remember(
        self,
        model: SchedulingModel,
        chosen: NDArray[np.int64],
        best: NDArray[np.int64],
        information: NDArray[np.float64],
        rays: Any,
    ) -> None:
        """Keep the acquired cameras' rays and their map fingerprints before the insertion."""
        n = rays.per_camera
        probe = (best[:, None] * n + np.arange(n)).reshape(-1)
        starts, ends = rays.origins[probe], rays.ends[probe]
        fingerprints = None
        if self.settings.return_model:
            fingerprints, _ = ray_fingerprints(model.grid, starts, ends, self.settings.probe_near)
        self._pending = _Pending(
            cameras=chosen,
            predicted=float(information[best].sum()),
            entropy_before=model.grid.entropy,
            starts=starts,
            ends=ends,
            camera_of_probe=np.repeat(chosen, n),
            block_of_probe=self.returns.block_of_pixels(rays.pixels[best].reshape(-1)),
            fingerprints=fingerprints,
        )

    def _learn_from_last_step(self, model: SchedulingModel) -> None:
        """Record the last step's realised gain and update the acquired cameras' return model."""
        pending, self._pending = self._pending, None
        if pending is None:
            return
        realised = pending.entropy_before - model.grid.entropy
        self.calibration.append((pending.predicted, realised))
        if pending.predicted > 0:
            # Several cameras in one step share the step's ratio (the map cannot split it).
            log_ratio = math.log(max(realised, RATIO_FLOOR * pending.predicted) / pending.predicted)
            self._log_ratio_sum[pending.cameras] += log_ratio
            self._ratio_count[pending.cameras] += 1
        if pending.fingerprints is None:
            return
        after, surface = ray_fingerprints(
            model.grid, pending.starts, pending.ends, self.settings.probe_near
        )
        returned = observe_returns(pending.fingerprints, after, surface)
        for camera in pending.cameras:
            mine = pending.camera_of_probe == camera
            self.returns.update(int(camera), pending.block_of_probe[mine], returned[mine])
