"""A permutation-equivariant camera-scoring policy for scenes the agent has never seen.

Every camera k is scored by the *same* network from its own features (base-frame pose (9),
map summaries (4) and calibrated-predictor features (5), :mod:`agents.rl.camera_features`) and a
context shared by all cameras (episode progress, mean and max of the camera codes):

    logit_k = g · information_relative_k + s(code_k, context),

with a learnt gain g (initialised to :data:`PRIOR_GAIN`) and a small MLP s whose last layer
starts near zero, so that the untrained policy already prefers the cameras the calibrated
predictor expects most from, and PPO learns corrections. Reordering the cameras reorders the
logits the same way (tested), so nothing is tied to a camera's index. The value is an MLP of
the context. Logits go to :class:`~agents.rl.actor_critic.distributions.
CappedBernoulliDistribution` ("no camera" keeps logit 0), as for :class:`CameraSelectionPolicy`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from agents.rl.actor_critic.policies import CameraSelectionPolicy
from agents.rl.camera_features import FEATURE_KEY, FEATURES

CAMERA_INPUTS = ("camera_poses", "camera_summaries", FEATURE_KEY)
PRIOR_COLUMN = FEATURES.index("information_relative")
PRIOR_GAIN = 4.0  # initial g: the most informative camera starts e⁴ ≈ 55× likelier than a dud
LAST_LAYER_GAIN = 0.01  # orthogonal-init gain of s's last layer (starts near zero)


class CameraScoringExtractor(BaseFeaturesExtractor):
    """Per-camera codes (shared MLP), the prior column and a global context.

    Output ``(B, K·camera_dim + K + global_dim)``: codes of camera 0 … K − 1, then the K prior
    values (``information_relative``), then the context.
    """

    def __init__(
        self, observation_space: gym.spaces.Dict, camera_dim: int = 32, global_dim: int = 32
    ) -> None:
        spaces = observation_space.spaces
        missing = [k for k in (*CAMERA_INPUTS, "progress") if k not in spaces]
        if missing:
            raise ValueError(
                f"CameraScoringExtractor needs observation keys {missing} "
                "(wrap the env in agents.rl.camera_features.CalibratedFeatures)"
            )
        n_cameras = spaces["camera_poses"].shape[0]
        super().__init__(observation_space, n_cameras * (camera_dim + 1) + global_dim)
        self.n_cameras, self.camera_dim, self.global_dim = n_cameras, camera_dim, global_dim
        per_camera = sum(spaces[k].shape[1] for k in CAMERA_INPUTS)
        self.camera_net = nn.Sequential(
            nn.Linear(per_camera, camera_dim),
            nn.Tanh(),
            nn.Linear(camera_dim, camera_dim),
            nn.Tanh(),
        )
        self.global_net = nn.Sequential(nn.Linear(1 + 2 * camera_dim, global_dim), nn.Tanh())

    def forward(self, observations: dict[str, th.Tensor]) -> th.Tensor:
        cameras = th.cat([observations[k] for k in CAMERA_INPUTS], dim=-1)  # (B, K, 18)
        codes = self.camera_net(cameras)  # (B, K, camera_dim)
        context = self.global_net(
            th.cat([observations["progress"], codes.mean(dim=1), codes.amax(dim=1)], dim=-1)
        )
        prior = observations[FEATURE_KEY][..., PRIOR_COLUMN]  # (B, K)
        return th.cat([codes.flatten(1), prior, context], dim=-1)


class ScoringHead(nn.Module):
    """SB3 ``mlp_extractor`` replacement: latent_pi = the K logits, latent_vf = value code."""

    def __init__(self, n_cameras: int, camera_dim: int, global_dim: int) -> None:
        super().__init__()
        self.n_cameras, self.camera_dim = n_cameras, camera_dim
        self.latent_dim_pi = n_cameras
        self.latent_dim_vf = global_dim
        self.score = nn.Sequential(
            nn.Linear(camera_dim + global_dim, camera_dim), nn.Tanh(), nn.Linear(camera_dim, 1)
        )
        self.prior_gain = nn.Parameter(th.tensor(PRIOR_GAIN))
        self.value = nn.Sequential(nn.Linear(global_dim, global_dim), nn.Tanh())

    def _split(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        k, d = self.n_cameras, self.camera_dim
        codes = features[:, : k * d].reshape(-1, k, d)
        return codes, features[:, k * d : k * d + k], features[:, k * d + k :]

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        codes, prior, context = self._split(features)
        shared = context.unsqueeze(1).expand(-1, self.n_cameras, -1)
        return self.score(th.cat([codes, shared], dim=-1)).squeeze(-1) + self.prior_gain * prior

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return self.value(self._split(features)[2])

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)


class CameraScoringPolicy(CameraSelectionPolicy):
    """:class:`CameraSelectionPolicy` with per-camera scores (module docstring).

    ``net_arch`` is not used: the sizes are the extractor's ``camera_dim`` and ``global_dim``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("features_extractor_class", CameraScoringExtractor)
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        extractor = self.features_extractor
        self.mlp_extractor = ScoringHead(
            extractor.n_cameras, extractor.camera_dim, extractor.global_dim
        )

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        # The head already outputs the logits; SB3's Linear action_net would mix cameras.
        self.action_net = nn.Identity()
        last = self.mlp_extractor.score[-1]
        nn.init.orthogonal_(last.weight, gain=LAST_LAYER_GAIN)
        nn.init.zeros_(last.bias)
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )
