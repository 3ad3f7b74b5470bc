"""Features extractor for the scheduling environment's ``Dict`` observation.

The observation holds K cameras (``camera_poses`` (K, 9), ``camera_summaries`` (K, 4)), the
posture (P,), a coarse entropy grid (cx, cy, cz) in bits and the episode progress (1,). Each
camera is encoded by the *same* small MLP (weights shared across cameras, so what is learnt
about one camera's summary transfers to all), the grid by a small 3-D convolution or an MLP, and
a global context combines posture, progress, grid code and the mean camera code.
"""

from __future__ import annotations

import math

import gymnasium as gym
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

GRID_ENCODERS = ("conv3d", "mlp")
CAMERA_KEYS = ("camera_poses", "camera_summaries")
GLOBAL_KEYS = ("posture", "progress")


class CameraSetExtractor(BaseFeaturesExtractor):
    """Per-camera codes with shared weights plus a global code.

    Args:
        observation_space: the environment's ``Dict`` space (keys as in the module docstring).
        camera_dim: size of each camera's code.
        global_dim: size of the global code.
        grid_encoder: ``"conv3d"`` (two 3×3×3 convolutions, the second with stride 2) or
            ``"mlp"`` (one linear layer on the flattened grid).
        grid_channels: channels of the convolutions (``"conv3d"`` only).
        grid_dim: size of the grid code.

    Output: ``(batch, K·camera_dim + global_dim)``; camera k's code is at
    ``[k·camera_dim, (k+1)·camera_dim)``, the global code last.
    """

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        camera_dim: int = 32,
        global_dim: int = 64,
        grid_encoder: str = "conv3d",
        grid_channels: int = 8,
        grid_dim: int = 32,
    ) -> None:
        missing = [
            k
            for k in (*CAMERA_KEYS, *GLOBAL_KEYS, "entropy_grid")
            if k not in observation_space.spaces
        ]
        if missing:
            raise ValueError(f"CameraSetExtractor needs observation keys {missing}")
        if grid_encoder not in GRID_ENCODERS:
            raise ValueError(f"grid_encoder must be one of {GRID_ENCODERS}, got {grid_encoder!r}")
        spaces = observation_space.spaces
        n_cameras = spaces["camera_poses"].shape[0]
        super().__init__(observation_space, features_dim=n_cameras * camera_dim + global_dim)
        self.n_cameras = n_cameras
        per_camera = sum(spaces[k].shape[1] for k in CAMERA_KEYS)
        self.camera_net = nn.Sequential(
            nn.Linear(per_camera, camera_dim),
            nn.ReLU(),
            nn.Linear(camera_dim, camera_dim),
            nn.ReLU(),
        )
        grid_shape = spaces["entropy_grid"].shape
        if grid_encoder == "conv3d":
            convolutions = nn.Sequential(
                nn.Conv3d(1, grid_channels, 3, padding=1),
                nn.ReLU(),
                nn.Conv3d(grid_channels, grid_channels, 3, stride=2, padding=1),
                nn.ReLU(),
                nn.Flatten(),
            )
            with th.no_grad():
                flat = convolutions(th.zeros(1, 1, *grid_shape)).shape[1]
            self.grid_net = nn.Sequential(convolutions, nn.Linear(flat, grid_dim), nn.ReLU())
        else:
            cells = math.prod(grid_shape)
            self.grid_net = nn.Sequential(nn.Flatten(), nn.Linear(cells, grid_dim), nn.ReLU())
        self.grid_encoder = grid_encoder
        global_in = sum(spaces[k].shape[0] for k in GLOBAL_KEYS) + grid_dim + camera_dim
        self.global_net = nn.Sequential(nn.Linear(global_in, global_dim), nn.ReLU())

    def forward(self, observations: dict[str, th.Tensor]) -> th.Tensor:
        cameras = th.cat([observations[k] for k in CAMERA_KEYS], dim=-1)  # (B, K, 13)
        codes = self.camera_net(cameras)  # (B, K, camera_dim)
        grid = observations["entropy_grid"]
        grid = grid.unsqueeze(1) if self.grid_encoder == "conv3d" else grid
        context = th.cat(
            [*(observations[k] for k in GLOBAL_KEYS), self.grid_net(grid), codes.mean(dim=1)],
            dim=-1,
        )
        return th.cat([codes.flatten(1), self.global_net(context)], dim=-1)
