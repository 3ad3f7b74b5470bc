"""Re-planning cost of the SOM team agent ([S] §7.2.4): adapting the previous paths vs
planning from scratch, on the same mid-episode states of the team world.

The default world (three scenes, five robots, medium exploration density) is run with the SOM
agent at [S]'s defaults (full horizon; first plan sigma0 = 4, re-plans adapt with sigma0 = 2,
delta = 0.002) for ``--steps`` steps, once per planner seed in ``--seeds``. At every re-plan of
each episode (every 15 steps) the state is kept, and each state's re-plan is timed
``--repeats`` times, interleaved, in three ways:

* ``restart``: the agent's restart variant, from fresh initial paths (sigma0 = 2, delta =
  0.002, to the SOM's convergence test);
* ``adapt``: [S]'s default re-plan, from the paths still ahead (same sigma0 and delta, to
  convergence);
* ``fast``: :meth:`agents.team.planner_agent.TeamPlannerConfig.fast_replan`, [S] §7.2.4's
  cheaper re-plan: adapting at delta = 0.004 and stopping with the best plan at the epoch the
  neighbourhood freezes (43), after which only winners would move.

With the same sigma0 and delta, ``adapt`` and ``restart`` run the same cooling schedule, and no
run to convergence can stop before the neighbourhood freezes (62 epochs here), so ``adapt``
saves at most the epochs a restart needs beyond that; [S]'s own saving (12 s -> 3 s) comes from
delta. Restarting at delta = 0.004 loses reward ([S] Fig. 16, and
``experiments.team_adapt_restart``), adapting does not, so the headline compares the fast
adapting re-plan against the restart at the delta a restart needs. Kernels are warm (the
episode's own plans compiled them).

    python -m experiments.bench.bench_team [--steps 100] [--repeats 3] [--seeds 0 1 2 3]

Prints per state the median wall time, epochs and planned reward of each; then, over the
states, ``default_replan_vs_restart_time`` (adapt / restart: summed times, and the median and
range of the per-state ratios), the same for the fast re-plan and the median of its planned
reward over the restart's, the simulated walking time a re-plan covers (15 m at 1 m/s), and
last ``replan_vs_restart_time=X``: the fast re-plans' summed wall time over the restarts' on the
same states (all seeds' states together), i.e. what re-planning costs over the episodes either way
(``experiments.team_adapt_restart`` measures the same ratio inside whole episodes). Single
states differ: late ones, with little budget left, have restarts that converge right at the
freeze floor (65 epochs), where no 43-epoch re-plan can cost less than about 0.66 of them.
"""

from __future__ import annotations

import argparse
import statistics
import time

import agents.team  # noqa: F401  (registers the pipeline region model)
from agents.som import Plan, Problem, SOMResult, freeze_epoch
from agents.team.planner_agent import SOMTeamAgent, TeamPlannerConfig
from envs.cli_types import positive_int
from envs.result_files import markdown_table
from envs.team import TeamConfig, TeamWorld

METHODS = ("restart", "adapt", "fast")


def replan_states(
    world: TeamWorld, agent: SOMTeamAgent, steps: int
) -> list[tuple[int, int, Problem, Plan]]:
    """Walk ``steps`` steps with ``agent``; before each of its re-plans, (step, the plan's index k,
    problem, the paths still ahead evaluated on it), exactly what the agent's re-plan starts
    from."""
    states = []
    for _ in range(steps):
        if agent.records and agent.due(world):
            problem = agent.problem(world)
            if problem is not None:
                previous = Plan.evaluate(problem, agent.remaining_paths(world))
                states.append((world.steps, len(agent.records), problem, previous))
        world.step(agent.act(world))
    return states


