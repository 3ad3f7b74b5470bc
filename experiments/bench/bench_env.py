"""Benchmark: one ``env.step`` of LadderScan (K_max = 1) against its two essential parts.

In one run: the mean wall time of ``env.step`` over an episode of round-robin actions, and, on a
second environment replaying the same steps, the mean time of the step's essential work alone
(one camera render + one map insertion). Prints steps/s for the default and for the documented
fast configuration, and last ``env_step_overhead_ratio=X`` (step time / (render + insertion)).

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


def time_steps(config: dict[str, Any], n_steps: int) -> float:
    """Mean seconds per ``env.step`` (after a warm-up episode start)."""
    env = SensorSchedulingEnv(scene="ladder_scan", episode_length=n_steps + 1, **config)
    try:
        env.reset(seed=0)
        env.step(_actions(1, env.n_cameras)[0])  # compile / load kernels outside the timing
        env.reset(seed=0)
        start = time.perf_counter()
        for action in _actions(n_steps, env.n_cameras):
            env.step(action)
        return (time.perf_counter() - start) / n_steps
    finally:
        env.close()


def time_essentials(config: dict[str, Any], n_steps: int) -> tuple[float, float]:
    """Mean seconds of one render and one insertion over the same steps."""
    env = SensorSchedulingEnv(scene="ladder_scan", episode_length=n_steps + 1, **config)
    model = env.model
    try:
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        render = insert = 0.0
        for t, action in enumerate(_actions(n_steps, env.n_cameras)):
            k = int(np.flatnonzero(action)[0])
            t0 = time.perf_counter()
            frame = model.acquire(k, rng)
            t1 = time.perf_counter()
            model.insert(frame)
            t2 = time.perf_counter()
            render += t1 - t0
            insert += t2 - t1
            model.move_to((t + 1) * env.config["step_time"])
        return render / n_steps, insert / n_steps
    finally:
        env.close()


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=60)
    args = parser.parse_args(argv)
    step = time_steps({}, args.steps)
    render, insert = time_essentials({}, args.steps)
    fast_step = time_steps(FAST_CONFIG, args.steps)
    print(f"default config: step {1e3 * step:.1f} ms ({1 / step:.1f} steps/s)")
    print(f"  render {1e3 * render:.1f} ms + insertion {1e3 * insert:.1f} ms per camera")
    print(f"fast config {FAST_CONFIG}: step {1e3 * fast_step:.1f} ms ({1 / fast_step:.1f} steps/s)")
    print(f"env_step_overhead_ratio={step / (render + insert):.2f}")


if __name__ == "__main__":
    main()
