"""Task files: the shipped robot's, or any described robot's (run this module to write them).

Without ``--robot`` this rewrites the shipped tasks with the shipped robot's analytic generator
(:mod:`placement.motion`); the stored files and the placement results computed from them stay
exactly as they are, which regenerating them by numerical IK would not (it picks other joint
angles for the 7-joint limbs). With ``--robot robot.yaml`` the tasks come from
:mod:`placement.robot_tasks` (IK and the gait generator of :mod:`envs.motion`) for that robot.

Optimisation tasks ([P] Fig. 2): ``wheeled`` (1 configuration), ``manipulation`` (2),
``crawl`` (2, a cycle in which the diagonal pairs step in turn), ``ladder`` (5). Evaluation tasks:
``manipulation_long`` (34), ``crawl_long`` (200), ``quadruped_plane`` (35), ``quadruped_stairs``
(118), ``quadruped_step`` (41), ``biped_to_quadruped`` (14). Walking tasks are a static walk
(one leg at a time, a mid-swing configuration between stances); the base follows the mean of the
soles and pitches with the terrain.

    python -m placement.task_library      # writes placement/tasks/*.json
    python -m placement.task_library --robot aliengo.yaml --out tasks/aliengo [--tasks crawl]
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from envs.assets.warec_like import LIMBS
from envs.motion.model import MotionModel
from envs.robot import POSTURES, Robot
from envs.robots.description import load_description
from placement.motion import Stance, sole_offsets, solve_stance, swing_point
from placement.robot_tasks import build_robot_tasks
from placement.tasks import TASK_DIR, Task, save_task

WALK_ORDER = ("RL", "FL", "RR", "FR")
ALL_CONTACT = dict.fromkeys(LIMBS, True)
Terrain = Callable[[float], float]


def _flat(_: float) -> float:
    return 0.0


def stairs(start: float = 0.5, rise: float = 0.12, run: float = 0.3, steps: int = 6) -> Terrain:
    """Terrain height (m) of a staircase starting at world x = ``start``."""
    return lambda x: rise * float(np.clip(math.floor((x - start) / run) + 1, 0, steps))


def single_step(at: float = 0.6, height: float = 0.2) -> Terrain:
    """Terrain height (m) of one tall step at world x = ``at``."""
    return lambda x: height if x >= at else 0.0


def _stance(
    soles: dict[str, NDArray], contacts: dict[str, bool], height: float, follow_slope: bool
) -> Stance:
    """Stance with the base ``height`` above the soles' mean, pitched with the front-rear slope."""
    points = np.array([soles[limb] for limb in LIMBS])
    front = points[:2].mean(axis=0)
    rear = points[2:].mean(axis=0)
    pitch = -math.atan2(front[2] - rear[2], front[0] - rear[0]) if follow_slope else 0.0
    base = points.mean(axis=0) + Rotation.from_euler("xyz", (0, pitch, 0)).apply((0, 0, height))
    return Stance(tuple(base), (0.0, pitch, 0.0), {k: tuple(v) for k, v in soles.items()}, contacts)


def walk(
    robot: Robot,
    posture: str,
    terrain: Terrain,
    stride: float,
    clearance: float,
    crouch: float = 0.0,
    tuck: float = 0.0,
) -> Iterator[Stance]:
    """Endless static walk: initial stance, then per leg a mid-swing and a touch-down stance.

    Soles start ``tuck`` (m) closer to the hips (fore-aft) than at the posture and the base runs
    ``crouch`` (m) lower than the posture's height, so the legs keep reach for stride and terrain.
    """
    offsets = sole_offsets(robot, posture)
    height = POSTURES[posture].base_height - crouch
    soles = {}
    for limb in LIMBS:
        sole = offsets[limb] * np.array([1.0, 1.0, 0.0])
        sole[0] -= np.sign(sole[0]) * tuck
        soles[limb] = sole
    for limb in LIMBS:
        soles[limb][2] = terrain(soles[limb][0])
    yield _stance(soles, ALL_CONTACT, height, True)
    while True:
        for limb in WALK_ORDER:
            landing = soles[limb] + np.array([stride, 0.0, 0.0])
            landing[2] = terrain(landing[0])
            swinging = dict(soles) | {limb: swing_point(soles[limb], landing, clearance)}
            yield _stance(swinging, ALL_CONTACT | {limb: False}, height, True)
            soles[limb] = landing
            yield _stance(dict(soles), ALL_CONTACT, height, True)


