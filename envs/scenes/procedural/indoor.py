"""Procedural families built indoors: ladder, stairs, corridor with turns, cluttered room.

Each family is a function ``(rng, difficulty) -> Draft``; the robot starts at the origin heading
+x. The difficulty parameters (easy → hard, drawn with :func:`~envs.scenes.procedural.parts.draw`)
are listed in each docstring.
"""

from __future__ import annotations

import numpy as np

from envs.scenes.geometry import Primitive
from envs.scenes.motion import JOINT_NAMES, LegWave
from envs.scenes.procedural.parts import (
    Draft,
    box,
    distance_to_path,
    draw,
    draw_count,
    free_sketch,
    ground,
    walls_around,
)
from envs.scenes.procedural.paths import PathWalk, support_height
from envs.scenes.trajectory import Trajectory

CRAWL_REACH = 0.81  # m from the base to the front feet in the crawl posture
WAVE_CYCLES = 2


def _then_wave(walk: Trajectory, x: float) -> Trajectory:
    """``walk`` followed by WAVE_CYCLES leg-wave cycles (front-right leg) at base (x, 0)."""
    wave = LegWave(base_position=(x, 0.0, None))
    times = np.arange(1, int(round(WAVE_CYCLES * wave.period / 0.05)) + 1) * 0.05
    cycle = wave.trajectory()
    frames = [cycle.at(float(t)) for t in times]
    return Trajectory.from_arrays(
        JOINT_NAMES,
        np.concatenate([walk.times, walk.duration + 0.5 + times]),
        np.vstack([walk.base_positions, [c.base_position for c in frames]]),
        np.vstack([walk.base_quaternions, [c.base_quaternion for c in frames]]),
        np.vstack([walk.joint_angles, [c.joint_angles for c in frames]]),
    )


def ladder(rng: np.random.Generator, difficulty: float) -> Draft:
    """A steep ladder ahead; the robot crawls up to it, stops, and waves its front-right leg so
    the leg cameras glimpse the treads from above. Object of interest: the ladder.

    Difficulty: ladder angle 50° → 75°, treads 4 → 8, tread width 1.0 → 0.6 m, approach
    1.0 → 2.0 m, the front feet stop 0.6 → 0.4 m short of the first tread.
    """
    angle = np.radians(draw(rng, difficulty, 50.0, 75.0))
    treads = draw_count(rng, difficulty, 4, 8)
    width = draw(rng, difficulty, 1.0, 0.6)
    approach = draw(rng, difficulty, 1.0, 2.0)
    gap = draw(rng, difficulty, 0.6, 0.4)
    rise = 0.28
    run = rise / np.tan(angle)
    first_x = approach + CRAWL_REACH + gap
    parts: list[Primitive] = [ground((-3.0, -3.0), (first_x + 3.0, 3.0))]
    for i in range(treads):
        x, z = first_x + run * i, 0.3 + rise * i
        parts.append(box((0.2, width, 0.04), (x, 0.0, z), "ladder"))
    length = float(np.hypot(run, rise) * treads + 0.3)
    centre = (first_x + run * (treads - 1) / 2, 0.0, 0.3 + rise * (treads - 1) / 2)
    for side in (-1, 1):
        parts.append(
            Primitive(
                "box",
                (length, 0.05, 0.1),
                (centre[0], side * (width / 2 + 0.025), centre[2]),
                (0.0, -float(angle), 0.0),
                "ladder",
            )
        )
    top = 0.3 + rise * treads
    wall_x = first_x + run * treads + 0.3
    parts.append(box((0.2, width + 1.0, top + 0.4), (wall_x, 0.0, (top + 0.4) / 2), "wall"))
    walk = PathWalk(((0.0, 0.0), (approach, 0.0)), posture="crawl").trajectory()
    parameters = {
        "angle_deg": float(np.degrees(angle)),
        "treads": treads,
        "tread_width": width,
        "approach": approach,
        "gap": gap,
    }
    return Draft(tuple(parts), _then_wave(walk, approach), "ladder", parameters)


