"""Point-cloud perception vs planning: processing a high-clutter lidar scan into parts, viewpoint
regions and rewards, against one SOM plan on the result, in the same run.

The shipped high-clutter scene (18 objects) is scanned along its survey path by a 32-beam lidar
(>= 1 M points); :func:`agents.som.perception.perceive` turns the cloud into SOM nodes and the SOM
plans scenario (c) of [S] Fig. 10 on them (3 robots, speeds 2 / 1.5 / 1, 35 s each, sigma0 = 1,
delta = 0.001, to convergence). Both are warmed up first (numba compilation / cache load); then
``--repeats`` rounds each time one perception and one plan, back to back, so that both sample
the same load of a shared machine, and the medians are compared. Process CPU times (all
threads) are printed too: on a busy machine they vary far less than wall times.

    python -m experiments.bench.bench_pointcloud [--repeats 5] [--beams 32]

Last line: ``perception_vs_plan=X`` (perception time / plan time; target <= 1).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

from agents.som import SOMConfig, SOMPlanner
from agents.som.perception import PerceptionConfig, perceive
from envs.cli_types import positive_int
from envs.lidar import LidarConfig
from envs.outdoor import load_outdoor_scene
from experiments.bench.timing import call_times
from experiments.som_perception_common import SCENARIOS, survey_cloud


def _timed(run: Callable[[], object]) -> tuple[float, float]:
    """Wall and process CPU time (s) of one call."""
    wall, cpu = time.perf_counter(), time.process_time()
    run()
    return time.perf_counter() - wall, time.process_time() - cpu


def main(argv: list[str] | None = None) -> float:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--repeats", type=positive_int, default=5, help="timed rounds (median)")
    ap.add_argument("--beams", type=positive_int, default=32, help="lidar beams (1-128)")
    a = ap.parse_args(argv)
    scene = load_outdoor_scene("outdoor_high")
    cloud = survey_cloud(scene, LidarConfig(beams=a.beams))
    cfg = PerceptionConfig()
    perceive(cloud.points[: len(cloud) // 20], cfg)  # warm-up: compile / load the kernels
    per = perceive(cloud.points, cfg)
    scenario = next(s for s in SCENARIOS if s.key == "c")
    problem = per.problem(scenario.robots(scenario.budget), scene.bounds)
    planner = SOMPlanner(SOMConfig(sigma0=1.0, delta=0.001, seed=0))
    planner.plan(problem)  # warm-up
    rounds = [
        (_timed(lambda: perceive(cloud.points, cfg)), _timed(lambda: planner.plan(problem)))
        for _ in range(a.repeats)
    ]
    t_per, cpu_per = (statistics.median(r[0][k] for r in rounds) for k in (0, 1))
    t_plan, cpu_plan = (statistics.median(r[1][k] for r in rounds) for k in (0, 1))
    stages = per.timings
    five = next(s for s in SCENARIOS if s.key == "d")
    problem_d = per.problem(five.robots(45.0), scene.bounds)
    t_plan_d = statistics.median(call_times(lambda: planner.plan(problem_d), a.repeats))
    ratio = t_per / t_plan
    print(f"scan: {len(cloud):,} points ({a.beams} beams, {len(scene.survey)} scans)")
    print(
        f"perception: {t_per:.3f} s median of {a.repeats} ({per.n_objects} objects, "
        f"{len(per.parts)} parts; last warm run: segment {stages['segment_s']:.3f} s, parts "
        f"{stages['parts_s']:.3f} s, rewards {stages['rewards_s']:.3f} s)"
    )
    print(f"SOM plan (scenario c): {t_plan:.3f} s median of {a.repeats}")
    print(
        f"CPU time (process, all threads): perception {cpu_per:.3f} s, plan {cpu_plan:.3f} s, "
        f"ratio {cpu_per / cpu_plan:.3f}"
    )
    print(
        f"SOM plan (scenario d, 5 robots x 45 s): {t_plan_d:.3f} s; perception / that "
        f"{t_per / t_plan_d:.3f}"
    )
    print(f"perception_vs_plan={ratio:.3f}")
    return ratio


if __name__ == "__main__":
    main()
