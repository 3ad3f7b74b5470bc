"""RL building blocks: capped-Bernoulli distribution, K_max-respecting policies, features
extractor, action interfaces, hyperparameter validation. No training here."""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import envs  # noqa: F401
from agents.rl.actor_critic import CameraSelectionPolicy, CappedBernoulliDistribution
from agents.rl.common.config import load_hyperparams
from agents.rl.common.features import CameraSetExtractor
from agents.rl.dqn import DiscreteActions
from agents.rl.maskable import SlotActions
from envs.scheduling.wrappers import CameraSlots, DiscreteCamera
from tests.test_rl_training import ENV_ID, TINY_ENV


@pytest.fixture(scope="module")
def env3() -> gym.Env:
    env = gym.make(ENV_ID, k_max=3, **TINY_ENV)
    yield env
    env.close()


def _all_sets(n: int, k: int) -> th.Tensor:
    sets = [s for r in range(k + 1) for s in itertools.combinations(range(n), r)]
    actions = th.zeros(len(sets), n)
    for row, chosen in enumerate(sets):
        actions[row, list(chosen)] = 1.0
    return actions


@pytest.mark.parametrize("k_max", [1, 2, 3])
def test_capped_bernoulli_is_exact(k_max: int) -> None:
    th.manual_seed(k_max)
    n = 6
    logits = th.randn(4, n) * 2
    dist = CappedBernoulliDistribution(n, k_max).proba_distribution(logits)
    actions = _all_sets(n, k_max)
    log_p = th.stack([dist.log_prob(a.expand(4, n)) for a in actions], dim=1)  # (4, sets)
    p = log_p.exp()
    th.testing.assert_close(p.sum(1), th.ones(4))
    th.testing.assert_close(dist.entropy(), -(p * log_p).sum(1), atol=1e-5, rtol=1e-5)
    th.testing.assert_close(dist.marginals(), p @ actions, atol=1e-5, rtol=1e-5)
    th.testing.assert_close(dist.mode(), actions[p.argmax(1)])


def test_capped_bernoulli_samples_follow_marginals_and_cap() -> None:
    th.manual_seed(0)
    logits = th.tensor([[2.0, 1.0, 0.5, -1.0, 3.0]]).expand(20000, 5)
    dist = CappedBernoulliDistribution(5, 2).proba_distribution(logits)
    samples = dist.sample()
    assert samples.sum(1).max() <= 2
    th.testing.assert_close(samples.mean(0), dist.marginals()[0], atol=0.02, rtol=0)


def test_actor_critic_policy_never_exceeds_k_max(env3: gym.Env) -> None:
    th.manual_seed(0)
    policy = CameraSelectionPolicy(
        env3.observation_space,
        env3.action_space,
        lambda _: 3e-4,
        features_extractor_kwargs={"camera_dim": 8, "global_dim": 16, "grid_encoder": "mlp"},
    )
    observation, _ = env3.reset(seed=0)
    with th.no_grad():  # push logits positive so that an uncapped Bernoulli would pick many
        policy.action_net.bias.fill_(5.0)
    for deterministic in (False, True):
        for _ in range(20):
            action, _ = policy.predict(observation, deterministic=deterministic)
            assert action.sum() <= 3
            assert env3.action_space.contains(action.astype(np.int8))
    assert action.sum() == 3  # the mode takes the k_max best cameras


def test_masked_policy_never_proposes_more_than_k_max(env3: gym.Env) -> None:
    from sb3_contrib import MaskablePPO

    forbidden = (0, 5, 7)
    env = CameraSlots(env3, forbidden=forbidden)
    model = MaskablePPO(
        "MultiInputPolicy",
        env,
        seed=0,
        n_steps=8,
        policy_kwargs={"features_extractor_class": CameraSetExtractor},
    )
    observation, _ = env.reset(seed=0)
    interface = SlotActions()
    for step in range(30):
        slots, _ = model.predict(
            observation, action_masks=env.action_masks(), deterministic=step % 2 == 0
        )
        mask = interface.to_mask(slots, env.n_cameras, env.k_max)
        assert mask.sum() <= env.k_max
        assert not mask[list(forbidden)].any()
        np.testing.assert_array_equal(mask, env.action(slots))
        observation, _, terminated, _, _ = env.step(slots)
        if terminated:
            observation, _ = env.reset()


