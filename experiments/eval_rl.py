"""Evaluate saved RL models through the scheduler harness, next to the other schedulers.

    python -m experiments.eval_rl --models results/train_rl/ppo_LadderScan_seed0 \\
        results/train_rl/maskable_ppo_LadderScan_seed0 --seeds 10
    python -m experiments.eval_rl --models ppo_LadderScan      # a model shipped in agents/rl/models
    python -m experiments.eval_rl --models DIR --quick          # 40 steps, 2 seeds

Each model runs as its algorithm's scheduler (``rl``, :class:`agents.rl.RLPolicyScheduler`; for
``ppo_hybrid`` ``learned``, which computes the calibrated features) on the scene and
environment settings it was trained with (``--scenes``: on those scenes, with the trained
settings less a procedural environment's scene arguments), with the same seeds (0, 1, …) and
metrics as the ``--agents`` it is compared with. The output folder (default
``results/compare_schedulers_rl[_quick]``) has the layout of ``experiments.compare_schedulers``:
``runs/*.json`` (resumable), ``summary.csv``, ``curves.csv``, ``curves_step.png``,
``curves_time.png``, ``summary.md``, plus ``eval_rl.json`` (models, labels, settings) and
``training_curves.png`` when the models are training runs.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from agents.rl.algorithms import ALGORITHMS
from agents.rl.common.config import env_config
from agents.rl.common.plots import plot_training
from agents.rl.common.policy import read_run_config, resolve_model_folder
from envs.result_files import results_dir, write_text
from experiments.backends import BACKENDS
from experiments.compare_schedulers import QUICK, run
from experiments.harness import AgentSpec
from experiments.scheduling_common import SCENE_HELP, SceneTarget, scene_targets

DEFAULT_AGENTS = ("ours", "round_robin", "random")


def model_agents(
    models: Sequence[str], labels: Sequence[str] | None
) -> tuple[list[AgentSpec], str, dict[str, Any]]:
    """AgentSpecs of the models, their common env id and env settings."""
    folders = [resolve_model_folder(m) for m in models]
    configs = [read_run_config(f) for f in folders]
    if labels is not None and len(labels) != len(folders):
        raise ValueError(f"{len(labels)} labels for {len(folders)} models")
    env_ids = {c.env_id for c in configs}
    settings = {json.dumps(c.env_kwargs, sort_keys=True) for c in configs}
    if len(env_ids) > 1 or len(settings) > 1:
        raise ValueError(
            f"models were trained on different envs or settings: {env_ids}, {settings}"
        )
    names = list(labels) if labels is not None else [c.algo for c in configs]
    if len(set(names)) < len(names):
        names = [f.name for f in folders]
    agents = [
        AgentSpec(n, ALGORITHMS[c.algo].scheduler, {"model": str(f)})
        for n, f, c in zip(names, folders, configs, strict=True)
    ]
    return agents, configs[0].env_id, dict(configs[0].env_kwargs)


def main(argv: Sequence[str] | None = None) -> list[dict[str, Any]]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", required=True, help="run/model folders or names")
    parser.add_argument("--labels", nargs="+", default=None, help="table labels (default: algo)")
    parser.add_argument(
        "--agents", nargs="*", default=list(DEFAULT_AGENTS), help="schedulers to compare"
    )
    parser.add_argument("--seeds", type=int, default=10, help="number of seeds (0, 1, ...)")
    parser.add_argument("--episode-length", type=int, default=None, help="default: as trained")
    parser.add_argument(
        "--sampled",
        action="store_true",
        help="also run each model with sampled actions (label <label>_sampled; torch seeded "
        "from the episode seed)",
    )
    parser.add_argument(
        "--scenes",
        nargs="+",
        default=None,
        metavar="SCENE",
        help=f"{SCENE_HELP}; default: the scene the models were trained on",
    )
    parser.add_argument("--quick", action="store_true", help="40 steps, 2 seeds")
    parser.add_argument("--backend", choices=BACKENDS, default="local")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    rl_agents, env_id, env_kwargs = model_agents(args.models, args.labels)
    if args.scenes is None:
        scenes = [SceneTarget(env_id)]
    else:
        scenes = scene_targets(args.scenes, parser)
        env_kwargs = env_config(env_kwargs)  # no family / split of the training scenes
        env_kwargs.pop("scene", None)  # each target names its own
    if args.sampled:
        rl_agents += [
            AgentSpec(f"{a.label}_sampled", a.scheduler, {**a.settings, "deterministic": False})
            for a in rl_agents
        ]
    seeds = args.seeds
    if args.episode_length is not None:
        env_kwargs["episode_length"] = args.episode_length
    if args.quick:
        env_kwargs["episode_length"] = QUICK["episode_length"]
        seeds = min(seeds, QUICK["seeds"])
    out = args.out or results_dir("compare_schedulers_rl" + ("_quick" if args.quick else ""))
    agents = rl_agents + [AgentSpec(name, name) for name in args.agents]
    write_text(
        out / "eval_rl.json",
        json.dumps(
            {
                "models": {a.label: dict(a.settings) for a in rl_agents},
                "agents": list(args.agents),
                "env_id": env_id,
                "scenes": [{"env_id": t.env_id, **t.env_kwargs} for t in scenes],
                "env_kwargs": env_kwargs,
                "seeds": list(range(seeds)),
            },
            indent=2,
        ),
    )
    rows = run(agents, scenes, range(seeds), env_kwargs, out, args.backend)
    runs = list(
        dict.fromkeys(
            Path(a.settings["model"])
            for a in rl_agents
            if (Path(a.settings["model"]) / "evaluations.csv").exists()
        )
    )
    if runs:
        plot_training(runs, out / "training_curves.png")
    return rows


if __name__ == "__main__":
    main()
