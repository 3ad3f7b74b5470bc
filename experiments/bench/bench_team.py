"""Re-planning cost of the SOM team agent ([S] §7.2.4): adapting the previous paths vs
planning from scratch, on the same mid-episode state of the team world.

The default world (three scenes, five robots, medium exploration density) is run with the
SOM agent (full horizon, sigma0 = 4 for the first plan) for ``--steps`` steps; at that state
the next re-plan is timed twice per repeat, alternating: adapting the paths still ahead of
the robots (sigma0 = 2, [S]'s default) and restarting from the planner's arbitrary initial
paths (same sigma0 and delta, same seed). Both use delta = 0.002 and run to the planner's
convergence test. Kernels are warm (the episode's own plans compiled them).
``--adapt-delta`` gives the adapting re-plan its own delta (default: ``--delta``); [S] §7.2.4
re-plans with delta = 0.004 and finds adapting loses nothing there, while restarting with fewer
epochs does, so ``--adapt-delta 0.004`` times [S]'s faster re-plan against a restart at the
default delta. ``--adapt-max-epochs N`` stops the adapting re-plan after N epochs with its best
plan so far (the SOM is anytime, [S] §5; e.g. N = the freeze epoch printed below).

    python -m experiments.bench.bench_team [--steps 30] [--repeats 3] [--delta 0.002]
        [--adapt-delta 0.004] [--adapt-max-epochs 62]

Prints the median wall time of both, their planned rewards and epochs, the epoch at which the
neighbourhood freezes (a floor on any run to convergence, set by delta far more than by sigma0,
which bounds what adapting can save), the simulated walking time the re-plan covers
(``replan_every`` m at 1 m/s), and last ``replan_vs_restart_time=X``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import agents.team  # noqa: F401  (registers the pipeline region model)
from agents.som import Plan, SOMConfig, SOMPlanner
from agents.team.planner_agent import SOMTeamAgent, TeamPlannerConfig
from envs.cli_types import positive_float, positive_int
from envs.team import TeamConfig, TeamWorld


def freeze_epoch(sigma0: float, delta: float) -> int:
    """First epoch after which sigma <- (1 - i delta) sigma has made exp(-1 / sigma^2) zero."""
    sigma, epoch = sigma0, 0
    while sigma * sigma > 0 and math.exp(-1.0 / (sigma * sigma)) > 0:
        epoch += 1
        sigma *= 1.0 - epoch * delta
    return epoch


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--steps", type=positive_int, default=30, help="steps before the timed re-plan")
    ap.add_argument("--repeats", type=positive_int, default=3)
    ap.add_argument("--sigma0", type=positive_float, default=2.0)
    ap.add_argument("--delta", type=positive_float, default=0.002)
    ap.add_argument(
        "--adapt-delta", type=positive_float, default=None, help="delta of the adapting re-plan"
    )
    ap.add_argument(
        "--adapt-max-epochs", type=positive_int, default=None, help="anytime cap of the adapting"
    )
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    world = TeamWorld(TeamConfig())
    print(f"world built in {time.perf_counter() - t0:.1f}s: {len(world.truth)} parts")
    agent = SOMTeamAgent(TeamPlannerConfig(delta=args.delta, seed=args.seed))
    t0 = time.perf_counter()
    for _ in range(args.steps):
        world.step(agent.act(world))
    print(
        f"{args.steps} steps in {time.perf_counter() - t0:.1f}s, plans "
        + ", ".join(f"{r.wall_time:.2f}s/{r.epochs} epochs" for r in agent.records)
    )
    world.update_regions()
    problem = agent.problem(world)
    previous = Plan.evaluate(problem, agent.remaining_paths(world))
    print(
        f"state: {problem.n_nodes} regions (total reward {problem.total_reward:g}), previous "
        f"paths still ahead collect {previous.reward:g}"
    )
    adapt_delta = args.delta if args.adapt_delta is None else args.adapt_delta
    cfg = SOMConfig(sigma0=args.sigma0, delta=args.delta, seed=args.seed)
    adapt_cfg = SOMConfig(
        sigma0=args.sigma0, delta=adapt_delta, max_epochs=args.adapt_max_epochs, seed=args.seed
    )
    print(
        f"sigma0 = {args.sigma0:g}; delta: adapt {adapt_delta:g}, restart {args.delta:g}; "
        f"adapt max epochs: {args.adapt_max_epochs}"
    )
    results: dict[str, list] = {"adapt": [], "restart": []}
    for _ in range(args.repeats):
        results["adapt"].append(SOMPlanner(adapt_cfg).replan(problem, previous, args.sigma0))
        results["restart"].append(SOMPlanner(cfg).plan(problem))
    med = {}
    for name, runs in results.items():
        med[name] = statistics.median(r.wall_time for r in runs)
        print(
            f"{name:8s} replan_time={med[name]:.3f}s epochs={runs[0].epochs} "
            f"reward={runs[0].plan.reward:g} stop={runs[0].stop_reason}"
        )
    print(
        f"epochs before the neighbourhood freezes (f(sigma, 1) = 0), the least any run to "
        f"convergence takes: adapt {freeze_epoch(args.sigma0, adapt_delta)}, restart "
        f"{freeze_epoch(args.sigma0, args.delta)} (sigma0 = {args.sigma0:g})"
    )
    walk = agent.config.replan_every * world.config.step
    print(
        f"simulated travel per re-plan: {walk:g} m = {walk:g} s at 1 m/s; adapt re-plan "
        f"{med['adapt']:.3f}s = {med['adapt'] / walk:.3f} of it"
    )
    print(f"replan_vs_restart_time={med['adapt'] / med['restart']:.3f}")


if __name__ == "__main__":
    main()