def time_state(
    problem: Problem, previous: Plan, k: int, seed: int, repeats: int
) -> dict[str, list[SOMResult]]:
    """The three re-plans of one state, ``repeats`` times each, interleaved; plan index ``k``
    seeds them as the agent would."""
    default = SOMTeamAgent(TeamPlannerConfig(seed=seed))
    fast = SOMTeamAgent(TeamPlannerConfig.fast_replan(seed=seed))
    sigma0 = default.config.sigma0
    runs = {
        "restart": lambda: default.som_planner(False, k).plan(problem),
        "adapt": lambda: default.som_planner(False, k).replan(problem, previous, sigma0),
        "fast": lambda: fast.som_planner(False, k).replan(problem, previous, sigma0),
    }
    out: dict[str, list[SOMResult]] = {m: [] for m in METHODS}
    for _ in range(repeats):
        for m in METHODS:
            out[m].append(runs[m]())
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--steps", type=positive_int, default=100, help="episode steps walked")
    ap.add_argument("--repeats", type=positive_int, default=3)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3], help="planner seeds")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    world = TeamWorld(TeamConfig())
    print(f"world built in {time.perf_counter() - t0:.1f}s: {len(world.truth)} parts")
    states = []
    for seed in args.seeds:
        world.reset()
        agent = SOMTeamAgent(TeamPlannerConfig(seed=seed))
        t0 = time.perf_counter()
        states += [(seed, *state) for state in replan_states(world, agent, args.steps)]
        print(
            f"seed {seed}: {args.steps} steps in {time.perf_counter() - t0:.1f}s, plans "
            + ", ".join(f"{r.wall_time:.2f}s/{r.epochs} epochs" for r in agent.records)
        )
    if not states:
        raise SystemExit(f"no re-plan within {args.steps} steps: use --steps >= 16")
    cfg = agent.config
    fast_cfg = TeamPlannerConfig.fast_replan()
    print(
        f"restart and adapt: sigma0 {cfg.sigma0:g}, delta {cfg.delta:g}, to convergence "
        f"(the neighbourhood freezes after {freeze_epoch(cfg.sigma0, cfg.delta)} epochs); fast: "
        f"sigma0 {fast_cfg.sigma0:g}, delta {fast_cfg.replan_delta:g}, stopped at epoch "
        f"{fast_cfg.replan_max_epochs}"
    )
    rows, reward_ratios = [], []
    for seed, step, k, problem, previous in states:
        res = time_state(problem, previous, k, seed, args.repeats)
        row: dict[str, object] = {
            "seed": seed,
            "step": step,
            "regions": problem.n_nodes,
            "ahead_reward": previous.reward,
        }
        for m in METHODS:
            row[f"{m}_s"] = statistics.median(r.wall_time for r in res[m])
            row[f"{m}_epochs"] = res[m][0].epochs
            row[f"{m}_reward"] = res[m][0].plan.reward
        rows.append(row)
        reward_ratios.append(res["fast"][0].plan.reward / max(res["restart"][0].plan.reward, 1e-9))
    print(markdown_table(rows))
    summed = {m: sum(float(r[f"{m}_s"]) for r in rows) for m in METHODS}
    for m, name in (("adapt", "default_replan"), ("fast", "fast_replan")):
        per_state = [float(r[f"{m}_s"]) / float(r["restart_s"]) for r in rows]
        print(
            f"{name}_vs_restart_time={summed[m] / summed['restart']:.3f} (summed over the "
            f"{len(rows)} states; per state median {statistics.median(per_state):.3f}, "
            f"{min(per_state):.3f}-{max(per_state):.3f})"
        )
    for seed in args.seeds:
        mine = [r for r in rows if r["seed"] == seed]
        fast, restart = (sum(float(r[f"{m}_s"]) for r in mine) for m in ("fast", "restart"))
        print(
            f"seed {seed}: fast / restart summed over its {len(mine)} states {fast / restart:.3f}"
        )
    print(f"fast_replan_reward_vs_restart={statistics.median(reward_ratios):.3f} (median)")
    walk = cfg.replan_every * world.config.step
    fast_s = summed["fast"] / len(rows)
    print(
        f"simulated travel per re-plan: {walk:g} m = {walk:g} s at 1 m/s; fast re-plan "
        f"{fast_s:.3f}s on average = {fast_s / walk:.4f} of it"
    )
    print(f"replan_vs_restart_time={summed['fast'] / summed['restart']:.3f}")


if __name__ == "__main__":
    main()
