"""Benchmark: one ``env.step`` of LadderScan (K_max = 1) against its two essential parts.

In one run, interleaved on the same environment and states: the median wall time of ``env.step``
over an episode of round-robin actions and the median time of the step's essential work alone
(the same camera's render + map insertion, done just before the step). The headline episode is
the second from the same seed, which finds the scripted robot poses in the ray caster's pose
cache (as every training episode after the first does); the first episode's step time is printed
too. Prints steps/s for the default and for the documented fast configuration, and last
``env_step_overhead_ratio=X`` (step time / (render + insertion)).

    python -m experiments.bench.bench_env [--steps 60]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from envs.scheduling import SensorSchedulingEnv

# Coarser voxels and a quarter of the pixels: the configuration for RL training throughput.
FAST_CONFIG = {"image_scale": 0.5, "resolution": 0.1}


def _actions(n_steps: int, n_cameras: int) -> list[np.ndarray]:
    actions = []
    for t in range(n_steps):
        a = np.zeros(n_cameras, dtype=np.int8)
        a[t % n_cameras] = 1
        actions.append(a)
    return actions


def time_steps(config: dict[str, Any], n_steps: int) -> list[tuple[float, float, float]]:
    """Median seconds of ``env.step`` and, interleaved on the same states, of its render and
    insertion alone (one camera each), for a first and a second episode from the same seed.

    The first episode poses the robot anew every step; the second finds every pose in the ray
    caster's pose cache, as every episode after the first does in training.
    """

    def make() -> SensorSchedulingEnv:
        return SensorSchedulingEnv(scene="ladder_scan", episode_length=n_steps + 1, **config)

    # Compile / load the kernels on a throwaway env, so the timed one starts with no poses.
    warm_up = make()
    try:
        warm_up.reset(seed=0)
        warm_up.step(_actions(1, warm_up.n_cameras)[0])
    finally:
        warm_up.close()
    env = make()
    model = env.model
    episodes = []
    try:
        for _ in range(2):
            env.reset(seed=0)
            rng = np.random.default_rng(0)
            steps, renders, inserts = [], [], []
            for action in _actions(n_steps, env.n_cameras):
                k = int(np.flatnonzero(action)[0])
                t0 = time.perf_counter()
                frame = model.acquire(k, rng)
                t1 = time.perf_counter()
                model.insert(frame)
                t2 = time.perf_counter()
                env.step(action)
                t3 = time.perf_counter()
                renders.append(t1 - t0)
                inserts.append(t2 - t1)
                steps.append(t3 - t2)
            episodes.append((np.median(steps), np.median(renders), np.median(inserts)))
        return [tuple(float(x) for x in e) for e in episodes]
    finally:
        env.close()


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=60)
    args = parser.parse_args(argv)
    (cold, _, _), (step, render, insert) = time_steps({}, args.steps)
    _, (fast_step, _, _) = time_steps(FAST_CONFIG, args.steps)
    print(f"default config: step {1e3 * step:.1f} ms ({1 / step:.1f} steps/s)")
    print(f"  render {1e3 * render:.1f} ms + insertion {1e3 * insert:.1f} ms per camera")
    print(
        f"  first episode (robot poses not yet cached): step {1e3 * cold:.1f} ms, "
        f"ratio {cold / (render + insert):.2f}"
    )
    print(f"fast config {FAST_CONFIG}: step {1e3 * fast_step:.1f} ms ({1 / fast_step:.1f} steps/s)")
    print(f"env_step_overhead_ratio={step / (render + insert):.2f}")


if __name__ == "__main__":
    main()