def _take(stances: Iterator[Stance], count: int) -> list[Stance]:
    return [next(stances) for _ in range(count)]


def _stand_soles(robot: Robot, posture: str = "stand") -> dict[str, NDArray]:
    offsets = sole_offsets(robot, posture)
    return {
        limb: offsets[limb] + np.array([0.0, 0.0, POSTURES[posture].base_height]) for limb in LIMBS
    }


def wheeled(robot: Robot) -> list[Stance]:
    """Wheeled driving: one low stance with the feet (wheels) on the ground."""
    return [_stance(_stand_soles(robot), ALL_CONTACT, 0.36, False)]


def manipulation(robot: Robot, waypoints: int = 0) -> list[Stance]:
    """Standing; FL lifts to work in front (``waypoints`` > 0: it traces a circle, then FR)."""
    soles = _stand_soles(robot)
    base = (0.0, 0.0, POSTURES["stand"].base_height)
    stand = Stance(base, (0.0, 0.0, 0.0), soles, ALL_CONTACT)
    if waypoints == 0:
        return [stand, _working(stand, "FL", np.array([0.85, 0.28, 0.45]))]
    out = []
    for limb, side in (("FL", 1.0), ("FR", -1.0)):
        out.append(stand)
        for angle in np.linspace(0, 2 * np.pi, waypoints, endpoint=False):
            target = np.array([0.85, side * (0.25 + 0.12 * math.cos(angle)), 0.45])
            target[2] += 0.12 * math.sin(angle)
            out.append(_working(stand, limb, target))
    return out


def _working(stand: Stance, limb: str, target: NDArray) -> Stance:
    """``stand`` with ``limb`` lifted off to ``target``, its foot pointing forward."""
    soles = dict(stand.soles) | {limb: tuple(target)}
    contacts = ALL_CONTACT | {limb: False}
    return Stance(stand.base_position, stand.base_rpy, soles, contacts, {limb: (1.0, 0.0, 0.0)})


def crawl(robot: Robot, stride: float = 0.2) -> list[Stance]:
    """Low crawl, two stances of a cycle: the FL-RR pair leads, then the FR-RL pair."""
    soles = _stand_soles(robot, "crawl")
    height = POSTURES["crawl"].base_height
    lead = {"FL": 1, "RR": 1, "FR": -1, "RL": -1}
    first = {k: v + np.array([lead[k] * stride / 4, 0, 0]) for k, v in soles.items()}
    # The trailing pair steps a full stride; the next cycle starts one stride further on.
    second = {k: v + np.array([stride if lead[k] < 0 else 0.0, 0, 0]) for k, v in first.items()}
    return [_stance(first, ALL_CONTACT, height, False), _stance(second, ALL_CONTACT, height, False)]


def ladder(robot: Robot, rung: float = 0.3) -> list[Stance]:
    """Ladder climbing, trunk vertical with the belly to the ladder; one limb up a rung per step."""
    offsets = sole_offsets(robot, "stand")
    upright = Rotation.from_euler("xyz", (0, -math.pi / 2, 0))
    base = np.array([0.0, 0.0, 1.2])
    soles = {}
    for limb in LIMBS:
        point = base + upright.apply(offsets[limb])
        point[2] = rung * round(point[2] / rung)
        soles[limb] = point
    press = dict.fromkeys(LIMBS, (1.0, 0.0, 0.0))
    out = []
    for mover in (None, "RL", "RR", "FL", "FR"):
        if mover is not None:
            soles = soles | {mover: soles[mover] + np.array([0.0, 0.0, rung])}
        centre = np.mean([soles[limb] for limb in LIMBS], axis=0)
        position = (base[0], 0.0, centre[2])
        out.append(Stance(position, (0.0, -math.pi / 2, 0.0), dict(soles), ALL_CONTACT, press))
    return out


