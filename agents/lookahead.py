"""Non-myopic scheduler: beam search over the next H steps of the robot's known motion.

The paper's objective ([P] eq. 14) is a discounted sum of per-step rewards over a horizon T, but
[P] only evaluates T = 1. :class:`LookaheadScheduler` plans T = H > 1 steps ahead:

1. as the paper's planner, it draws M cameras by A-ExpJ with the orientation prior's weights and
   F·N_p pixels of each (the same draws, in the same order, from the same generator);
2. it predicts where those cameras will be at the next H acquisition times from the robot's own
   motion plan (:meth:`~envs.scheduling.model.SchedulingModel.camera_poses_at`), assuming each
   step lasts the environment's Δt (fixed time) or the last planning time plus ``k_max``
   acquisitions (compute-aware time);
3. it casts the pixel rays of every camera at every future pose through the *current* map
   (:func:`agents.ray_voxels.ray_voxel_gains`) and keeps, per (step, camera), the voxels the
   view would inform and their expected entropy loss (eq. 13), weighted as in eq. 9 (mean over
   rays of the per-ray mean over voxels). Self-occlusion (eq. 12) is exact at every step: the
   robot's body is ray-cast as posed at that step (``future_self_occlusion``; off = only the
   current step is occlusion-tested and future views are taken as unoccluded);
4. a beam search picks one set of ``k_max`` cameras per step maximising
   ``Σ_h γ^h r_h`` + the UCB1 term of the first step (eq. 14), where ``r_h`` credits each voxel
   only to the first view of it in the plan: a voxel informed by an earlier acquisition is taken
   as informed (the map is not re-simulated, so its remaining, smaller expected loss is
   dropped). This coupling is what lets it wait for a camera whose view gets better in a few
   steps (the ladder scene's cyclic leg) and take a view now that will soon be gone;
5. it acquires the first step of the best plan.

With H = 1, ``k_max`` = 1 and no UCB term the plan is the paper's greedy choice on the same
samples. With the UCB term, unused cameras still come first, but among them it takes the most
informative (the paper's planner takes the lowest index); with ``k_max`` > 1 it completes the set
greedily by marginal reward, so a voxel that two chosen cameras see counts once.
"""

from __future__ import annotations

import time as wallclock
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from agents.base import Scheduler
from agents.ray_voxels import ray_voxel_gains
from agents.sampling import a_expj_sample, sample_pixel_sets
from agents.ucb_entropy import InformationGainScheduler, InformationGainSettings
from envs.scheduling.model import SchedulingModel


