"""Procedural families of disaster sites and open ground: rubble under beams, an object
revealed behind an occluder, uneven outdoor terrain.

Each family is a function ``(rng, difficulty) -> Draft``; the robot starts at the origin heading
+x. The difficulty parameters (easy → hard) are listed in each docstring.
"""

from __future__ import annotations

import numpy as np

from envs.scenes.geometry import Primitive
from envs.scenes.procedural.collision import shared_checker
from envs.scenes.procedural.parts import Draft, box, draw, draw_count, ground
from envs.scenes.procedural.paths import PathWalk, support_height

CRAWL_TOP = 0.55  # m: top of the crawling robot on flat ground
BEAM = 0.15  # m edge of a beam's square section
TILE = 0.4  # m edge of an outdoor terrain tile


def _valve(xy: np.ndarray, height: float, radius: float, facing: float) -> list[Primitive]:
    """A hand wheel of ``radius`` on a post at (x, y), its face normal along world y·facing."""
    wheel_y = xy[1] - facing * 0.06
    return [
        Primitive("cylinder", (radius, 0.05), (xy[0], wheel_y, height), (np.pi / 2, 0, 0), "valve"),
        box((2 * radius, 0.03, 0.03), (xy[0], wheel_y - facing * 0.03, height), "valve"),
        box((0.08, 0.08, height), (xy[0], xy[1], height / 2), "post"),
    ]


def rubble(rng: np.random.Generator, difficulty: float) -> Draft:
    """The robot crawls over a rubble field under fallen beams towards a valve.

    Difficulty: rubble pieces 10 → 40, rubble height 0.08 → 0.22 m, beams 2 → 5, the beams'
    clearance over the robot 0.3 → 0.06 m, valve radius 0.15 → 0.08 m. Object of interest:
    the valve.
    """
    length = 3.2
    lateral = rng.uniform(-0.4, 0.4)
    path = ((0.0, 0.0), (length, lateral))
    parts: list[Primitive] = []
    top = draw(rng, difficulty, 0.08, 0.22)
    for _ in range(draw_count(rng, difficulty, 10, 40)):
        size = np.append(rng.uniform(0.08, 0.35, 2), rng.uniform(0.05, top))
        xy = (rng.uniform(0.3, length + 0.8), rng.uniform(-1.4, 1.4))
        parts.append(box(size, (*xy, size[2] / 2), "rubble", yaw=rng.uniform(0, np.pi)))
    walk = PathWalk(path, posture="crawl", speed=0.25, terrain=support_height(parts), hold=1.0)
    trajectory = walk.trajectory()
    clearance = draw(rng, difficulty, 0.3, 0.06)
    # The beams clear the highest robot point that passes under them, swinging legs included.
    times = np.arange(0.0, trajectory.duration + 1e-9, 0.1)
    swept = shared_checker().swept_vertices(trajectory, times).reshape(-1, 3)
    for x in np.sort(rng.uniform(0.8, length, draw_count(rng, difficulty, 2, 5))):
        yaw = float(rng.uniform(-0.3, 0.3))
        across = np.abs((swept[:, 0] - x) * np.cos(yaw) + swept[:, 1] * np.sin(yaw))
        under = across < BEAM / 2 + 0.1
        bottom = float(swept[under, 2].max() if under.any() else CRAWL_TOP) + clearance
        parts.append(box((BEAM, 3.4, BEAM), (x, 0.0, bottom + BEAM / 2), "beam", yaw))
        for side in (-1.0, 1.0):
            post = np.array([x - side * 1.6 * np.sin(yaw), side * 1.6 * np.cos(yaw)])
            parts.append(box((BEAM, BEAM, bottom), (*post, bottom / 2), "beam", yaw))
    radius = draw(rng, difficulty, 0.15, 0.08)
    side = rng.choice((-1.0, 1.0))
    parts += _valve(np.array([length + 1.3, side * 0.9]), 0.5, radius, side)
    parts.insert(0, ground((-3.0, -3.0), (length + 3.0, 3.0)))
    parameters = {"rubble_top": top, "clearance": clearance, "valve_radius": radius}
    return Draft(tuple(parts), trajectory, "valve", parameters)


