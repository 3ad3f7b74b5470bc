"""Limb IK benchmark: our damped least squares (envs.motion.ik) against
``pybullet.calculateInverseKinematics``, same targets, same run.

Run ``python -m experiments.bench.bench_ik [--targets N] [--seed S]``. For each pybullet_data
quadruped (aliengo, laikago, mini_cheetah; loaded from the installed package) and each limb,
targets are the end-effector link origin at random joint angles (uniform in +-1 rad, clamped to the
URDF limits) with a random base pose; both solvers start from the zero posture. A solve succeeds
when forward kinematics of its answer puts the link origin within 1 mm of the target and no joint
leaves its limits. PyBullet is given the limits (null-space form), 100 iterations and a 1e-4 m
residual threshold, called once and 20 times in a row (each call from the previous answer). The
last line is ``ik_dls_vs_pybullet_success=X``: our success rate over one PyBullet call's.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pybullet

from envs.motion.ik import LimbIK
from envs.robot import Robot
from envs.robots.description import Limb

ROBOTS = {
    "aliengo": ("aliengo/aliengo.urdf", ("FR", "FL", "RR", "RL"), "{L}_{j}_joint", "{L}_toe"),
    "laikago": ("laikago/laikago_toes.urdf", ("FR", "FL", "RR", "RL"), None, "toe{L}"),
    "mini_cheetah": ("mini_cheetah/mini_cheetah.urdf", ("fr", "fl", "hr", "hl"), None, "toe_{L}"),
}
TOLERANCE = 1e-3


def _limbs(robot: Robot, legs: tuple[str, ...], foot: str) -> list[Limb]:
    """Each leg's movable joints from the root to its foot link (URDF order)."""
    limbs = []
    for leg in legs:
        joints = tuple(
            j for j in robot.joint_names if f"_{leg}" in j.lower() or j.startswith(f"{leg}_")
        )
        limbs.append(Limb(leg, joints, foot.format(L=leg), (0.0, 0.0, 0.0)))
    return limbs


def _pybullet_solve(
    robot: Robot, chain, target: np.ndarray, seed: np.ndarray, calls: int
) -> np.ndarray:
    """PyBullet's IK called ``calls`` times, each from the previous answer (one call does not
    converge on these floating-base robots: its iterations do not move the joints it starts
    from)."""
    client, body = robot.physics_client, robot.body_id
    lower = np.array([robot.joint_limits[j][0] for j in robot.joint_names])
    upper = np.array([robot.joint_limits[j][1] for j in robot.joint_names])
    lower, upper = (
        np.where(np.isfinite(lower), lower, -2 * np.pi),
        np.where(np.isfinite(upper), upper, 2 * np.pi),
    )
    link = robot.link_index(chain.end_effector) - 1
    robot.set_configuration(joint_angles=seed)
    for _ in range(calls):
        answer = pybullet.calculateInverseKinematics(
            body,
            link,
            target.tolist(),
            lowerLimits=lower.tolist(),
            upperLimits=upper.tolist(),
            jointRanges=(upper - lower).tolist(),
            restPoses=seed.tolist(),
            maxNumIterations=100,
            residualThreshold=1e-4,
            physicsClientId=client,
        )
        robot.set_configuration(joint_angles=answer)
    return np.asarray(answer, dtype=np.float64)


def run(name: str, targets: int, rng: np.random.Generator) -> dict[str, float]:
    import pybullet_data

    urdf, legs, _, foot = ROBOTS[name]
    with Robot(f"{pybullet_data.getDataPath()}/{urdf}") as robot:
        solver = LimbIK(robot, _limbs(robot, legs, foot))
        n = len(robot.joint_names)
        counts = {"dls": 0, "pybullet": 0, "pybullet_x20": 0}
        seconds = dict.fromkeys(counts, 0.0)
        for _ in range(targets):
            truth = solver.clamp(rng.uniform(-1.0, 1.0, n))
            quaternion = rng.normal(size=4)
            quaternion /= np.linalg.norm(quaternion)
            position = rng.uniform(-0.5, 0.5, 3)
            robot.set_configuration(position, quaternion, truth)
            goal = solver.contact_positions()
            for limb, chain in solver.chains.items():
                start = time.perf_counter()
                result = solver.solve(position, quaternion, {limb: goal[limb]}, np.zeros(n), False)
                seconds["dls"] += time.perf_counter() - start
                counts["dls"] += result.reached
                for key, calls in (("pybullet", 1), ("pybullet_x20", 20)):
                    robot.set_configuration(position, quaternion, np.zeros(n))
                    start = time.perf_counter()
                    answer = _pybullet_solve(robot, chain, goal[limb], np.zeros(n), calls)
                    seconds[key] += time.perf_counter() - start
                    inside = np.array_equal(solver.clamp(answer), answer)
                    robot.set_configuration(joint_angles=answer)
                    error = np.linalg.norm(chain.contact_position(robot) - goal[limb])
                    counts[key] += inside and error <= TOLERANCE
        solves = targets * len(solver.chains)
    return {f"{k}_success": v / solves for k, v in counts.items()} | {
        f"{k}_ms": 1000 * v / solves for k, v in seconds.items()
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--targets", type=int, default=100, help="random poses per robot")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    totals = {"dls": [], "pybullet": []}
    for name in ROBOTS:
        row = run(name, args.targets, rng)
        print(name + ": " + ", ".join(f"{k}={v:.3f}" for k, v in row.items()))
        totals["dls"].append(row["dls_success"])
        totals["pybullet"].append(row["pybullet_success"])
    dls, bullet = np.mean(totals["dls"]), np.mean(totals["pybullet"])
    print(f"mean success: dls {dls:.3f}, pybullet {bullet:.3f}")
    print(f"ik_dls_vs_pybullet_success={dls / max(bullet, 1e-9):.2f}")


if __name__ == "__main__":
    main()
