"""The paper's scheduler ([P] Alg. 2) and the information-gain schedulers built like it.

Each step :class:`InformationGainScheduler`

1. weights the K cameras by an orientation prior (GMM directions in the base frame, eq. 15–17)
   and draws M of them without replacement by A-ExpJ reservoir sampling;
2. draws F·N_p of each sampled camera's pixels uniformly without replacement and casts their
   rays through the current map (and, with self-occlusion on, once against the robot, eq. 12);
3. scores each sampled camera with an information metric (:mod:`agents.info_gain`);
4. optionally adds the UCB1 term ``√(2 ln t / n_k)`` (eq. 14; cameras never used first) and,
   optionally, scales predictions by each camera's realised entropy loss so far;
5. acquires the ``k_max`` best.

:class:`UCBEntropyScheduler` is the paper's configuration (expected entropy loss, UCB, self-
occlusion, M = 20, F = 1 %).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.base import Scheduler
from agents.info_gain import METRICS, camera_scores, rays_information
from agents.sampling import (
    PRIOR_NAMES,
    OrientationPrior,
    a_expj_sample,
    sample_camera_rays,
)
from envs.scheduling.model import SchedulingModel

REALISED_GAIN_MEMORY = 0.7  # weight of past steps in the running realised/predicted ratio
TIE_BREAKS = ("index", "information")


@dataclass(frozen=True)
class InformationGainSettings:
    """Settings of an :class:`InformationGainScheduler`.

    Attributes:
        metric: one of :data:`agents.info_gain.METRICS`.
        n_sampled_cameras: M, cameras scored per step (capped at K).
        pixel_fraction: F in (0, 1], share of each camera's pixels cast per step.
        prior: orientation prior name (``uniform``, ``ground``, ``bottom_front``) or None to
            sample cameras with equal weights.
        ucb: add the UCB1 exploration term.
        ucb_scale: c > 0 in ``c·√(2 ln t / n_k)``; 1 is [P] eq. 14. The information score is
            bounded by 1 bit per voxel, so c < 1 lets it outweigh the visit counts sooner.
        tie_break: order among equal scores, which with UCB are all the unused cameras (an
            infinite bonus): ``index`` (lowest camera first; [P] leaves it open) or
            ``information`` (most predicted information first).
        self_occlusion: zero the information of voxels the robot hides.
        realised_gain_correction: scale each camera's prediction by the running ratio of its
            realised to predicted entropy loss (inhibits cameras that never deliver).
    """

    metric: str = "expected_entropy_loss"
    n_sampled_cameras: int = 20
    pixel_fraction: float = 0.01
    prior: str | None = "uniform"
    ucb: bool = True
    ucb_scale: float = 1.0
    tie_break: str = "index"
    self_occlusion: bool = True
    realised_gain_correction: bool = False

    def __post_init__(self) -> None:
        if self.metric not in METRICS:
            raise ValueError(f"metric must be one of {METRICS}, got {self.metric!r}")
        m = self.n_sampled_cameras
        if not (isinstance(m, int) and not isinstance(m, bool) and m >= 1):
            raise ValueError(f"n_sampled_cameras must be an integer >= 1, got {m!r}")
        if isinstance(self.pixel_fraction, bool) or not 0 < self.pixel_fraction <= 1:
            raise ValueError(f"pixel_fraction must be in (0, 1], got {self.pixel_fraction}")
        if self.prior is not None and self.prior not in PRIOR_NAMES:
            raise ValueError(f"prior must be None or one of {PRIOR_NAMES}, got {self.prior!r}")
        c = self.ucb_scale
        if isinstance(c, bool) or not (isinstance(c, int | float) and 0 < c < math.inf):
            raise ValueError(f"ucb_scale must be a finite number > 0, got {c!r}")
        if self.tie_break not in TIE_BREAKS:
            raise ValueError(f"tie_break must be one of {TIE_BREAKS}, got {self.tie_break!r}")


class InformationGainScheduler(Scheduler):
    """Sampling-based information-gain scheduler (see module docstring).

    After each ``act``: ``last_scores`` (K,) holds each sampled camera's score,
    ``last_information`` (K,) the same without the UCB term, and ``last_bonus`` (K,) its UCB1
    term (inf while unused); all NaN for cameras not sampled, ``last_bonus`` NaN throughout
    without the UCB term.
    """

    name = "information_gain"

    def __init__(self, settings: InformationGainSettings | None = None, **overrides: Any) -> None:
        super().__init__()
        base = settings if settings is not None else self.default_settings()
        self.settings = InformationGainSettings(**{**base.__dict__, **overrides})
        self.last_scores: NDArray[np.float64] = np.zeros(0)
        self.last_information: NDArray[np.float64] = np.zeros(0)
        self.last_bonus: NDArray[np.float64] = np.zeros(0)

    @classmethod
    def default_settings(cls) -> InformationGainSettings:
        return InformationGainSettings()

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        prior = self.settings.prior
        self._directions = (
            OrientationPrior.named(prior).sample_directions(self.rng) if prior else None
        )
        self._uses = np.zeros(self.n_cameras, dtype=np.int64)
        self._step = 0
        self._ratio = np.ones(self.n_cameras)
        self._pending: tuple[NDArray[np.int64], float, float] | None = None
        self._realised_scale: float | None = None

    def sampling_weights(self, model: SchedulingModel) -> NDArray[np.float64]:
        """(K,) camera sampling weights from the orientation prior (equal without one)."""
        if self._directions is None:
            return np.ones(self.n_cameras)
        _, rotations = model.camera_poses()
        _, base_rotation = model.base_pose()
        axes = rotations[:, :, 2] @ base_rotation  # optical axes in the base frame
        return OrientationPrior.camera_weights(self._directions, axes)

    def information(self, model: SchedulingModel, cameras: NDArray[np.int64]) -> NDArray:
        """Information score of each of ``cameras`` in the current map (no UCB)."""
        s = self.settings
        rays = sample_camera_rays(model, cameras, s.pixel_fraction, s.self_occlusion, self.rng)
        sums, counts = rays_information(
            model.grid, rays.origins, rays.ends, s.metric, rays.occluded_from
        )
        return camera_scores(sums, counts, rays.per_camera, s.metric)

    def ucb_bonus(self, uses: NDArray[np.int64]) -> NDArray[np.float64]:
        """UCB1 term ``c·√(2 ln t / n)`` at this step t for cameras used ``uses`` times (n = 0
        is taken as 1; callers give unused cameras priority themselves)."""
        scale = self.settings.ucb_scale
        return scale * np.sqrt(2.0 * np.log(self._step) / np.maximum(uses, 1))

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        s = self.settings
        self._learn_from_last_step(model)
        self._step += 1
        m = min(s.n_sampled_cameras, self.n_cameras)
        cameras = a_expj_sample(self.sampling_weights(model), m, self.rng)
        predicted = self.information(model, cameras)
        information = predicted * self._ratio[cameras] if s.realised_gain_correction else predicted
        score = information
        self.last_bonus = np.full(self.n_cameras, np.nan)
        if s.ucb:
            uses = self._uses[cameras]
            self.last_bonus[cameras] = np.where(uses == 0, np.inf, self.ucb_bonus(uses))
            score = score + self.last_bonus[cameras]
        self.last_scores = np.full(self.n_cameras, np.nan)
        self.last_scores[cameras] = score
        self.last_information = np.full(self.n_cameras, np.nan)
        self.last_information[cameras] = information
        # Best first; ties to the lower camera index, or first to the more informative.
        keys = (cameras, -score) if s.tie_break == "index" else (cameras, -information, -score)
        order = np.lexsort(keys)
        chosen = cameras[order[: self.k_max]]
        self._uses[chosen] += 1
        self._pending = (chosen, float(predicted[order[: self.k_max]].sum()), model.grid.entropy)
        return self._mask(chosen)

    def _learn_from_last_step(self, model: SchedulingModel) -> None:
        """Update the realised/predicted ratio of the cameras chosen last step."""
        if self._pending is None or not self.settings.realised_gain_correction:
            return
        chosen, predicted, entropy_before = self._pending
        realised = max(entropy_before - model.grid.entropy, 0.0)
        # Predictions are per-voxel means and realised losses are totals, so each camera's
        # realised loss is judged against the running mean realised loss: a camera that
        # delivers nothing decays towards 0, an average one stays near 1.
        previous = realised if self._realised_scale is None else self._realised_scale
        self._realised_scale = (
            REALISED_GAIN_MEMORY * previous + (1 - REALISED_GAIN_MEMORY) * realised
        )
        target = realised / max(self._realised_scale, 1e-9) if predicted > 0 else 1.0
        self._ratio[chosen] = (
            REALISED_GAIN_MEMORY * self._ratio[chosen] + (1 - REALISED_GAIN_MEMORY) * target
        )


class UCBEntropyScheduler(InformationGainScheduler):
    """The paper's planner: expected entropy loss + UCB1 + self-occlusion, M = 20, F = 1 %."""

    name = "ours"
