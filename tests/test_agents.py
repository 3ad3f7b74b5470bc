"""Schedulers: UCB behaviour, round-robin, Kriegel, k_max, harness determinism (the kernels they
use: tests/test_sampling_and_loss.py)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from agents import KriegelScheduler, RoundRobin, UCBEntropyScheduler, make_scheduler
from agents.info_gain import camera_scores
from agents.ucb_entropy import REALISED_GAIN_MEMORY
from experiments.harness import AgentSpec, RunSpec, run_episode

FAST = {"image_scale": 0.4, "resolution": 0.1}


def test_camera_scores_follow_their_definitions() -> None:
    sums = np.array([2.0, 0.0, 3.0, 1.0])
    counts = np.array([4, 0, 3, 1])
    np.testing.assert_allclose(camera_scores(sums, counts, 2, "expected_entropy_loss"), [0.25, 1.0])
    np.testing.assert_allclose(camera_scores(sums, counts, 2, "entropy"), [0.5, 1.0])
    np.testing.assert_allclose(camera_scores(sums, counts, 2, "occlusion_aware"), [1.0, 2.0])


def test_camera_with_nothing_to_learn_gets_zero_information_but_rising_ucb() -> None:
    env = gym.make("ManySensor/LadderScan-v0", **FAST)
    try:
        obs, _ = env.reset(seed=0)
        model = env.unwrapped.model
        # Every voxel saturated occupied: no camera can reduce the entropy any more.
        model.grid.fill(model.sensor_model.clamp_max_log_odds)
        agent = UCBEntropyScheduler()
        agent.reset(model, seed=0)
        target = 19
        info = agent.information(model, np.array([target]))
        assert info[0] == pytest.approx(0.0, abs=1e-6)  # float32 storage of the clamp value
        # Unused cameras come first; after that sweep only the UCB term separates them, and the
        # target's term grows with t until it is chosen again.
        uses, bonuses = 0, []
        for _ in range(60):
            chosen = int(np.flatnonzero(agent.act(obs, model))[0])
            if chosen == target:
                uses += 1
                if uses == 2:
                    break
            elif uses == 1:
                bonuses.append(agent.last_scores[target])
        assert uses == 2
        assert len(bonuses) >= 10 and np.all(np.diff(bonuses) > 0)
    finally:
        env.close()


def test_camera_facing_empty_space_earns_nothing_while_its_ucb_term_rises() -> None:
    env = gym.make("ManySensor/LadderScan-v0", episode_length=40, **FAST)
    try:
        obs, _ = env.reset(seed=0)
        model = env.unwrapped.model
        target = 2  # looks up into LadderScan's open sky: no return all episode
        assert len(model.acquire(target, np.random.default_rng(0)).points_world) == 0
        agent = UCBEntropyScheduler()
        agent.reset(model, seed=0)
        gaps: list[list[float]] = [[]]
        for _ in range(40):
            action = agent.act(obs, model)
            bonus = agent.last_bonus[target]
            entropy = model.grid.entropy
            obs, reward, *_ = env.step(action)
            if action[target]:
                # Acquiring it changes nothing: zero reward, the map's entropy unchanged.
                assert reward == 0.0 and model.grid.entropy == entropy
                gaps.append([])
            elif np.isfinite(bonus):
                gaps[-1].append(bonus)
        assert len(gaps) >= 3  # chosen at least twice
        # Between its uses (its first use ends the infinite, unused phase) its UCB1 term
        # sqrt(2 ln t / n) grows with t until it is chosen again.
        for gap in gaps[1:-1]:
            assert len(gap) >= 1 and np.all(np.diff(gap) > 0)
    finally:
        env.close()


@pytest.mark.parametrize("tie_break", ["index", "information"])
def test_unused_cameras_are_taken_in_the_tie_break_order(tie_break: str) -> None:
    """Eq. 14's infinite bonus ties every unused camera: ``index`` takes the lowest first,
    ``information`` the most informative, and with UCB each is used once before any twice."""
    env = gym.make("ManySensor/LadderScan-v0", **FAST)
    try:
        obs, _ = env.reset(seed=0)
        model = env.unwrapped.model
        agent = UCBEntropyScheduler(tie_break=tie_break)
        agent.reset(model, seed=0)
        chosen = []
        for _ in range(20):
            action = agent.act(obs, model)
            camera = int(np.flatnonzero(action)[0])
            candidates = np.flatnonzero(np.isinf(agent.last_bonus))
            information = agent.last_information[candidates]
            assert np.all(np.isfinite(information))
            expected = (
                candidates.min() if tie_break == "index" else candidates[information.argmax()]
            )
            assert camera == expected
            chosen.append(camera)
            obs, *_ = env.step(action)
        assert sorted(chosen) == list(range(20))
        if tie_break == "index":
            assert chosen == list(range(20))
        else:
            assert chosen != list(range(20))
    finally:
        env.close()


def test_ucb_scale_multiplies_the_ucb_term() -> None:
    env = gym.make("ManySensor/LadderScan-v0", **FAST)
    try:
        obs, _ = env.reset(seed=0)
        model = env.unwrapped.model
        agents = [UCBEntropyScheduler(ucb_scale=c) for c in (1.0, 0.25)]
        uses = [np.zeros(20, np.int64) for _ in agents]
        for agent in agents:
            agent.reset(model, seed=0)
        for t in range(1, 31):
            actions = []
            for agent, n in zip(agents, uses, strict=True):
                action = agent.act(obs, model)
                used = n > 0
                expected = np.sqrt(2 * np.log(t) / np.maximum(n, 1))
                scale = agent.settings.ucb_scale
                np.testing.assert_allclose(agent.last_bonus[used], scale * expected[used])
                assert np.all(np.isinf(agent.last_bonus[~used]))
                n += action.astype(np.int64)
                actions.append(action)
            obs, *_ = env.step(actions[0])
        assert all(np.all(n > 0) for n in uses)
    finally:
        env.close()


def test_ground_prior_weights_the_downward_cameras_most() -> None:
    """Weights use each camera's optical axis (its rotation's third column) in the base frame:
    under the ground prior the most downward-looking camera weighs most, the most upward least."""
    env = gym.make("ManySensor/LadderScan-v0", **FAST)
    try:
        env.reset(seed=0)
        model = env.unwrapped.model
        agent = UCBEntropyScheduler(prior="ground")
        agent.reset(model, seed=0)
        _, rotations = model.camera_poses()
        _, base = model.base_pose()
        axes = np.array([base.T @ r[:, 2] for r in rotations])  # optical axes, base frame
        weights = agent.sampling_weights(model)
        score = np.maximum(0.0, axes @ agent._directions.T).sum(axis=1)
        np.testing.assert_allclose(weights, score + 1e-3 * score.mean(), rtol=1e-12)
        # Mirrored cameras share an axis height; the extremes are among the extreme axes.
        assert axes[np.argmax(weights), 2] == pytest.approx(axes[:, 2].min())
        assert axes[np.argmin(weights), 2] == pytest.approx(axes[:, 2].max())
    finally:
        env.close()


def test_realised_gain_correction_inhibits_a_camera_that_sees_nothing() -> None:
    """LadderScan's camera 2 looks at open sky: its realised/predicted ratio decays towards 0
    with each use, while the cameras that insert points keep theirs near 1."""
    env = gym.make("ManySensor/LadderScan-v0", episode_length=60, **FAST)
    try:
        obs, _ = env.reset(seed=0)
        model = env.unwrapped.model
        agent = UCBEntropyScheduler(realised_gain_correction=True)
        agent.reset(model, seed=0)
        for _ in range(60):
            obs, *_ = env.step(agent.act(obs, model))
        # Each use of it realises nothing: the ratio's target is 0, so it decays by the memory.
        assert agent._uses[2] >= 2
        assert agent._ratio[2] == pytest.approx(REALISED_GAIN_MEMORY ** agent._uses[2])
        productive = [k for k in range(20) if k != 2 and agent._uses[k] >= 2]
        assert np.median(agent._ratio[productive]) > 0.5
    finally:
        env.close()


def test_round_robin_visits_every_camera_once_per_cycle() -> None:
    env = gym.make("ManySensor/LadderScan-v0", k_max=3, **FAST)
    try:
        obs, _ = env.reset(seed=0)
        agent = RoundRobin()
        agent.reset(env.unwrapped.model)
        cycle = math.ceil(20 / 3)
        seen = [np.flatnonzero(agent.act(obs, env.unwrapped.model)) for _ in range(cycle)]
        counts = np.bincount(np.concatenate(seen), minlength=20)
        assert np.all(counts >= 1) and counts.max() <= 2 and all(len(s) == 3 for s in seen)
    finally:
        env.close()


@pytest.mark.parametrize("name", ["ours", "kriegel", "random", "round_robin"])
def test_schedulers_respect_k_max_and_are_deterministic(name: str) -> None:
    spec = RunSpec(
        AgentSpec(name, name),
        "ManySensor/StairClimb-v0",
        4,
        {"episode_length": 6, "k_max": 2, **FAST},
    )
    first, second = run_episode(spec), run_episode(spec)
    assert all(len(c) <= 2 for c in first.cameras)
    assert first.cameras == second.cameras
    assert first.map_entropy == second.map_entropy
    assert first.ig_per_step == second.ig_per_step and first.sc_per_step == second.sc_per_step


def test_kriegel_defaults_are_the_papers() -> None:
    s = KriegelScheduler().settings
    assert (s.metric, s.n_sampled_cameras, s.pixel_fraction, s.ucb, s.self_occlusion) == (
        "entropy",
        15,
        0.10,
        False,
        False,
    )
    assert s.prior is None and not s.realised_gain_correction  # cameras drawn with equal weight
    with pytest.raises(ValueError, match="unknown scheduler"):
        make_scheduler("oracle")
    with pytest.raises(ValueError, match="metric"):
        make_scheduler("ours", metric="magic")
    for m in (True, 2.5, 0):
        with pytest.raises(ValueError, match="n_sampled_cameras must be an integer"):
            make_scheduler("ours", n_sampled_cameras=m)


def test_ucb_settings_are_validated() -> None:
    for c in (0, -1.0, math.inf, math.nan, True, "1"):
        with pytest.raises(ValueError, match="ucb_scale must be a finite number > 0"):
            make_scheduler("ours", ucb_scale=c)
    with pytest.raises(ValueError, match=r"tie_break must be one of \('index', 'information'\)"):
        make_scheduler("ours", tie_break="random")
    with pytest.raises(ValueError, match="tie_break must be 'information'"):
        make_scheduler("lookahead", tie_break="index")
    assert make_scheduler("lookahead", ucb_scale=0.5).settings.ucb_scale == 0.5


def test_harness_tables_are_identical_for_the_same_seeds(tmp_path) -> None:
    from experiments.harness import run_all, summarise

    specs = [
        RunSpec(
            AgentSpec(name, name), "ManySensor/LadderScan-v0", seed, {"episode_length": 5, **FAST}
        )
        for name in ("ours", "round_robin")
        for seed in (0, 1)
    ]
    tables = []
    for folder in ("a", "b"):
        rows = summarise(run_all(specs, tmp_path / folder, progress=False))
        tables.append([{k: v for k, v in r.items() if "planning" not in k} for r in rows])
    assert tables[0] == tables[1] and len(tables[0]) == 2
    # A second call finds every run on disk and recomputes (rewrites) nothing.
    runs = sorted((tmp_path / "a" / "runs").glob("*.json"))
    stamps = [p.stat().st_mtime_ns for p in runs]
    again = run_all(specs, tmp_path / "a", progress=False)
    assert [p.stat().st_mtime_ns for p in runs] == stamps and len(runs) == len(specs)
    assert [r.map_entropy for r in again] == [
        r.map_entropy for r in run_all(specs, tmp_path / "b", progress=False)
    ]


@pytest.mark.parametrize("name", ["round_robin", "ours"])
def test_harness_keeps_a_configured_planning_time(name: str) -> None:
    # Compute-aware time with t_plan fixed at 0.2 s: every step lasts 0.2 + 1 · 0.45 s, whatever
    # the agent's wall time, so two runs give the same clock.
    kwargs = {"episode_length": 3, "time_mode": "compute", "planning_time": 0.2, **FAST}
    spec = RunSpec(AgentSpec(name, name), "ManySensor/LadderScan-v0", 0, kwargs)
    first, second = run_episode(spec), run_episode(spec)
    np.testing.assert_allclose(first.sim_time, [0.65, 1.3, 1.95])
    assert second.sim_time == first.sim_time
