"""Save a short animation of a scheduling episode (occupied voxels, robot, active frusta).

    python -m experiments.render_episode --env ManySensor/LadderScan-v0 --steps 30
        [--k-max 1] [--seed 0] [--design DESIGN.json] [--out results/render_episode/LadderScan.gif]
    python -m experiments.render_episode --scene my_scene.json   # results/.../<its name>.gif

Cameras are chosen round-robin (K_max per step). Writes a GIF (Pillow) frame per step.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np
from PIL import Image

import envs  # registers the environments
from envs.atomic_files import atomic_path
from envs.cli_types import existing_file, non_negative_int, positive_int
from envs.result_files import results_dir
from experiments.scheduling_common import SceneTarget, scene_targets


def record(
    scene: SceneTarget, steps: int, k_max: int, seed: int, out: Path, design: Path | None = None
) -> Path:
    """Render ``steps`` round-robin steps of ``scene`` (``design``: default the shipped one)."""
    extra = {} if design is None else {"design": str(design.resolve())}
    env = gym.make(
        scene.env_id,
        render_mode="rgb_array",
        k_max=k_max,
        episode_length=steps,
        **scene.env_kwargs,
        **extra,
    )
    try:
        env.reset(seed=seed)
        n = env.unwrapped.n_cameras
        frames = []
        for t in range(steps):
            action = np.zeros(n, dtype=np.int8)
            action[[(t * k_max + i) % n for i in range(k_max)]] = 1
            env.step(action)
            frames.append(Image.fromarray(env.render()))
    finally:
        env.close()
    with atomic_path(out, suffix=".gif") as tmp:
        frames[0].save(
            tmp, format="GIF", save_all=True, append_images=frames[1:], duration=150, loop=0
        )
    return out


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    env_ids = [f"ManySensor/{name}-v0" for name in envs.SCHEDULING_SCENES]
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--env", default="ManySensor/LadderScan-v0", choices=env_ids)
    which.add_argument("--scene", help="a scene file (*.json) instead of a registered env")
    parser.add_argument("--steps", type=positive_int, default=30)
    parser.add_argument("--k-max", type=positive_int, default=1)
    parser.add_argument("--seed", type=non_negative_int, default=0)
    parser.add_argument("--design", type=existing_file, help="design file (default: shipped)")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.out is not None and args.out.suffix.lower() != ".gif":
        parser.error(f"--out: the episode is written as a GIF, so it must end in .gif: {args.out}")
    if args.scene is None:
        scene = SceneTarget(args.env)
        name = args.env.split("/")[-1].split("-")[0]
    else:
        if not args.scene.endswith(".json"):
            parser.error(f"--scene must be a scene file (*.json), got {args.scene!r}")
        (scene,) = scene_targets([args.scene], parser)
        name = scene.label  # the scene's own name
    out = args.out or results_dir("render_episode") / f"{name}.gif"
    print(f"wrote {record(scene, args.steps, args.k_max, args.seed, out, args.design)}")


if __name__ == "__main__":
    main()