def stairs(rng: np.random.Generator, difficulty: float) -> Draft:
    """A flight of stairs up to a platform strewn with rubble, a toolbox at its far end.

    Difficulty: steps 3 → 7, rise 0.08 → 0.17 m, run 0.42 → 0.3 m, stair width 1.9 → 1.4 m,
    rubble pieces on the platform 4 → 14. Object of interest: the toolbox.
    """
    steps = draw_count(rng, difficulty, 3, 7)
    rise = draw(rng, difficulty, 0.08, 0.17)
    run = draw(rng, difficulty, 0.42, 0.3)
    width = draw(rng, difficulty, 1.9, 1.4)
    first_x = 1.2
    parts: list[Primitive] = []
    for i in range(steps):
        h = rise * (i + 1)
        parts.append(box((run, width, h), (first_x + run * (i + 0.5), 0.0, h / 2), "stairs"))
    top = rise * steps
    platform_x = first_x + steps * run
    parts.append(box((2.2, width, top), (platform_x + 1.1, 0.0, top / 2), "platform"))
    for _ in range(draw_count(rng, difficulty, 4, 14)):
        size = rng.uniform(0.08, 0.25, 3)
        x, y = rng.uniform(platform_x + 0.3, platform_x + 2.0), rng.uniform(-0.4, 0.4) * width
        parts.append(box(size, (x, y, top + size[2] / 2), "rubble", yaw=rng.uniform(0, np.pi)))
    toolbox = (0.4, 0.2, 0.2)
    parts.append(box(toolbox, (platform_x + 1.9, rng.uniform(-0.3, 0.3), top + 0.1), "toolbox"))
    end_x = platform_x + 0.5
    walk = PathWalk(((0.0, 0.0), (end_x, 0.0)), terrain=support_height(parts), hold=1.0)
    parts.insert(0, ground((-3.0, -3.0), (platform_x + 2.7, 3.0)))
    parameters = {"steps": steps, "rise": rise, "run": run, "width": width}
    return Draft(tuple(parts), walk.trajectory(), "toolbox", parameters)


def corridor(rng: np.random.Generator, difficulty: float) -> Draft:
    """A corridor with 90° turns (alternating sides); fire extinguishers stand by its walls.

    Difficulty: turns 1 → 3, width 3.0 → 2.6 m (the crawling robot turns in place, sweeping
    a circle of about 2.4 m), wall height 1.0 → 2.2 m, segments 2.2 → 1.6 m, extinguishers 2 → 1.
    Object of interest: the extinguishers.
    """
    turns = draw_count(rng, difficulty, 1, 3)
    width = draw(rng, difficulty, 3.0, 2.6)
    height = draw(rng, difficulty, 1.0, 2.2)
    sign = rng.choice((-1.0, 1.0))
    heading, point, path = 0.0, np.zeros(2), [np.zeros(2)]
    for i in range(turns + 1):
        length = draw(rng, difficulty, 2.2, 1.6)
        point = point + length * np.array([np.cos(heading), np.sin(heading)])
        path.append(point)
        heading += sign * np.pi / 2 * (-1) ** i
    path_arr = np.array(path)
    # The walls close the far end: the free sketch covers the path and half a width beyond.
    extended = path_arr.copy()
    direction = path_arr[-1] - path_arr[-2]
    extended[-1] = path_arr[-1] + direction / np.linalg.norm(direction) * 0.6
    extended[0] = path_arr[0] - np.array([0.6, 0.0])
    free, origin = free_sketch(extended, width / 2, margin=0.4)
    parts = [ground(origin - 0.2, origin + np.array(free.shape) * 0.2 + 0.2)]
    parts += walls_around(free, origin, height, "wall")
    for _ in range(draw_count(rng, difficulty, 2, 1)):
        segment = rng.integers(0, len(path_arr) - 1)
        a, b = path_arr[segment], path_arr[segment + 1]
        s = rng.uniform(0.35, 0.65)
        normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
        side = rng.choice((-1.0, 1.0))
        xy = a + s * (b - a) + side * (width / 2 - 0.12) * normal
        parts.append(Primitive("cylinder", (0.08, 0.5), (*xy, 0.25), (0, 0, 0), "extinguisher"))
    walk = PathWalk(tuple(map(tuple, path_arr)), posture="crawl", speed=0.3, turn_rate=0.8)
    parameters = {"turns": turns, "width": width, "wall_height": height}
    return Draft(tuple(parts), walk.trajectory(), "extinguisher", parameters)


