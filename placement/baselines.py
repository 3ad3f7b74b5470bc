"""Baseline design approaches of [P] Fig. 5, placed on the shipped robot, and design evaluation.

All baselines are depth cameras (pico flexx FOV) on the trunk; laser scanners of the original
robots are replaced by rings or grids of cameras covering about the same field of view, as [P]
does. Directions are in the trunk frame (x forward, y left, z up), which is the world frame at
the reference posture, and follow the SPEC §4 list:

- ``robosimian``: front and back (2), 45 degrees down to the sides, front and back (4), straight
  down (2);
- ``robosimian-dbl``: plus the upward mirror images of the six downward cameras;
- ``spotmini``: a forward camera and a 180 x 45 degree ring on top (3 cameras, 60 degrees apart);
- ``spotmini-new``: one camera on each side of the body (front, back, left, right);
- ``e2dr``: a head above the front of the trunk with a forward camera, 180 x 180 degrees per side
  (3 x 4 cameras each) and a backward camera;
- ``e2dr-dbl``: plus the same head under the body.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from envs.design import Design, SensorMount
from envs.geometry import matrix_to_quaternion
from envs.robot import Robot
from placement.config import PlacementConfig
from placement.coverage import CoverageModel, CoverageResult, Mount
from placement.handmade import optical_rotation
from placement.tasks import Task

FRONT, SIDE, TOP = 0.2425, 0.1515, 0.12  # trunk half-extents plus 1 cm (m)
BASELINES = ("robosimian", "robosimian-dbl", "spotmini", "spotmini-new", "e2dr", "e2dr-dbl")
Camera = tuple[str, tuple[float, float, float], NDArray[np.float64]]


def heading(yaw_deg: float, elevation_deg: float) -> NDArray[np.float64]:
    """Unit direction (3,) at azimuth ``yaw_deg`` from +x towards +y and ``elevation_deg`` up."""
    yaw, elevation = math.radians(yaw_deg), math.radians(elevation_deg)
    return np.array(
        [
            math.cos(elevation) * math.cos(yaw),
            math.cos(elevation) * math.sin(yaw),
            math.sin(elevation),
        ]
    )


def _robosimian(double: bool) -> list[Camera]:
    cameras: list[Camera] = [
        ("front", (FRONT, 0.0, 0.0), heading(0, 0)),
        ("back", (-FRONT, 0.0, 0.0), heading(180, 0)),
    ]
    # name, (x, y), yaw, height above (up) or below (down) the trunk centre
    tilted = (
        ("left", (0.0, SIDE), 90, 0.05),
        ("right", (0.0, -SIDE), -90, 0.05),
        ("front", (FRONT, 0.0), 0, 0.06),
        ("back", (-FRONT, 0.0), 180, 0.06),
    )
    for sign, word in ((-1, "down"), (1, "up")) if double else ((-1, "down"),):
        for name, (x, y), yaw, height in tilted:
            cameras.append((f"{name}_45{word}", (x, y, sign * height), heading(yaw, sign * 45)))
        for x, end in ((0.1, "front"), (-0.1, "rear")):
            cameras.append((f"{word}_{end}", (x, 0.0, sign * TOP), heading(0, sign * 90)))
    return cameras


def _spotmini(new: bool) -> list[Camera]:
    if new:
        return [
            ("front", (FRONT, 0.0, 0.0), heading(0, 0)),
            ("back", (-FRONT, 0.0, 0.0), heading(180, 0)),
            ("left", (0.0, SIDE, 0.0), heading(90, 0)),
            ("right", (0.0, -SIDE, 0.0), heading(-90, 0)),
        ]
    ring = [(f"ring_{yaw:+d}", (0.0, 0.0, TOP + 0.03), heading(yaw, 0)) for yaw in (-60, 0, 60)]
    return [("front", (FRONT, 0.0, 0.0), heading(0, 0)), *ring]


def _e2dr(double: bool) -> list[Camera]:
    cameras: list[Camera] = []
    for sign in (1, -1) if double else (1,):
        head = (0.15, 0.0, sign * 0.35)
        tag = "head" if sign > 0 else "belly_head"
        cameras += [(f"{tag}_front", head, heading(0, 0)), (f"{tag}_back", head, heading(180, 0))]
        for side, centre in (("left", 90), ("right", -90)):
            for yaw in (centre - 60, centre, centre + 60):
                for elevation in (-67.5, -22.5, 22.5, 67.5):
                    name = f"{tag}_{side}_{yaw:+d}_{elevation:+.1f}"
                    cameras.append((name, head, heading(yaw, elevation)))
    return cameras


def baseline_design(name: str) -> Design:
    """The baseline ``name`` (one of :data:`BASELINES`) as a design on the shipped robot's trunk."""
    builders = {
        "robosimian": lambda: _robosimian(False),
        "robosimian-dbl": lambda: _robosimian(True),
        "spotmini": lambda: _spotmini(False),
        "spotmini-new": lambda: _spotmini(True),
        "e2dr": lambda: _e2dr(False),
        "e2dr-dbl": lambda: _e2dr(True),
    }
    if name not in builders:
        raise ValueError(f"unknown baseline {name!r}; choose from {BASELINES}")
    sensors = tuple(
        SensorMount(
            sensor, "trunk", position, tuple(matrix_to_quaternion(optical_rotation(direction)))
        )
        for sensor, position, direction in builders[name]()
    )
    return Design(name, "warec_like", sensors, metadata={"source": "placement.baselines"})


def design_mounts(design: Design) -> list[Mount]:
    """Mounts of a design's sensors (their rotations as base frames, theta = 0)."""
    return [Mount(s.link, np.asarray(s.position), s.rotation) for s in design.sensors]


def evaluate_designs(
    robot: Robot, designs: Sequence[Design], tasks: Sequence[Task], config: PlacementConfig
) -> list[CoverageResult]:
    """Coverage of each design (all its sensors on, as mounted) over ``tasks``."""
    results = []
    for design in designs:
        design.check_links(robot.link_names)
        model = CoverageModel(robot, design_mounts(design), tasks, config, design.intrinsics)
        n = design.n_sensors
        results.append(model.evaluate(np.ones((1, n), bool), np.zeros((1, n, 3))))
    return results
