"""Benchmark: generating a procedural scene against running a 100-step episode on one.

In one run: for every family, the wall time of generating ``--repeats`` fresh scenes (geometry,
the gait's trajectory, the collision checks along it, the scene file's round trip; no cache)
plus building the ray-casting world of each (``RayScene``: the Embree scene of geometry and
robot), and the wall time of a 100-step round-robin episode (``K_max`` = 1) of the scheduling
environment at its default settings on one of those scenes, after a warm-up episode. Prints the
per-family times and, last, ``scene_generation_vs_episode=X``: the mean generation time over all
scenes divided by the mean episode time (target ≤ 0.1).

    python -m experiments.bench.bench_scenes [--repeats 2] [--families corridor terrain]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from envs.cli_types import positive_int
from envs.raycast import RayScene
from envs.scenes.procedural import FAMILIES, draw_scene
from envs.scenes.procedural.collision import shared_checker

EPISODE_STEPS = 100
FIRST_SEED = 100_000  # train seeds no test or cache has used


def generation_time(family: str, seed: int) -> float:
    """Seconds to generate scene ``seed`` of ``family`` and build its ray-casting world."""
    robot = shared_checker().robot
    start = time.perf_counter()
    scene = draw_scene(family, "train", seed)
    scene.apply(robot, 0.0)
    world = RayScene(scene.mesh()[0], robot)
    elapsed = time.perf_counter() - start
    del world
    return elapsed


def episode_time(family: str, seed: int) -> float:
    """Seconds of a 100-step round-robin episode at the default settings (after reset)."""
    env = gym.make(
        "ManySensor/Procedural-v0", family=family, scene_seed=seed, episode_length=EPISODE_STEPS
    )
    try:
        env.reset(seed=0)
        n = env.unwrapped.n_cameras
        start = time.perf_counter()
        for t in range(EPISODE_STEPS):
            action = np.zeros(n, dtype=np.int8)
            action[t % n] = 1
            env.step(action)
        return time.perf_counter() - start
    finally:
        env.close()


def main(argv: Sequence[str] | None = None) -> float:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=positive_int, default=2, help="fresh scenes per family")
    p.add_argument("--families", nargs="+", default=sorted(FAMILIES), choices=sorted(FAMILIES))
    args = p.parse_args(argv)
    generation_time(args.families[0], FIRST_SEED - 1)  # loads the robot, warms the caches
    times = {}
    for family in args.families:
        times[family] = [generation_time(family, FIRST_SEED + i) for i in range(args.repeats)]
        mean_ms = 1e3 * np.mean(times[family])
        print(f"{family:>9}: generation {mean_ms:7.1f} ms (mean of {args.repeats})")
    episode_time(args.families[0], FIRST_SEED)  # warm-up: kernels, pose caches
    episodes = [episode_time(f, FIRST_SEED) for f in args.families[:2]]
    episode = float(np.mean(episodes))
    generation = float(np.mean([t for ts in times.values() for t in ts]))
    print(f"episode of {EPISODE_STEPS} steps at the default settings: {episode:.2f} s")
    print(
        f"generation (mean over all scenes): {1e3 * generation:.1f} ms, slowest family "
        f"{max(times, key=lambda f: np.mean(times[f]))}"
    )
    ratio = generation / episode
    print(f"scene_generation_vs_episode={ratio:.4f}")
    return ratio


if __name__ == "__main__":
    main()