def room(rng: np.random.Generator, difficulty: float) -> Draft:
    """A walled room with tables, crates and shelves; the robot crosses it on an L-shaped
    path; a valve stands somewhere among the clutter.

    Difficulty: clutter items 4 → 12, room 7 × 6 → 6 × 5 m, valve radius 0.15 → 0.08 m.
    Object of interest: the valve.
    """
    length, breadth = draw(rng, difficulty, 7.0, 6.0), draw(rng, difficulty, 6.0, 5.0)
    low = np.array([-1.5, -breadth / 2])
    high = low + (length, breadth)
    turn = np.array([rng.uniform(1.5, 2.5), 0.0])
    end = turn + np.array([rng.uniform(1.0, 2.0), rng.choice((-1.0, 1.0)) * 1.2])
    path = np.array([[0.0, 0.0], turn, end])
    parts: list[Primitive] = [ground(low - 0.3, high + 0.3)]
    for lo, hi in (
        ((low[0], low[1] - 0.2), (high[0], low[1])),
        ((low[0], high[1]), (high[0], high[1] + 0.2)),
    ):
        parts.append(
            box((hi[0] - lo[0], 0.2, 1.8), ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.9), "wall")
        )
    for x in (low[0] - 0.1, high[0] + 0.1):
        parts.append(box((0.2, breadth + 0.4, 1.8), (x, 0.0, 0.9), "wall"))
    keep_out = 1.35  # m from the path: half the crawling robot's diagonal plus a margin
    placed = 0
    wanted = draw_count(rng, difficulty, 4, 12)
    radius = draw(rng, difficulty, 0.15, 0.08)
    for _ in range(200):
        if placed > wanted:
            break
        xy = rng.uniform(low + 0.4, high - 0.4)
        if distance_to_path(xy[None], path)[0] < keep_out:
            continue
        if placed == wanted:  # the valve last, somewhere the clutter may hide it
            parts.append(
                Primitive("cylinder", (radius, 0.06), (*xy, 0.45), (np.pi / 2, 0, 0), "valve")
            )
            parts.append(box((0.08, 0.08, 0.42), (xy[0], xy[1] + 0.05, 0.21), "post"))
        else:
            parts += _furniture(rng, xy)
        placed += 1
    walk = PathWalk(tuple(map(tuple, path)), posture="crawl", speed=0.3, turn_rate=0.8)
    parameters = {"length": length, "breadth": breadth, "clutter": wanted, "valve_radius": radius}
    return Draft(tuple(parts), walk.trajectory(), "valve", parameters)


def _furniture(rng: np.random.Generator, xy: np.ndarray) -> list[Primitive]:
    """A table (top on four legs), a crate or a shelf at (x, y), random yaw."""
    kind = rng.integers(0, 3)
    yaw = float(rng.uniform(0, np.pi))
    if kind == 0:
        size = rng.uniform((0.6, 0.5), (1.0, 0.8))
        top = rng.uniform(0.6, 0.8)
        parts = [box((*size, 0.04), (*xy, top), "table", yaw)]
        c, s = np.cos(yaw), np.sin(yaw)
        for dx in (-1, 1):
            for dy in (-1, 1):
                local = np.array([dx * (size[0] / 2 - 0.03), dy * (size[1] / 2 - 0.03)])
                at = xy + np.array([c * local[0] - s * local[1], s * local[0] + c * local[1]])
                parts.append(box((0.04, 0.04, top), (*at, top / 2), "table", yaw))
        return parts
    if kind == 1:
        size = rng.uniform(0.3, 0.7, 3)
        return [box(size, (*xy, size[2] / 2), "crate", yaw)]
    size = np.array([rng.uniform(0.6, 1.2), 0.35, rng.uniform(1.2, 1.8)])
    return [box(size, (*xy, size[2] / 2), "shelf", yaw)]
