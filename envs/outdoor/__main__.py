"""Regenerate the shipped outdoor scenes: ``python -m envs.outdoor [--seed 7]``.

``outdoor_high`` has 18 objects; ``outdoor_medium`` and ``outdoor_low`` are its first 15 and 12
objects, so the three clutter levels are variations of one scene, as in [S] §6.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from envs.outdoor.scene import generate_scene

CLUTTER = {"outdoor_low": 12, "outdoor_medium": 15, "outdoor_high": 18}
DEFAULT_SEED = 7


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m envs.outdoor", description=__doc__)
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent)
    a = ap.parse_args(argv)
    full = generate_scene(max(CLUTTER.values()), a.seed, name="outdoor_high")
    for name, n in CLUTTER.items():
        scene = full.subset(n, name) if n < len(full.objects) else full
        path = scene.save(a.out / f"{name}.json")
        print(f"{path}: {n} objects, {len(scene.survey)} survey waypoints")


if __name__ == "__main__":
    main()