def test_action_interfaces_match_the_wrappers(env3: gym.Env) -> None:
    rng = np.random.default_rng(0)
    slots = CameraSlots(env3)
    for _ in range(50):
        action = slots.action_space.sample()
        np.testing.assert_array_equal(SlotActions().to_mask(action, 20, 3), slots.action(action))
    env1 = gym.make(ENV_ID, k_max=1, **TINY_ENV)
    discrete = DiscreteCamera(env1)
    for k in rng.integers(0, 20, 10):
        np.testing.assert_array_equal(DiscreteActions().to_mask(k, 20, 1), discrete.action(k))
    env1.close()


@pytest.mark.parametrize("encoder", ["conv3d", "mlp"])
def test_extractor_shares_weights_across_cameras(env3: gym.Env, encoder: str) -> None:
    th.manual_seed(0)
    extractor = CameraSetExtractor(
        env3.observation_space, camera_dim=8, global_dim=16, grid_encoder=encoder
    )
    space = env3.observation_space
    space.seed(0)
    obs = {
        k: th.as_tensor(np.stack([v.sample() for _ in range(3)])) for k, v in space.spaces.items()
    }
    features = extractor(obs)
    assert features.shape == (3, extractor.features_dim) == (3, 20 * 8 + 16)
    permutation = th.randperm(20)
    shuffled = dict(obs)
    for key in ("camera_poses", "camera_summaries"):
        shuffled[key] = obs[key][:, permutation]
    moved = extractor(shuffled)
    codes, codes_moved = features[:, :160].reshape(3, 20, 8), moved[:, :160].reshape(3, 20, 8)
    th.testing.assert_close(codes_moved, codes[:, permutation])
    th.testing.assert_close(moved[:, 160:], features[:, 160:])


@pytest.mark.parametrize(
    ("entry", "named"),
    [
        ({"n_stepz": 64}, "'n_stepz' (did you mean 'n_steps'?)"),
        ({"policy_kwargs": {"net_arc": [64]}}, "'net_arc'"),
        ({"policy_kwargs": {"features_extractor_kwargs": {"camera_size": 8}}}, "'camera_size'"),
        ({"env_kwargs": {"kmax": 2}}, "'kmax'"),
        ({"normalize": {"norm_rewards": True}}, "'norm_rewards'"),
        ({"n_steps": "many"}, "'n_steps'"),
        ({"n_envs": 0}, "'n_envs'"),
    ],
)
def test_bad_yaml_key_names_itself(tmp_path, entry: dict, named: str) -> None:
    import yaml

    path = tmp_path / "ppo.yaml"
    path.write_text(yaml.safe_dump({ENV_ID: {"n_timesteps": 100, **entry}}))
    with pytest.raises(ValueError) as error:
        load_hyperparams("ppo", ENV_ID, path)
    assert named in str(error.value)
    assert str(path) in str(error.value)


def test_shipped_hyperparams_are_valid() -> None:
    for algo in ("ppo", "a2c", "maskable_ppo", "dqn"):
        for scene in envs.SCHEDULING_SCENES:
            config = load_hyperparams(algo, f"ManySensor/{scene}-v0")
            assert config.algo == algo


def test_missing_tensorboard_degrades_with_a_warning(tmp_path, monkeypatch) -> None:
    import sys

    from agents.rl.common.logs import make_logger, tensorboard_output

    monkeypatch.setitem(sys.modules, "torch.utils.tensorboard", None)  # import now fails
    with pytest.warns(UserWarning, match="tensorboard is not installed"):
        assert tensorboard_output(tmp_path / "tb", None) is None
    with pytest.warns(UserWarning, match="pip install tensorboard"):
        logger = make_logger(tmp_path, None, verbose=False)
    logger.record("x", 1.0)
    logger.dump(5)
    assert (tmp_path / "progress.csv").read_text().splitlines() == ["timesteps,x", "5,1.0"]


def test_periods_align_to_rollouts_and_episodes() -> None:
    from agents.rl.common.trainer import periods

    dqn = load_hyperparams(
        "dqn", ENV_ID, overrides={"train_freq": [3, "step"], "checkpoint_freq": 1000}
    )
    assert periods(dqn) == {"rollout": 6, "eval_every": 5004, "checkpoint_every": 1200}
    ppo = load_hyperparams("ppo", ENV_ID)  # n_steps 100, 2 envs, T = 100
    assert periods(ppo) == {"rollout": 200, "eval_every": 5000, "checkpoint_every": 5000}
