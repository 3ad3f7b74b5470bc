"""Benchmark: planning time of the schedulers against ours and one camera's render + insertion.

In one run on LadderScan (default config, K_max = 1): the median time of our planner's ``act``
at M = 20, F = 1 %, Kriegel's at M = 15, F = 10 %, the calibrated scheduler's (defaults), the
calibrated lookahead's (H = 3; ``calibrated_lookahead_vs_calibrated_act=X``, no target) and
one camera's render + insertion, over the states of one round-robin episode, interleaved step
by step. Prints ``calibrated_vs_ours_act=X`` (target ≤ 2, issue 19) before its last line,
``planner_vs_insert_ratio=X`` (our planning time / (render + insertion)). The latter is
printed for information only: its former target (≤ 0.25) was withdrawn, because its
denominator is this project's own render + insertion, already far faster than [P]'s.

The calibrated scheduler learns from each step's outcome (its return model reads the map
after the insertion), so its timed ``act`` includes that learning, as in an episode.

    python -m experiments.bench.bench_planner [--steps 40]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

from agents import CalibratedScheduler, KriegelScheduler, RoundRobin, UCBEntropyScheduler
from agents.calibrated_lookahead import CalibratedLookaheadScheduler
from envs.scheduling import SensorSchedulingEnv


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=40)
    args = parser.parse_args(argv)
    env = SensorSchedulingEnv(scene="ladder_scan", episode_length=args.steps + 1)
    model = env.model
    planners = {
        "ours": UCBEntropyScheduler(),
        "kriegel": KriegelScheduler(),
        "calibrated": CalibratedScheduler(),
        "calibrated_lookahead": CalibratedLookaheadScheduler(),
    }
    driver = RoundRobin()
    try:
        observation, _ = env.reset(seed=0)
        for agent in (*planners.values(), driver):
            agent.reset(model, seed=0)
            agent.act(observation, model)  # compile / load kernels outside the timing
        timings: dict[str, list[float]] = {name: [] for name in (*planners, "render", "insert")}
        rng = np.random.default_rng(0)
        for _ in range(args.steps):
            for name, agent in planners.items():
                start = time.perf_counter()
                agent.act(observation, model)
                timings[name].append(time.perf_counter() - start)
            action = driver.act(observation, model)
            k = int(np.flatnonzero(action)[0])
            start = time.perf_counter()
            frame = model.acquire(k, rng)
            middle = time.perf_counter()
            model.insert(frame)
            timings["render"].append(middle - start)
            timings["insert"].append(time.perf_counter() - middle)
            # Advance the episode (this re-acquires camera k; its cost is not counted).
            observation, *_ = env.step(action)
    finally:
        env.close()
    # Medians: a descheduled thread on a shared machine adds outliers to single steps.
    median = {name: float(np.median(t)) for name, t in timings.items()}
    essential = median["render"] + median["insert"]
    print(f"render {1e3 * median['render']:.1f} ms + insertion {1e3 * median['insert']:.1f} ms")
    print(f"ours (M=20, F=1%):     {1e3 * median['ours']:.1f} ms per act")
    print(f"kriegel (M=15, F=10%): {1e3 * median['kriegel']:.1f} ms per act")
    print(f"calibrated (defaults): {1e3 * median['calibrated']:.1f} ms per act")
    print(f"calibrated lookahead:  {1e3 * median['calibrated_lookahead']:.1f} ms per act")
    print(f"kriegel_vs_insert_ratio={median['kriegel'] / essential:.2f}")
    lookahead = median["calibrated_lookahead"] / median["calibrated"]
    print(f"calibrated_lookahead_vs_calibrated_act={lookahead:.2f}")
    print(f"calibrated_vs_ours_act={median['calibrated'] / median['ours']:.2f}")
    print(f"planner_vs_insert_ratio={median['ours'] / essential:.2f}")


if __name__ == "__main__":
    main()