def reveal(rng: np.random.Generator, difficulty: float) -> Draft:
    """The robot walks past a wall; a valve hidden behind its far end comes into view late.

    Difficulty: wall length 3.0 → 4.5 m, wall height 0.9 → 1.4 m, the valve set back
    0.3 → 0.8 m behind the wall's end, valve radius 0.15 → 0.07 m, a second, shorter occluder
    panel behind the wall with probability 0 → 1. Object of interest: the valve.
    """
    side = rng.choice((-1.0, 1.0))
    wall_length = draw(rng, difficulty, 3.0, 4.5)
    wall_height = draw(rng, difficulty, 0.9, 1.4)
    setback = draw(rng, difficulty, 0.3, 0.8)
    radius = draw(rng, difficulty, 0.15, 0.07)
    offset = rng.uniform(1.1, 1.4)  # path to wall, m
    wall_start = rng.uniform(-1.0, -0.5)
    wall_end = wall_start + wall_length
    parts: list[Primitive] = [
        ground((-3.0, -3.0), (wall_end + 3.0, 3.0)),
        box(
            (wall_length, 0.2, wall_height),
            (wall_start + wall_length / 2, side * offset, wall_height / 2),
            "wall",
        ),
    ]
    valve_xy = np.array([wall_end + setback, side * (offset + 0.6)])
    parts += _valve(valve_xy, 0.35, radius, -side)
    if rng.uniform() < difficulty:
        panel_x = wall_end + setback + rng.uniform(0.3, 0.6)
        parts.append(box((0.1, 0.8, 0.9), (panel_x, side * (offset + 0.6), 0.45), "panel"))
    walk = PathWalk(((0.0, 0.0), (min(wall_end + 0.5, 4.0), 0.0)), speed=0.3, hold=1.0)
    parameters = {
        "wall_length": wall_length,
        "wall_height": wall_height,
        "setback": setback,
        "valve_radius": radius,
    }
    return Draft(tuple(parts), walk.trajectory(), "valve", parameters)


def terrain(rng: np.random.Generator, difficulty: float) -> Draft:
    """Uneven open ground (a smooth random height field of tiles) with rocks; the robot walks a
    curved path to a marker post.

    Difficulty: height amplitude 0.04 → 0.2 m, bumpiness (tiles per wave) 12 → 4, rocks
    3 → 12, path bends ±0.3 → ±1.0 m. Object of interest: the marker.
    """
    amplitude = draw(rng, difficulty, 0.04, 0.2)
    wavelength = TILE * draw(rng, difficulty, 12.0, 4.0)
    bend = draw(rng, difficulty, 0.3, 1.0)
    low, high = np.array([-1.6, -2.4]), np.array([5.2, 2.4])
    nx, ny = np.ceil((high - low) / TILE).astype(int)
    cx = low[0] + TILE * (np.arange(nx) + 0.5)
    cy = low[1] + TILE * (np.arange(ny) + 0.5)
    gx, gy = np.meshgrid(cx, cy, indexing="ij")
    field = np.zeros_like(gx)
    for _ in range(3):
        k = 2 * np.pi / wavelength * rng.uniform(0.6, 1.4)
        theta, phase = rng.uniform(0, np.pi), rng.uniform(0, 2 * np.pi)
        field += np.sin(k * (np.cos(theta) * gx + np.sin(theta) * gy) + phase)
    heights = amplitude * (field - field.min()) / max(np.ptp(field), 1e-9)
    parts: list[Primitive] = []
    for (i, j), h in np.ndenumerate(heights):
        z_top = float(h) + 0.02
        parts.append(
            box((TILE, TILE, z_top + 0.1), (gx[i, j], gy[i, j], (z_top - 0.1) / 2), "ground")
        )
    for _ in range(draw_count(rng, difficulty, 3, 12)):
        size = rng.uniform(0.12, 0.35, 3) * (0.5, 0.5, 0.6)
        xy = rng.uniform(low + 0.5, high - 0.5)
        base = float(heights[tuple(np.floor((xy - low) / TILE).astype(int))])
        parts.append(box(size, (*xy, base + size[2] / 2), "rock", yaw=rng.uniform(0, np.pi)))
    path = ((0.0, 0.0), (1.4, rng.uniform(-bend, bend)), (3.0, rng.uniform(-bend, bend)))
    walk = PathWalk(path, speed=0.3, turn_rate=0.6, terrain=support_height(parts), hold=1.0)
    marker_xy = np.array([4.3, rng.uniform(-1.0, 1.0)])
    base = float(heights[tuple(np.floor((marker_xy - low) / TILE).astype(int))]) + 0.02
    parts.append(Primitive("cylinder", (0.04, 1.0), (*marker_xy, base + 0.5), (0, 0, 0), "marker"))
    parts.append(box((0.05, 0.3, 0.2), (marker_xy[0], marker_xy[1], base + 0.9), "marker"))
    parameters = {"amplitude": amplitude, "wavelength": wavelength, "bend": bend}
    return Draft(tuple(parts), walk.trajectory(), "marker", parameters)
