"""Observation of the scheduling environment: posture, camera poses and map summaries.

A flat ``Dict`` with fixed shapes (K cameras, J joints, all float32):

- ``posture`` (3 + 4 + J,): base position relative to the start (m), base quaternion (x, y, z, w),
  joint angles (rad);
- ``camera_poses`` (K, 9): each camera's optical centre (m), optical axis and image x axis, all in
  the base frame;
- ``camera_summaries`` (K, 4): along a fixed sparse grid of each camera's pixel rays, cut where
  the robot blocks them, at the first voxel believed occupied, or at the range limit: (1) mean
  voxel entropy (bits) and (2) unknown-voxel fraction, each weighted by the share of the ray the
  robot leaves free; (3) activations so far / T; (4) steps since last activation / T (1 if never);
- ``entropy_grid`` (cx, cy, cz): mean entropy (bits) of blocks of a world-axis box around the base,
  sampled at every second voxel along each axis;
- ``progress`` (1,): step index / T.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from envs.map_queries import block_mean_entropy, ray_entropy_summary
from envs.scheduling.model import SchedulingModel

POSITION_BOUND = 10.0  # m; camera offsets from the base and base displacements stay within it
ANGLE_BOUND = 2 * np.pi  # rad
ENTROPY_GRID_STRIDE = 2  # voxels; every second voxel per axis is enough for a block mean


def _box(high: NDArray[np.float64]) -> spaces.Box:
    """Symmetric float32 box ``[-high, high]``."""
    high32 = high.astype(np.float32)
    return spaces.Box(-high32, high32, dtype=np.float32)


class ObservationBuilder:
    """Builds observations of one :class:`SchedulingModel` (see module docstring)."""

    def __init__(self, model: SchedulingModel) -> None:
        self.model = model
        config = model.config
        self.episode_length: int = config["episode_length"]
        k, j = model.n_cameras, len(model.robot.joint_names)
        cells = config["entropy_grid_cells"]
        bound = max(POSITION_BOUND, config["map_size"])
        self.space = spaces.Dict(
            {
                "posture": _box(
                    np.concatenate([np.full(3, bound), np.ones(4), np.full(j, ANGLE_BOUND)])
                ),
                "camera_poses": _box(
                    np.tile(np.r_[np.full(3, POSITION_BOUND), np.ones(6)], (k, 1))
                ),
                "camera_summaries": spaces.Box(0.0, 1.0, (k, 4), dtype=np.float32),
                "entropy_grid": spaces.Box(0.0, 1.0, cells, dtype=np.float32),
                "progress": spaces.Box(0.0, 1.0, (1,), dtype=np.float32),
            }
        )
        columns, rows = config["summary_rays"]
        intrinsics = model.intrinsics
        u = np.linspace(0, intrinsics.width - 1, columns + 2)[1:-1].round().astype(int)
        v = np.linspace(0, intrinsics.height - 1, rows + 2)[1:-1].round().astype(int)
        directions = model.pixel_directions()[np.ix_(v, u)].reshape(-1, 3)
        # Ray length reaching the range limit in axial depth for each sparse pixel.
        self._summary_directions = directions
        self._summary_lengths = intrinsics.max_range / directions[:, 2]

    def camera_summaries(
        self,
        positions: NDArray[np.float64],
        rotations: NDArray[np.float64],
        activations: NDArray[np.int64],
        last_used: NDArray[np.int64],
    ) -> NDArray[np.float32]:
        """(K, 4) summaries (see module docstring) for cameras at world poses (K, 3), (K, 3, 3)."""
        model = self.model
        k, n = len(positions), len(self._summary_directions)
        directions = np.einsum("kij,nj->kni", rotations, self._summary_directions).reshape(-1, 3)
        origins = np.repeat(positions, n, axis=0)
        lengths = np.tile(self._summary_lengths, k)
        blocked = model.robot_first_hit(origins, directions, lengths).distance
        free_share = np.minimum(blocked, lengths) / lengths
        ends = origins + directions * (free_share * lengths)[:, None]
        entropy, unknown, _ = ray_entropy_summary(model.grid, origins, ends)
        steps_since = np.where(last_used >= 0, model.step_index - last_used, self.episode_length)
        return np.column_stack(
            [
                (entropy * free_share).reshape(k, n).mean(axis=1),
                (unknown * free_share).reshape(k, n).mean(axis=1),
                activations / self.episode_length,
                np.minimum(steps_since / self.episode_length, 1.0),
            ]
        ).astype(np.float32)

    def observe(
        self, activations: NDArray[np.int64], last_used: NDArray[np.int64]
    ) -> dict[str, Any]:
        model = self.model
        config = model.config
        base_position, base_rotation = model.base_pose()
        positions, rotations = model.camera_poses()
        local_positions = (positions - base_position) @ base_rotation
        local_axes = np.einsum("ji,kjc->kci", base_rotation, rotations[:, :, [2, 0]])
        posture = np.concatenate(
            [
                base_position - model.start_base_position,
                model.robot.base_orientation,
                np.clip(model.robot.joint_angles, -ANGLE_BOUND, ANGLE_BOUND),
            ]
        )
        grid = block_mean_entropy(
            model.grid,
            base_position,
            config["entropy_grid_cells"],
            config["entropy_grid_extent"],
            stride=ENTROPY_GRID_STRIDE,
        )
        return {
            "posture": posture.astype(np.float32),
            "camera_poses": np.column_stack(
                [
                    np.clip(local_positions, -POSITION_BOUND, POSITION_BOUND),
                    local_axes.reshape(-1, 6),
                ]
            ).astype(np.float32),
            "camera_summaries": self.camera_summaries(positions, rotations, activations, last_used),
            "entropy_grid": np.clip(grid, 0.0, 1.0).astype(np.float32),
            "progress": np.array([model.step_index / self.episode_length], dtype=np.float32),
        }