@dataclass(frozen=True)
class PlanSettings:
    """What a plan over the known motion needs (mixed into the planners' settings).

    Attributes:
        horizon: H, steps planned including the current one (1 = the greedy choice).
        discount: γ in (0, 1], weight of step h's reward is γ^h.
        beam_width: B, partial plans kept per step.
        future_self_occlusion: ray-cast the robot's body at each future pose (else future views
            are assumed unoccluded by the robot).
    """

    horizon: int = 3
    discount: float = 0.9
    beam_width: int = 4
    future_self_occlusion: bool = True

    def validate_plan(self, tie_break: str) -> None:
        """Raise ValueError naming a bad plan setting (and ``tie_break`` if not
        ``information``: tied plans are ranked by their information)."""
        if tie_break != "information":
            raise ValueError(
                "the lookahead planner ranks tied plans by information: tie_break must be "
                f"'information', got {tie_break!r}"
            )
        for name in ("horizon", "beam_width"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not (isinstance(self.discount, int | float) and 0 < self.discount <= 1):
            raise ValueError(f"discount must be in (0, 1], got {self.discount!r}")
        if not isinstance(self.future_self_occlusion, bool):
            raise ValueError(
                f"future_self_occlusion must be true or false, got {self.future_self_occlusion!r}"
            )


@dataclass(frozen=True)
class LookaheadSettings(InformationGainSettings, PlanSettings):
    """Settings of a :class:`LookaheadScheduler`: the paper's planner's and
    :class:`PlanSettings`; ``tie_break`` must be ``information``."""

    tie_break: str = "information"

    def __post_init__(self) -> None:
        super().__post_init__()
        self.validate_plan(self.tie_break)
        if self.metric != "expected_entropy_loss":
            raise ValueError(
                f"the lookahead planner credits voxels once, which needs metric "
                f"'expected_entropy_loss', got {self.metric!r}"
            )


class Views(NamedTuple):
    """Every (step, camera) candidate's informed voxels, entries grouped by candidate.

    ``voxel`` (N,) compressed voxel ids in [0, n_voxels); ``weight`` (N,) eq. 9 weights, bits;
    ``camera`` (N,) sampled-camera position m of each entry; ``bounds`` (H, M + 1): the entries
    of step h's camera m are ``bounds[h, m]:bounds[h, m + 1]``; ``scale`` (M,) factor on each
    camera's reward (its realised-gain ratio, or 1).
    """

    voxel: NDArray[np.int64]
    weight: NDArray[np.float64]
    camera: NDArray[np.int64]
    bounds: NDArray[np.int64]
    scale: NDArray[np.float64]
    n_voxels: int


class SearchSettings(NamedTuple):
    """What the beam search needs: H steps, discount γ, beam width B, cameras per step k."""

    horizon: int
    discount: float
    beam_width: int
    k: int


class _Node(NamedTuple):
    """A partial plan: ranking key, discounted value (bits), covered voxels, chosen sets."""

    key: tuple[int, float]
    value: float
    covered: NDArray[np.bool_]
    plan: tuple[tuple[int, ...], ...]


class LookaheadScheduler(InformationGainScheduler):
    """Beam search over H steps of the known robot motion (see module docstring)."""

    name = "lookahead"

    def __init__(self, settings: LookaheadSettings | None = None, **overrides: Any) -> None:
        Scheduler.__init__(self)
        base = settings if settings is not None else LookaheadSettings()
        self.settings: LookaheadSettings = LookaheadSettings(**{**base.__dict__, **overrides})
        self.last_scores: NDArray[np.float64] = np.zeros(0)
        self.last_information: NDArray[np.float64] = np.zeros(0)
        self.last_bonus: NDArray[np.float64] = np.zeros(0)
        #: Camera indices planned for each of the next H steps at the last call of :meth:`act`.
        self.last_plan: tuple[tuple[int, ...], ...] = ()

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        self._last_planning = 0.0
        self.last_plan = ()

    def step_duration(self, model: SchedulingModel) -> float:
        """Predicted Δt (s) of each planned step (:func:`step_duration`)."""
        return step_duration(model, self.k_max, self._last_planning)

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        started = wallclock.perf_counter()
        s = self.settings
        self._learn_from_last_step(model)
        self._step += 1
        m = min(s.n_sampled_cameras, self.n_cameras)
        cameras = a_expj_sample(self.sampling_weights(model), m, self.rng)
        pixels = model.pixel_directions().reshape(-1, 3)
        local = pixels[
            sample_pixel_sets(len(pixels), s.pixel_fraction, len(cameras), self.rng)
        ]  # (M, n_rays, 3) optical-frame directions
        times = model.time + self.step_duration(model) * np.arange(s.horizon)
        views = self._views(model, cameras, local, times)
        uses = self._uses[cameras]
        bonus = self.ucb_bonus(uses) if s.ucb else None
        nothing = np.zeros(views.n_voxels, bool)
        first = marginal(views, 0, nothing)
        search = SearchSettings(s.horizon, s.discount, s.beam_width, self.k_max)
        plan = beam_search(views, bonus, uses == 0 if s.ucb else None, search)
        chosen = cameras[list(plan[0])]
        self.last_plan = tuple(tuple(int(c) for c in cameras[list(p)]) for p in plan)
        self.last_information = np.full(self.n_cameras, np.nan)
        self.last_information[cameras] = first
        self.last_bonus = np.full(self.n_cameras, np.nan)
        if bonus is not None:
            self.last_bonus[cameras] = np.where(uses == 0, np.inf, bonus)
        bonus_or_zero = np.nan_to_num(self.last_bonus, nan=0.0, posinf=np.inf)
        self.last_scores = self.last_information + bonus_or_zero
        self._uses[chosen] += 1
        raw = marginal(views, 0, nothing, scaled=False)
        self._pending = (chosen, float(raw[list(plan[0])].sum()), model.grid.entropy)
        self._last_planning = wallclock.perf_counter() - started
        return self._mask(chosen)

    # ------------------------------------------------------------------ prediction
    def _views(
        self,
        model: SchedulingModel,
        cameras: NDArray[np.int64],
        local: NDArray[np.float64],
        times: NDArray[np.float64],
    ) -> Views:
        """Cast every sampled camera's rays at every planned step's pose (one kernel call)."""
        s = self.settings
        n_cams, n_rays = local.shape[:2]
        lengths = np.tile((model.intrinsics.max_range / local[:, :, 2]).reshape(-1), len(times))
        origins, directions, occluded = [], [], []
        for h, t in enumerate(times):
            occlusion = s.self_occlusion and (h == 0 or s.future_self_occlusion)
            o, d, hit = rays_at(
                model, cameras, local, lengths[: n_cams * n_rays], None if h == 0 else t, occlusion
            )
            origins.append(o)
            directions.append(d)
            occluded.append(hit)
        origins_all = np.concatenate(origins)
        ends = origins_all + np.concatenate(directions) * lengths[:, None]
        rays = ray_voxel_gains(model.grid, origins_all, ends, np.concatenate(occluded))
        ray = rays.ray_of_entry()
        # [P] eq. 9: a camera's reward is the mean over its rays of the per-ray voxel mean.
        weight = rays.gains / (rays.visited[ray] * n_rays)
        scale = self._ratio[cameras] if s.realised_gain_correction else np.ones(n_cams)
        return views_from_entries(ray, rays.ids, weight, (len(times), n_cams, n_rays), scale)


def rays_at(
    model: SchedulingModel,
    cameras: NDArray[np.int64],
    local: NDArray[np.float64],
    lengths: NDArray[np.float64],
    time: float | None,
    occlusion: bool,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """World origins and unit directions (M·n, 3) of the optical-frame pixel directions
    ``local`` (M, n, 3) of ``cameras`` posed at scene time ``time`` (s; None: now), and the
    distance (m) at which the robot's body, posed alike, blocks each ray of length ``lengths``
    (M·n,) (inf where it does not, or everywhere without ``occlusion``)."""
    positions, rotations = model.camera_poses() if time is None else model.camera_poses_at(time)
    directions = np.einsum("mij,mrj->mri", rotations[cameras], local).reshape(-1, 3)
    origins = np.repeat(positions[cameras], local.shape[1], axis=0)
    if not occlusion:
        return origins, directions, np.full(len(origins), np.inf)
    if time is None:
        return origins, directions, model.robot_first_hit(origins, directions, lengths).distance
    hits = model.robot_first_hit_at(time, origins, directions, lengths)
    return origins, directions, hits.distance


def views_from_entries(
    ray: NDArray[np.int64],
    ids: NDArray[np.int64],
    weight: NDArray[np.float64],
    layout: tuple[int, int, int],
    scale: NDArray[np.float64],
) -> Views:
    """:class:`Views` of per-entry voxel ``ids`` (N,) and ``weight`` (N,) bits, entry e
    belonging to ray ``ray[e]`` (non-decreasing) of rays laid out ``layout`` = (steps, cameras,
    rays per camera): step-major, then camera, then pixel, so candidate c owns rays
    c·n_rays … (c + 1)·n_rays − 1."""
    n_steps, n_cams, n_rays = layout
    # Entries worth exactly nothing are dropped (they neither add value nor matter for
    # coverage); eq. 13 can be slightly negative.
    keep = weight != 0
    candidate = ray[keep] // n_rays
    starts = np.searchsorted(candidate, np.arange(n_steps * n_cams + 1))
    bounds = np.stack([starts[h * n_cams : (h + 1) * n_cams + 1] for h in range(n_steps)])
    unique, voxel = np.unique(ids[keep], return_inverse=True)
    return Views(voxel, weight[keep], candidate % n_cams, bounds, scale, len(unique))


def marginal(
    views: Views, step: int, covered: NDArray[np.bool_], scaled: bool = True
) -> NDArray[np.float64]:
    """(M,) reward (bits) of each camera's view at ``step`` over voxels not yet ``covered``."""
    lo, hi = views.bounds[step, 0], views.bounds[step, -1]
    fresh = ~covered[views.voxel[lo:hi]]
    reward = np.bincount(
        views.camera[lo:hi], weights=views.weight[lo:hi] * fresh, minlength=len(views.scale)
    )
    return reward * views.scale if scaled else reward


def cover(views: Views, step: int, camera: int, covered: NDArray[np.bool_]) -> None:
    lo, hi = views.bounds[step, camera], views.bounds[step, camera + 1]
    covered[views.voxel[lo:hi]] = True


def beam_search(
    views: Views,
    bonus: NDArray[np.float64] | None,
    unvisited: NDArray[np.bool_] | None,
    s: SearchSettings,
) -> tuple[tuple[int, ...], ...]:
    """Best plan (one tuple of sampled-camera positions per step) by beam search: ``bonus``
    (M,) is added to the first step's rewards, ``unvisited`` (M,) cameras rank first there."""
    n_cams = len(views.scale)
    k = min(s.k, n_cams)
    # eq. 14's bonus is infinite for unused cameras: plans starting with more of them rank
    # first, whatever their value.
    never = np.zeros(n_cams, np.int64) if unvisited is None else unvisited.astype(np.int64)
    none = np.zeros(n_cams, np.int64)
    beam = [_Node((0, 0.0), 0.0, np.zeros(views.n_voxels, bool), ())]
    for step in range(s.horizon):
        children: dict[tuple[tuple[int, ...], ...], _Node] = {}
        extra = bonus if step == 0 else None
        priority = never if step == 0 else none
        for node in beam:
            for chosen, gain, covered in _expand(views, step, node.covered, k, extra, priority, s):
                value = node.value + s.discount**step * gain
                fresh = int(priority[list(chosen)].sum()) if step == 0 else node.key[0]
                plan = (*node.plan, chosen)
                children[plan] = _Node((fresh, value), value, covered, plan)
        ranked = sorted(children.values(), key=lambda n: (-n.key[0], -n.key[1], n.plan))
        beam = ranked[: s.beam_width]
    return beam[0].plan


def _expand(
    views: Views,
    step: int,
    covered: NDArray[np.bool_],
    k: int,
    bonus: NDArray[np.float64] | None,
    priority: NDArray[np.int64],
    s: SearchSettings,
) -> list[tuple[tuple[int, ...], float, NDArray[np.bool_]]]:
    """Children of a node at ``step``: with k = 1 every camera; else each of the B best
    first cameras, completed greedily to ``k`` cameras by marginal reward. Cameras rank by
    ``priority``, then reward (+ ``bonus``), then index."""
    index = np.arange(len(priority))
    gains = marginal(views, step, covered)
    if bonus is not None:
        gains = gains + bonus
    order = np.lexsort((index, -gains, -priority))
    firsts = order if k == 1 else order[: s.beam_width]
    children = []
    for first in firsts:
        chosen, total, cov = [int(first)], float(gains[first]), covered.copy()
        cover(views, step, int(first), cov)
        while len(chosen) < k:
            more = marginal(views, step, cov)
            if bonus is not None:
                more = more + bonus
            more[chosen] = -np.inf
            rank = np.where(np.isin(index, chosen), -1, priority)
            best = int(np.lexsort((index, -more, -rank))[0])
            chosen.append(best)
            total += float(more[best])
            cover(views, step, best, cov)
        children.append((tuple(sorted(chosen)), total, cov))
    return children


def step_duration(model: SchedulingModel, k_max: int, last_planning: float) -> float:
    """Predicted Δt (s) of each planned step: the env's fixed step, or, in compute-aware
    time, the configured planning time (``last_planning`` where it is ``"measured"``) plus
    ``k_max`` acquisitions."""
    config = model.config
    if config["time_mode"] == "fixed":
        return float(config["step_time"])
    planning = config["planning_time"]
    t_plan = last_planning if planning == "measured" else float(planning)
    return t_plan + k_max * float(config["acquisition_time"])
