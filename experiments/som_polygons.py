"""[S] Fig. 6c-d: SOM over polygonal viewpoint regions vs SOM over one interior point per region
(plans scored against the polygons), over the number of nodes and the mean polygon size.

    python -m experiments.som_polygons [--quick] [--n-envs 100] [--backend ray]
"""

from __future__ import annotations

from agents.som.baselines import plan_centroid
from agents.som.generator import EnvConfig
from experiments.som_common import Sweep, run_comparison
from experiments.som_joint_vs_sequential import joint


def nodes_env(n_nodes: float) -> EnvConfig:
    return EnvConfig(n_nodes=int(n_nodes))


def size_env(mean_radius: float) -> EnvConfig:
    return EnvConfig.with_mean_radius(mean_radius)


SWEEPS = [
    Sweep("n_nodes", "number of nodes", (20, 40, 80, 120, 160), (20, 80, 160), nodes_env),
    Sweep(
        "polygon_size",
        "mean polygon size (centre-vertex distance)",
        (10, 20, 40, 80, 120),
        (10, 40, 120),
        size_env,
    ),
]


def main(argv: list[str] | None = None) -> dict[str, list[dict]]:
    return run_comparison(
        "som_polygons",
        "Polygons vs centroids ([S] Fig. 6c-d)",
        __doc__,
        SWEEPS,
        {"polygons": joint, "centroids": plan_centroid},
        argv,
    )


if __name__ == "__main__":
    main()
