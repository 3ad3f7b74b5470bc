"""Train an RL scheduler on a sensor-scheduling scene.

    python -m experiments.train_rl --algo ppo --env ManySensor/LadderScan-v0
    python -m experiments.train_rl --algo maskable_ppo --env ManySensor/LadderScan-v0 --seed 1
    python -m experiments.train_rl --algo ppo --env ManySensor/LadderScan-v0 --set n_steps=200 \\
        --set "env_kwargs={image_scale: 0.5, resolution: 0.1}"
    python -m experiments.train_rl --algo ppo --env ManySensor/Scene-v0 --scene my_scene.json \\
        --design my_robot_design.json
    python -m experiments.train_rl --out results/train_rl/ppo_LadderScan_seed0 --resume

Hyperparameters come from ``agents/rl/hyperparams/<algo>.yaml`` (entry ``--env``), or
``--hyperparams FILE``, with ``--set key=value`` overrides (YAML values); ``--design`` and
``--scene`` add those keys to ``env_kwargs`` (the model is tied to them: evaluate it on the
same ones). The run folder (default ``results/train_rl/<algo>_<Scene>_seed<seed>``) receives
the exact config, logs, TensorBoard events, checkpoints, the model and ``training_curve.png``.
``--resume`` continues a killed run from its last checkpoint with the config stored in the
folder.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from agents.rl.algorithms import ALGORITHMS
from agents.rl.common.config import load_hyperparams, parse_override
from agents.rl.common.policy import read_run_config
from agents.rl.common.trainer import periods, train
from envs.cli_types import existing_file
from envs.result_files import RESULTS_ROOT


def default_run_dir(algo: str, env_id: str, seed: int) -> Path:
    scene = env_id.split("/")[-1].removesuffix("-v0")
    return RESULTS_ROOT / "train_rl" / f"{algo}_{scene}_seed{seed}"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", choices=sorted(ALGORITHMS))
    parser.add_argument("--env", default="ManySensor/LadderScan-v0")
    parser.add_argument("--seed", type=int, default=None, help="overrides the YAML seed")
    parser.add_argument("--n-timesteps", type=int, default=None, help="overrides n_timesteps")
    parser.add_argument("--hyperparams", type=Path, default=None, help="YAML file")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--design", type=existing_file, default=None, help="design file")
    parser.add_argument("--scene", type=existing_file, default=None, help="scene file")
    parser.add_argument("--out", type=Path, default=None, help="run folder")
    parser.add_argument("--resume", action="store_true", help="continue from the last checkpoint")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--verbose", action="store_true", help="print SB3's log tables")
    args = parser.parse_args(argv)
    if args.resume:
        if args.out is None:
            if args.algo is None or args.seed is None:
                parser.error("--resume needs --out, or --algo, --env and --seed")
            args.out = default_run_dir(args.algo, args.env, args.seed)
        if args.set or args.hyperparams or args.n_timesteps or args.design or args.scene:
            parser.error("--resume uses the config stored in the run folder; drop the overrides")
        config = read_run_config(args.out)
    else:
        if args.algo is None:
            parser.error("--algo is required")
        overrides = dict(parse_override(item) for item in args.set)
        if args.seed is not None:
            overrides["seed"] = args.seed
        if args.n_timesteps is not None:
            overrides["n_timesteps"] = args.n_timesteps
        config = load_hyperparams(args.algo, args.env, args.hyperparams, overrides)
        files = {"design": args.design, "scene": args.scene}
        if any(files.values()):  # added to the entry's env_kwargs, not replacing them
            chosen = {key: str(path) for key, path in files.items() if path is not None}
            overrides["env_kwargs"] = {**config.env_kwargs, **chosen}
            config = load_hyperparams(args.algo, args.env, args.hyperparams, overrides)
        args.out = args.out or default_run_dir(config.algo, config.env_id, config.seed)
    schedule = periods(config)
    print(
        f"{config.algo} on {config.env_id}, seed {config.seed}: {config.n_timesteps} steps, "
        f"{config.n_envs} envs; evaluation every {schedule['eval_every']} steps, checkpoint every "
        f"{schedule['checkpoint_every']} steps → {args.out}"
    )
    train(config, args.out, resume=args.resume, progress=not args.no_progress, verbose=args.verbose)
    print(f"model saved to {args.out / 'model.zip'}; curve {args.out / 'training_curve.png'}")


if __name__ == "__main__":
    main()
