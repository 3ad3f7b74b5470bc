"""Greedy oracle: the camera whose frame *actually* removes the most map entropy this step.

Each step :class:`GreedyOracle` renders every camera's depth frame from the true scene (the
environment's :meth:`~envs.scheduling.model.SchedulingModel.acquire`), inserts each into a copy
of the current map and keeps the camera with the largest realised entropy loss; with
``k_max > 1`` it repeats on the copy updated by the cameras already chosen (greedy sequential
picks) and stops early when no camera still lowers the entropy (taking none beats a frame that
adds entropy).

**An upper reference, not a scheduler a robot can run:** it needs the frames of all K cameras
(acquiring them is the very cost scheduling saves) and the true geometry behind them. It
measures the headroom of a scene: how much of the best achievable per-step entropy loss a real
scheduler reaches.

Exactness and noise: with the environment's ``noise`` off the frames it evaluates are the frames
the environment then acquires, so its realised loss equals the step's reward and, with
``k_max = 1``, no other choice on the same step from the same map does better (tested). With
noise on, the environment draws each frame's noise from its own generator, which a scheduler
cannot see; the oracle then draws its frames' noise from a generator seeded with the episode
seed (deterministic), so its pick is the best under *its* noise draw, and the environment's
frame of that camera differs by the noise. With ``k_max > 1`` the greedy set is not guaranteed
optimal among sets, and the environment inserts the chosen frames in camera order, not pick
order (equal up to clamping).

Cost: K renders, K insertions and box restores per step, plus one full copy of the map (about
30 ms at δ = 5 cm on a 15 m map).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.base import Scheduler
from envs.camera import DepthFrame
from envs.occupancy import OccupancyMap
from envs.scheduling.model import SchedulingModel
from envs.voxel_kernels import BLOCK_SHIFT

NOISE_STREAM = 0x0AC1E  # keeps the oracle's noise draws apart from other seeded streams


class ScratchMap:
    """A copy of a map into which trial frames are inserted and then undone.

    Undoing restores from the source only the voxels a frame can touch: the box spanned by its
    optical centre and endpoints (every ray is a segment between them), plus one voxel. It
    writes the copy's arrays directly, which is why it lives with the oracle and nowhere else.
    """

    def __init__(self, source: OccupancyMap) -> None:
        self.map = copy.deepcopy(source)

    def sync(self, source: OccupancyMap) -> None:
        """Make the copy equal to ``source`` (same grid) again."""
        m = self.map
        np.copyto(m._log_odds, source._log_odds)
        np.copyto(m._marks, source._marks)
        np.copyto(m._blocks, source._blocks)
        m._entropy, m._surface = source._entropy, source._surface

    def trial(self, frame: DepthFrame, source: OccupancyMap) -> float:
        """Entropy loss (bits) of inserting ``frame`` into the copy; the copy is restored."""
        m = self.map
        loss = -m.insert_depth_frame(frame).entropy_change
        points = np.vstack([frame.points_world.reshape(-1, 3), frame.origin])
        low = np.floor((points.min(axis=0) - m.grid_origin) / m.resolution).astype(int) - 1
        high = np.floor((points.max(axis=0) - m.grid_origin) / m.resolution).astype(int) + 2
        shape = np.array(m.shape)
        low, high = np.clip(low, 0, shape), np.clip(high, 0, shape)
        box = tuple(slice(a, b) for a, b in zip(low, high, strict=True))
        for name in ("_log_odds", "_marks"):
            getattr(m, name).reshape(m.shape)[box] = getattr(source, name).reshape(m.shape)[box]
        block_shape = tuple(int(b) for b in m._block_shape)
        blocks = tuple(
            slice(a >> BLOCK_SHIFT, -(-b >> BLOCK_SHIFT)) for a, b in zip(low, high, strict=True)
        )
        m._blocks.reshape(block_shape)[blocks] = source._blocks.reshape(block_shape)[blocks]
        m._entropy, m._surface = source._entropy, source._surface
        return loss


class GreedyOracle(Scheduler):
    """Greedy upper reference on realised entropy loss (see module docstring)."""

    name = "greedy_oracle"

    def __init__(self) -> None:
        super().__init__()
        self._scratch: ScratchMap | None = None
        self._picked: ScratchMap | None = None
        self.last_losses: NDArray[np.float64] = np.zeros(0)
        self.last_total = 0.0

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        self.rng = np.random.default_rng([NOISE_STREAM, 0 if seed is None else seed])
        self._scratch = ScratchMap(model.grid)

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        """(K,) mask of the greedy picks; ``last_losses`` (K,) holds the first pick's realised
        loss of every camera (bits) and ``last_total`` the chosen set's."""
        if self._scratch is None or self._scratch.map.shape != model.grid.shape:
            self._scratch = ScratchMap(model.grid)
        scratch, base = self._scratch, model.grid
        scratch.sync(base)
        frames = [model.acquire(k, self.rng) for k in range(self.n_cameras)]
        chosen: list[int] = []
        self.last_total = 0.0
        for pick in range(self.k_max):
            losses = np.full(self.n_cameras, -np.inf)
            for k in range(self.n_cameras):
                if k not in chosen:
                    losses[k] = scratch.trial(frames[k], base)
            if pick == 0:
                self.last_losses = losses
            best = int(np.argmax(losses))  # ties: the lowest camera index
            if not losses[best] > 0.0:
                break
            chosen.append(best)
            self.last_total += float(losses[best])
            if pick + 1 < self.k_max:
                # The next picks are trials on the map with this frame in; restores copy
                # from a second scratch map that holds it too.
                if self._picked is None or self._picked.map.shape != base.shape:
                    self._picked = ScratchMap(model.grid)
                if base is model.grid:
                    self._picked.sync(model.grid)
                self._picked.map.insert_depth_frame(frames[best])
                scratch.map.insert_depth_frame(frames[best])
                base = self._picked.map
        return self._mask(sorted(chosen))
