"""Physical checks of a scene as an episode will run it: what loads is not always plausible.

:func:`check_scene` returns :class:`Finding` s, each an error or a warning naming the scene field
it concerns:

- errors: the robot's base or a camera's optical centre inside a solid at a sampled time (a
  ray starting inside a solid ignores it, so such a camera sees through walls), the base
  leaving the mapped cube, a base speed above :data:`MAX_SPEED` between keyframes (or a
  cyclic trajectory whose end does not meet its start);
- warnings: a trajectory shorter than the episode (the robot then stands still) or more than
  :data:`LONG_FACTOR` times longer (the episode sees only its start).

The environment raises the errors and warns the warnings when it is built; ``python -m
envs.scenes check FILE`` prints them all.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from envs.scenes.geometry import Primitive
from envs.scenes.scene import Scene

MAX_SPEED = 3.0  # m/s: faster than a legged robot walks, most likely a unit or time typo
INSIDE_DEPTH = 0.01  # m: a point this deep inside a solid counts as inside (contact does not)
LONG_FACTOR = 2.0  # a trajectory this many times the episode's duration gets a warning
MAX_SAMPLES = 50  # sampled times per check (camera poses cost a few ms each)


@dataclass(frozen=True)
class Finding:
    """One result of :func:`check_scene`: ``severity`` ``"error"`` or ``"warning"``, the scene
    ``field`` it concerns (e.g. ``scene.trajectory``) and what is wrong."""

    severity: str
    field: str
    message: str

    def __str__(self) -> str:
        return f"{self.severity}: {self.field}: {self.message}"


def inside_depth(primitive: Primitive, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """(N,) how far (m) each world point (N, 3) lies inside ``primitive`` (≤ 0 outside)."""
    rotation = Rotation.from_euler("xyz", primitive.rpy).as_matrix()
    local = (np.asarray(points) - primitive.position) @ rotation  # rows: R^T (p − c)
    if primitive.kind == "box":
        return np.min(np.asarray(primitive.dimensions) / 2 - np.abs(local), axis=1)
    radius, height = primitive.dimensions
    radial = radius - np.hypot(local[:, 0], local[:, 1])
    return np.minimum(radial, height / 2 - np.abs(local[:, 2]))


def sample_times(scene: Scene, episode_duration: float | None) -> NDArray[np.float64]:
    """Times (s) the checks look at: the episode's span (or the whole trajectory without one),
    at most :data:`MAX_SAMPLES` of them, the keyframe times within it included."""
    trajectory = scene.trajectory
    span = trajectory.duration if episode_duration is None else episode_duration
    if trajectory.cyclic:
        span = min(span, trajectory.duration)
    if len(trajectory.times) == 1 or span <= 0.0:
        return np.zeros(1)
    keyframes = trajectory.times[trajectory.times <= span]
    uniform = np.linspace(0.0, span, MAX_SAMPLES - min(len(keyframes), MAX_SAMPLES // 2))
    if len(keyframes) > MAX_SAMPLES // 2:
        keyframes = keyframes[np.linspace(0, len(keyframes) - 1, MAX_SAMPLES // 2).astype(int)]
    return np.unique(np.concatenate([uniform, keyframes]))


def _inside(scene: Scene, points: NDArray[np.float64]) -> tuple[int, float] | None:
    """(primitive index, depth) of the deepest solid holding one of ``points``, if any."""
    best = None
    for index, primitive in enumerate(scene.primitives):
        depth = float(np.max(inside_depth(primitive, points)))
        if depth > INSIDE_DEPTH and (best is None or depth > best[1]):
            best = (index, depth)
    return best


def _inside_findings(
    scene: Scene,
    times: NDArray[np.float64],
    points_at: Callable[[int], NDArray[np.float64]],
    what: str,
) -> list[Finding]:
    """The first sampled time at which a point of ``points_at(i)`` ((P, 3) at ``times[i]``) is
    inside a solid, as an error; ``what`` names the points (``{}``: the deepest one's index)."""
    for i, t in enumerate(times):
        points = points_at(i)
        found = _inside(scene, points)
        if found is not None:
            deepest = int(np.argmax(inside_depth(scene.primitives[found[0]], points)))
            return [
                Finding(
                    "error",
                    "scene.trajectory" if len(scene.trajectory.times) > 1 else "scene.robot",
                    f"{what.format(deepest)} is {found[1]:.3g} m inside "
                    f"{_solid(scene, found[0])} at t = {t:.3g} s (rays from inside a solid "
                    "ignore it)",
                )
            ]
    return []


def _solid(scene: Scene, index: int) -> str:
    primitive = scene.primitives[index]
    return f"geometry[{index}] (a {primitive.kind} labelled {primitive.label!r})"


def _motion_findings(scene: Scene) -> list[Finding]:
    trajectory = scene.trajectory
    findings = []
    if len(trajectory.times) > 1:
        steps = np.linalg.norm(np.diff(trajectory.base_positions, axis=0), axis=1)
        speeds = steps / np.diff(trajectory.times)
        worst = int(np.argmax(speeds))
        if speeds[worst] > MAX_SPEED:
            findings.append(
                Finding(
                    "error",
                    f"scene.trajectory.keyframes[{worst + 1}]",
                    f"the base moves at {speeds[worst]:.3g} m/s from keyframe {worst} "
                    f"(t = {trajectory.times[worst]:g} s) to {worst + 1}; at most "
                    f"{MAX_SPEED} m/s is plausible (positions in metres, times in seconds?)",
                )
            )
    if trajectory.cyclic:
        gap = float(np.linalg.norm(trajectory.base_positions[-1] - trajectory.base_positions[0]))
        if gap > INSIDE_DEPTH:
            findings.append(
                Finding(
                    "error",
                    "scene.trajectory.cyclic",
                    f"a cyclic trajectory must end where it starts, but its last base "
                    f"position is {gap:.3g} m from its first: the base would jump each cycle",
                )
            )
    return findings


def _duration_findings(scene: Scene, episode_duration: float) -> list[Finding]:
    trajectory = scene.trajectory
    if trajectory.cyclic or len(trajectory.times) == 1:
        return []
    duration = trajectory.duration
    if duration < episode_duration - 1e-9:
        return [
            Finding(
                "warning",
                "scene.trajectory",
                f"the trajectory is shorter than the episode: it lasts {duration:g} s, the "
                f"episode T × Δt = {episode_duration:g} s, so the robot stands still for the "
                f"last {episode_duration - duration:g} s",
            )
        ]
    if duration > LONG_FACTOR * episode_duration:
        return [
            Finding(
                "warning",
                "scene.trajectory",
                f"the trajectory is much longer than the episode: the episode T × Δt = "
                f"{episode_duration:g} s covers only the first {episode_duration:g} s of its "
                f"{duration:g} s",
            )
        ]
    return []


def check_scene(
    scene: Scene,
    camera_centres: Callable[[float], NDArray[np.float64]] | None = None,
    map_size: float | None = None,
    episode_duration: float | None = None,
) -> list[Finding]:
    """Physical checks of ``scene`` (see the module docstring).

    Args:
        scene: the scene.
        camera_centres: time (s) -> (K, 3) world optical centres of the robot's cameras posed
            at that time; None skips the camera check.
        map_size: edge (m) of the mapped cube centred on the base at t = 0; None skips it.
        episode_duration: T × Δt (s) of the episode; None skips the duration checks and
            samples the whole trajectory.
    """
    findings = _motion_findings(scene)
    if episode_duration is not None:
        findings += _duration_findings(scene, episode_duration)
    times = sample_times(scene, episode_duration)
    bases = np.array([scene.configuration(float(t)).base_position for t in times])
    findings += _inside_findings(scene, times, lambda i: bases[i][None], "the robot's base")
    if map_size is not None:
        offsets = np.max(np.abs(bases - bases[0]), axis=1)
        outside = np.flatnonzero(offsets > map_size / 2)
        if len(outside):
            t = times[outside[0]]
            findings.append(
                Finding(
                    "error",
                    "scene.trajectory",
                    f"the robot's base leaves the mapped {map_size:g} m cube (centred on its "
                    f"start) at t = {t:.3g} s, {offsets[outside[0]]:.3g} m from the start "
                    "along an axis: enlarge map_size or shorten the path",
                )
            )
    if camera_centres is not None:
        findings += _inside_findings(
            scene, times, lambda i: camera_centres(float(times[i])), "camera {}'s optical centre"
        )
    return findings
