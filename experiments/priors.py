"""Orientation priors for camera sampling: uniform vs ground vs bottom-front ([P] Fig. 17).

    python -m experiments.priors                 # LadderScan + StairClimb, M = 5, 5 seeds
    python -m experiments.priors --quick         # 30 steps, 2 seeds, half resolution

Ours ([P] Alg. 2) sampling M = 5 of the K cameras per step with A-ExpJ, weighted by each
orientation prior (GMM over directions in the base frame, eqs. 15–17), and with equal weights
(``none``) as a reference; round-robin for scale. With M = 5 the prior decides which cameras
are even considered, so a prior that matches the scene should gain more per step. Writes
``results/priors/``.
"""

from __future__ import annotations

from collections.abc import Sequence

from agents.sampling import PRIOR_NAMES
from envs.cli_types import positive_int
from experiments.harness import AgentSpec
from experiments.scheduling_common import (
    Condition,
    add_scenes_option,
    parser,
    resolve,
    run_conditions,
    scene_targets,
    write_report,
)
from experiments.scheduling_plots import plot_bars

SCENES = ("LadderScan", "StairClimb")
COLUMNS = (
    "agent",
    "scene",
    "seeds",
    "entropy_reduction_per_step",
    "entropy_reduction_per_step_std",
    "sc_per_step",
    "sc_per_step_std",
    "planning_time_per_step",
)


def conditions(m: int) -> list[Condition]:
    """Ours with each prior (and equal weights) at M = ``m``, plus round-robin."""
    agents = [
        Condition(
            AgentSpec(
                f"ours_{prior or 'none'}_M{m}", "ours", {"prior": prior, "n_sampled_cameras": m}
            ),
            params={"prior": prior or "none", "M": m},
        )
        for prior in (*PRIOR_NAMES, None)
    ]
    return [*agents, Condition(AgentSpec("round_robin", "round_robin"), params={"prior": "-"})]


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=5, episode_length=100, quick_length=30)
    add_scenes_option(p, default=list(SCENES))
    p.add_argument("--m", type=positive_int, default=5, help="cameras sampled per step (M)")
    p.add_argument("--time-mode", choices=("fixed", "compute"), default="fixed")
    args = p.parse_args(argv)
    env_kwargs, seeds, out = resolve(args, "priors")
    env_kwargs["time_mode"] = args.time_mode
    scenes = scene_targets(args.scenes, p)
    _, rows = run_conditions(conditions(args.m), scenes, seeds, env_kwargs, out, args.backend)
    plot_bars(rows, ["entropy_reduction_per_step", "sc_per_step"], out / "bars.png")
    write_report(
        out,
        f"Orientation priors (M = {args.m})",
        "Ours with the uniform, ground-biased and bottom-front-biased orientation priors "
        "([P] Fig. 16) and with equal sampling weights (`none`); round-robin for scale.",
        rows,
        COLUMNS,
        env_kwargs,
        seeds,
    )


if __name__ == "__main__":
    main()
