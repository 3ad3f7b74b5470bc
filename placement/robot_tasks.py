"""Placement tasks for any described legged robot, from its description by IK and the gait
generator (:mod:`envs.motion`); the counterpart of :mod:`placement.task_library`, which keeps
the shipped robot's analytic generator so its stored tasks and results stay as they are.

Optimisation tasks ([P] Fig. 2): ``wheeled`` (1 configuration: a low stance), ``manipulation``
(2: standing, then the front-left limb reaching forward and up), ``crawl`` (2, a cycle in which
the diagonal pairs step in turn, low), ``ladder`` (5: trunk vertical, feet on the rungs of a wall
in front of the belly, one limb up a rung per step). Evaluation tasks: ``manipulation_long``
(34: each front limb traces a circle), ``crawl_long`` (200), ``quadruped_plane`` (35),
``quadruped_stairs`` (118), ``quadruped_step`` (41): crawl walks sampled at the gait's events
(the start, then per swing its middle and its landing). ``biped_to_quadruped`` is not generated:
rearing up on two legs is specific to the shipped robot's reach and ankles.

Sizes scale with the robot: ``scale`` = stance height / the shipped robot's walking height
(0.36 m) multiplies strides, rungs, stairs and steps. Frames: world z up, metres, radians.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from envs.motion import terrain as terrains
from envs.motion.gait import GaitPlan, GaitSpec, generate
from envs.motion.ik import IKError
from envs.motion.model import MotionModel
from envs.motion.path import Path
from placement.tasks import Configuration, Task

SHIPPED_WALK_HEIGHT = 0.36  # m, the shipped robot's stance in its walking tasks
OPTIMISATION = ("wheeled", "manipulation", "crawl", "ladder")
EVALUATION = (
    "manipulation_long",
    "crawl_long",
    "quadruped_plane",
    "quadruped_stairs",
    "quadruped_step",
)
LEVEL = np.eye(3)


def _configuration(
    model: MotionModel,
    base: NDArray[np.float64],
    rotation: NDArray[np.float64],
    angles: NDArray[np.float64],
    contacts: Mapping[str, bool],
) -> Configuration:
    return Configuration(
        tuple(float(v) for v in base),
        tuple(float(v) for v in model.base_quaternion(rotation)),
        tuple(float(v) for v in angles),
        tuple(bool(contacts[limb]) for limb in model.limbs),
    )


def _front(model: MotionModel) -> tuple[str, str]:
    """(front-left, front-right) limb: the foremost foothold on each side."""
    xy = model.footholds
    left = max((k for k in model.limbs if xy[k][1] > 0), key=lambda k: xy[k][0])
    right = max((k for k in model.limbs if xy[k][1] <= 0), key=lambda k: xy[k][0])
    return left, right


def _ground(model: MotionModel, shift: Mapping[str, float] | None = None) -> dict[str, NDArray]:
    """Nominal footholds on z = 0, each moved ``shift[limb]`` m along x."""
    shift = shift or {}
    return {
        k: np.array([*model.footholds[k], 0.0]) + (shift.get(k, 0.0), 0, 0) for k in model.limbs
    }


def _stance(model: MotionModel, height: float, feet: Mapping[str, NDArray]) -> Configuration:
    base = np.array([*np.mean([f[:2] for f in feet.values()], axis=0), height])
    angles = model.pose(base, LEVEL, feet).joint_angles
    return _configuration(model, base, LEVEL, angles, dict.fromkeys(model.limbs, True))


def wheeled(model: MotionModel) -> list[Configuration]:
    """Wheeled driving: one low stance (0.9 of the stance height), the feet (wheels) down."""
    return [_stance(model, 0.9 * model.stance_height, _ground(model))]


def _reach(
    model: MotionModel, limb: str, base: NDArray, stand: Configuration, waypoints: int
) -> list[NDArray[np.float64]]:
    """Joint angles of ``limb`` working in front of and above its foothold ``foot``: at the
    farthest point ``foot + t (0.6 h, 0, 0.8 h)`` (t = 1, 0.9, ... 0.3; h the stance height) it
    reaches, or (``waypoints`` > 0) along the farthest circle around such a point it can trace
    (radius 0.15 t h, in the body's y-z plane); the other limbs stand as in ``stand``."""
    h = model.stance_height
    foot = _ground(model)[limb]
    for t in np.arange(1.0, 0.25, -0.1):
        centre = foot + t * np.array([0.6 * h, 0.0, 0.8 * h])
        angles = np.linspace(0, 2 * np.pi, waypoints, endpoint=False)
        targets = (
            [centre]
            if waypoints == 0
            else [centre + 0.15 * t * h * np.array([0.0, math.cos(a), math.sin(a)]) for a in angles]
        )
        try:
            seed, out = np.array(stand.joint_angles), []
            for target in targets:
                seed = model.pose(base, LEVEL, {limb: target}, seed).joint_angles
                out.append(seed)
            return out
        except IKError:
            continue
    raise IKError(f"limb {limb!r} cannot work above its foothold {np.round(foot, 3).tolist()}")


def manipulation(model: MotionModel, waypoints: int = 0) -> list[Configuration]:
    """Standing; the front-left limb lifts to work in front and up (``waypoints`` > 0: each
    front limb in turn traces a circle of that many points around its working point)."""
    h = model.stance_height
    base = np.array([0.0, 0.0, h])
    stand = _stance(model, h, _ground(model))
    out = []
    for limb in _front(model)[: 1 if waypoints == 0 else 2]:
        lifted = dict.fromkeys(model.limbs, True) | {limb: False}
        out.append(stand)
        for angles in _reach(model, limb, base, stand, waypoints):
            out.append(_configuration(model, base, LEVEL, angles, lifted))
    return out


def crawl(model: MotionModel, stride: float) -> list[Configuration]:
    """Low crawl (0.65 of the stance height), two stances of a cycle: the pair of diagonals
    holding the front-left limb leads by a quarter stride, then the other pair steps a stride."""
    front_left = _front(model)[0]
    xy = model.footholds
    same = np.sign(xy[front_left][0] * xy[front_left][1])
    lead = {k: 1.0 if np.sign(xy[k][0] * xy[k][1]) == same else -1.0 for k in model.limbs}
    first = _ground(model, {k: lead[k] * stride / 4 for k in model.limbs})
    second = {k: v + ((stride if lead[k] < 0 else 0.0), 0, 0) for k, v in first.items()}
    height = 0.65 * model.stance_height
    return [_stance(model, height, first), _stance(model, height, second)]


def ladder(model: MotionModel, rung: float) -> list[Configuration]:
    """Trunk vertical, belly to a wall of rungs ``rung`` m apart; RL, RR, FL, FR (rear ones
    first) climb one rung each in turn. Feet press against the wall (normal world -x)."""
    upright = Rotation.from_euler("xyz", (0, -math.pi / 2, 0)).as_matrix()
    base = np.array([0.0, 0.0, 4 * model.stance_height])
    wall = {"normal": np.array([-1.0, 0.0, 0.0])}
    feet = {}
    for limb in model.limbs:  # the wall 0.8 stance heights from the base: reach along it
        point = base + upright @ np.array([*model.footholds[limb], -0.8 * model.stance_height])
        point[2] = rung * round(point[2] / rung)
        feet[limb] = point
    normals = dict.fromkeys(model.limbs, wall["normal"])
    xy = model.footholds
    order = sorted(model.limbs, key=lambda k: (xy[k][0], -xy[k][1]))  # rear first, left first
    out, seed = [], None
    for mover in (None, *order):
        if mover is not None:
            feet = feet | {mover: feet[mover] + np.array([0.0, 0.0, rung])}
        centre = np.mean(list(feet.values()), axis=0)
        position = np.array([base[0], 0.0, centre[2]])
        seed = model.pose(position, upright, feet, seed, normals).joint_angles
        out.append(_configuration(model, position, upright, seed, dict.fromkeys(model.limbs, True)))
    return out


def walk(
    model: MotionModel,
    terrain: terrains.Terrain,
    count: int,
    spec: GaitSpec,
) -> list[Configuration]:
    """The first ``count`` gait events of a crawl along +x over ``terrain`` (see module)."""
    swings_needed = (count - 1 + 1) // 2
    cycles = swings_needed / len(model.limbs) + 2
    path = Path(np.array([[0.0, 0.0], [cycles * spec.step_length, 0.0]]))
    events = GaitPlan(model, path, terrain, spec).swing_events()
    if len(events) < swings_needed:
        raise ValueError(f"the walk has {len(events)} swings, {swings_needed} needed")
    times = [0.0]
    for lift, land, _ in events[:swings_needed]:
        times += [0.5 * (lift + land), land]
    motion = generate(model, path, terrain, spec, np.array(times[:count]))
    return [
        _configuration(
            model,
            motion.base_positions[i],
            Rotation.from_quat(motion.base_quaternions[i]).as_matrix() @ model.canonical.T,
            motion.joint_angles[i],
            dict(zip(model.limbs, motion.contacts[i], strict=True)),
        )
        for i in range(len(motion.times))
    ]


Builder = Callable[[], tuple[list[Configuration], bool, float]]


def task_specs(model: MotionModel) -> dict[str, Builder]:
    """Task name -> builder of (configurations, cycle, cycle shift along x in m)."""
    scale = model.stance_height / SHIPPED_WALK_HEIGHT
    step = 0.15 * scale

    def walk_spec(height: float, swing: float) -> GaitSpec:
        """A crawl at ``height`` times the stance height, feet ``swing`` * scale m up."""
        return GaitSpec(
            "crawl",
            speed=0.1,
            step_length=step,
            swing_height=swing * scale,
            stance_height=height * model.stance_height,
        )

    stand_walk = walk_spec(1.0, 0.06)
    climb = walk_spec(0.8, 0.06)  # lower over stairs and the step: the legs keep reach
    low_walk = walk_spec(0.65, 0.05)
    stairs = terrains.stairs(0.5 * scale, 0.12 * scale, 0.3 * scale, 6)
    step_up = terrains.HeightFunction(
        lambda x, y: np.where(np.asarray(x) >= 0.6 * scale, 0.2 * scale, 0.0)
    )
    flat = terrains.flat()
    return {
        "wheeled": lambda: (wheeled(model), False, 0.0),
        "manipulation": lambda: (manipulation(model), False, 0.0),
        "crawl": lambda: (crawl(model, 0.2 * scale), True, 0.2 * scale),
        "ladder": lambda: (ladder(model, 0.3 * scale), False, 0.0),
        "manipulation_long": lambda: (manipulation(model, 16), False, 0.0),
        "crawl_long": lambda: (walk(model, flat, 200, low_walk), False, 0.0),
        "quadruped_plane": lambda: (walk(model, flat, 35, stand_walk), False, 0.0),
        "quadruped_stairs": lambda: (walk(model, stairs, 118, climb), False, 0.0),
        "quadruped_step": lambda: (walk(model, step_up, 41, climb), False, 0.0),
    }


def build_robot_tasks(
    model: MotionModel, names: Sequence[str] | None = None, generator: str = ""
) -> list[Task]:
    """Tasks ``names`` (all of :data:`OPTIMISATION` and :data:`EVALUATION` if ``None``) for the
    model's robot; ``ValueError`` naming the task when one is out of the robot's reach."""
    specs = task_specs(model)
    chosen = list(specs) if names is None else list(names)
    unknown = [n for n in chosen if n not in specs]
    if unknown:
        raise ValueError(f"unknown tasks {unknown}; tasks for a described robot: {list(specs)}")
    description = model.description
    tasks = []
    for name in chosen:
        try:
            configurations, cycle, shift = specs[name]()
        except ValueError as exc:  # IKError included: the message names limb and target
            raise ValueError(f"task {name!r} for {description.name}: {exc}") from exc
        tasks.append(
            Task(
                name=name,
                robot=description.name,
                joint_names=model.robot.joint_names,
                end_effectors=model.limbs,
                configurations=tuple(configurations),
                cycle=cycle,
                cycle_shift=(shift, 0.0, 0.0),
                metadata={"generator": generator}
                | ({} if description.source is None else {"robot": str(description.source)}),
            )
        )
    return tasks