def biped_to_quadruped(robot: Robot, count: int = 14, start_pitch: float = -1.2) -> list[Stance]:
    """Standing on the rear legs, trunk raised, down to the quadruped stance; FL, FR land last."""
    final = _stand_soles(robot)
    height = POSTURES["stand"].base_height
    hip = np.array([-0.2729, 0.0, height])  # rear hip row in the final stance (world)
    out = []
    lowering = count - 2
    for i in range(lowering):
        s = i / (lowering - 1)
        pitch = (1 - s) * start_pitch
        rear_hip = hip + (1 - s) * np.array([-0.35, 0.0, 0.25])
        rotation = Rotation.from_euler("xyz", (0, pitch, 0))
        base = rear_hip + rotation.apply((0.2729, 0, 0))
        soles = dict(final)
        for limb in ("FL", "FR"):
            soles[limb] = base + rotation.apply(
                final[limb] - np.array([0, 0, height]) + (0, 0, 0.12)
            )
        contacts = ALL_CONTACT | {"FL": False, "FR": False}
        press = {"FL": tuple(rotation.apply((0, 0, -1))), "FR": tuple(rotation.apply((0, 0, -1)))}
        out.append(Stance(tuple(base), (0.0, pitch, 0.0), soles, contacts, press))
    last = out[-1]
    out.append(
        Stance(
            last.base_position,
            last.base_rpy,
            dict(last.soles) | {"FL": tuple(final["FL"])},
            ALL_CONTACT | {"FR": False},
        )
    )
    out.append(_stance(final, ALL_CONTACT, height, False))
    return out


def build_tasks(robot: Robot) -> list[Task]:
    """All shipped tasks, solved to configurations for ``robot`` (the shipped robot)."""

    def stand_walk(terrain: Terrain, count: int) -> list[Stance]:
        return _take(walk(robot, "stand", terrain, 0.15, 0.1, crouch=0.05, tuck=0.2), count)

    specs = {
        "wheeled": (wheeled(robot), False, (0, 0, 0)),
        "manipulation": (manipulation(robot), False, (0, 0, 0)),
        "crawl": (crawl(robot), True, (0.2, 0, 0)),
        "ladder": (ladder(robot), False, (0, 0, 0)),
        "manipulation_long": (manipulation(robot, 16), False, (0, 0, 0)),
        "crawl_long": (_take(walk(robot, "crawl", _flat, 0.15, 0.08), 200), False, (0, 0, 0)),
        "quadruped_plane": (stand_walk(_flat, 35), False, (0, 0, 0)),
        "quadruped_stairs": (stand_walk(stairs(), 118), False, (0, 0, 0)),
        "quadruped_step": (stand_walk(single_step(), 41), False, (0, 0, 0)),
        "biped_to_quadruped": (biped_to_quadruped(robot), False, (0, 0, 0)),
    }
    tasks = []
    for name, (stances, cycle, shift) in specs.items():
        try:
            configurations = tuple(solve_stance(robot, s) for s in stances)
        except ValueError as exc:
            raise ValueError(f"task {name!r}: {exc}") from exc
        tasks.append(
            Task(
                name=name,
                robot=robot.name,
                joint_names=robot.joint_names,
                end_effectors=LIMBS,
                configurations=configurations,
                cycle=cycle,
                cycle_shift=tuple(float(v) for v in shift),
                metadata={"generator": "python -m placement.task_library"},
            )
        )
    return tasks


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m placement.task_library", description=__doc__)
    parser.add_argument("--robot", type=Path, help="robot description file (YAML or JSON)")
    parser.add_argument("--out", type=Path, help="folder for the task files (with --robot)")
    parser.add_argument("--tasks", nargs="+", help="task names (with --robot; default all)")
    args = parser.parse_args(argv)
    if args.robot is None:
        if args.out is not None or args.tasks is not None:
            parser.error("--out and --tasks need --robot (the shipped tasks go to placement/tasks)")
        with Robot() as robot:
            tasks, folder = build_tasks(robot), TASK_DIR
    else:
        if args.out is None:
            parser.error("--robot needs --out: the shipped tasks in placement/tasks stay as stored")
        try:
            model = MotionModel(load_description(args.robot))
        except (ValueError, FileNotFoundError) as exc:
            parser.error(str(exc))
        command = f"python -m placement.task_library --robot {args.robot}"
        try:
            tasks = build_robot_tasks(model, args.tasks, generator=command)
        except ValueError as exc:
            parser.error(str(exc))
        finally:
            model.close()
        folder = args.out
    for task in tasks:
        path = save_task(task, folder / f"{task.name}.json")
        print(f"{task.name}: {len(task.configurations)} configurations -> {path}")


if __name__ == "__main__":
    main()
