"""JSON load/save of problems and plans (world coordinates, units as in ``problem.py``)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from agents.som.plan import Plan
from agents.som.problem import Credit, Node, PathMode, Problem, Robot
from envs.atomic_files import write_text_atomic

FORMAT_VERSION = 1


def problem_to_dict(problem: Problem) -> dict[str, Any]:
    return {
        "format": "som-problem",
        "version": FORMAT_VERSION,
        "bounds": list(problem.bounds),  # type: ignore[arg-type]
        "credit": problem.credit.value,
        "robots": [
            {
                "speed": r.speed,
                "budget": r.budget,
                "mode": r.mode.value,
                "start": r.start,
                "end": r.end,
            }
            for r in problem.robots
        ],
        "nodes": [{"polygon": n.polygon.tolist(), "reward": n.reward} for n in problem.nodes],
    }


def _expect(data: Any, kind: str) -> None:
    if not isinstance(data, dict):
        raise ValueError(
            f"expected a JSON object with format {kind!r}, got a JSON {_json_type(data)}"
        )
    if data.get("format") != kind:
        raise ValueError(f"expected a JSON object with format {kind!r}, got {data.get('format')!r}")
    if data.get("version") != FORMAT_VERSION:
        raise ValueError(
            f"unsupported {kind} version {data.get('version')!r}; "
            f"this code reads version {FORMAT_VERSION}"
        )


_KEYS = {
    "the file": {"format", "version", "bounds", "credit", "robots", "nodes"},
    "robot": {"speed", "budget", "mode", "start", "end"},
    "node": {"polygon", "reward"},
}


def _known_keys(obj: dict[str, Any], kind: str, where: str) -> None:
    """Unknown keys are errors naming their path (``nodes[3].weight: unknown key``)."""
    for key in obj:
        if key not in _KEYS[kind]:
            allowed = ", ".join(sorted(_KEYS[kind]))
            path = key if kind == "the file" else f"{where}.{key}"
            raise ValueError(f"problem JSON: {path}: unknown key (allowed: {allowed})")


def _json_type(value: Any) -> str:
    """JSON name of a decoded value's type, for error messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int | float):
        return "number"
    return {str: "string", list: "array", dict: "object"}.get(type(value), type(value).__name__)


def _is_number(value: Any) -> bool:
    # bool is an int subclass, but a JSON true/false is not a number.
    return isinstance(value, int | float) and not isinstance(value, bool)


def _field(obj: dict[str, Any], key: str, where: str, kind: str = "problem") -> Any:
    try:
        return obj[key]
    except KeyError:
        raise ValueError(f"{kind} JSON: {where} is missing the field {key!r}") from None


def _object(value: Any, where: str, kind: str = "problem") -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ValueError(f"{kind} JSON: {where} must be an object, got {value!r}")
    return value


def _array(value: Any, where: str, what: str, kind: str = "problem") -> list[Any]:
    if not isinstance(value, list):
        raise ValueError(f"{kind} JSON: {where} must be an array of {what}, got {value!r}")
    return value


def _number(value: Any, where: str, kind: str = "problem") -> float:
    if not _is_number(value):
        raise ValueError(f"{kind} JSON: {where} must be a number, got {value!r}")
    return float(value)


def _is_pair(value: Any) -> bool:
    return isinstance(value, list) and len(value) == 2 and all(map(_is_number, value))


def _point(value: Any, where: str) -> tuple[float, float] | None:
    """An optional fixed waypoint: null or an [x, y] pair (world units)."""
    if value is None:
        return None
    if not _is_pair(value):
        raise ValueError(
            f"problem JSON: {where} must be null or an [x, y] pair of numbers, got {value!r}"
        )
    return (float(value[0]), float(value[1]))


def _points(value: Any, where: str, kind: str) -> np.ndarray:
    """A vertex or waypoint list: an array of [x, y] pairs, returned as (M, 2) floats."""
    items = _array(value, where, "[x, y] pairs of numbers", kind)
    for j, item in enumerate(items):
        if not _is_pair(item):
            raise ValueError(
                f"{kind} JSON: {where}[{j}] must be an [x, y] pair of numbers, got {item!r}"
            )
    return np.asarray(items, dtype=float).reshape(-1, 2)


def problem_from_dict(data: dict[str, Any]) -> Problem:
    """Inverse of ``problem_to_dict``. Missing fields, values of the wrong JSON type and invalid
    values raise ValueError naming the offending entry (e.g. ``robots[1].start``), as do unknown
    keys. ``bounds`` may be missing or null (inferred from the data); ``credit`` defaults to
    ``waypoints``. A node's polygon may be a single [x, y] vertex (a point region)."""
    _expect(data, "som-problem")
    _known_keys(data, "the file", "")
    robots = []
    for i, r in enumerate(_array(_field(data, "robots", "the file"), "robots", "robot objects")):
        where = f"robots[{i}]"
        r = _object(r, where)
        _known_keys(r, "robot", where)
        mode = _field(r, "mode", where)
        if not isinstance(mode, str):
            allowed = ", ".join(m.value for m in PathMode)
            raise ValueError(f"problem JSON: {where}.mode must be one of {allowed}; got {mode!r}")
        speed = _number(_field(r, "speed", where), f"{where}.speed")
        budget = _number(_field(r, "budget", where), f"{where}.budget")
        start = _point(r.get("start"), f"{where}.start")
        end = _point(r.get("end"), f"{where}.end")
        try:
            robots.append(Robot(speed=speed, budget=budget, mode=mode, start=start, end=end))
        except ValueError as exc:
            raise ValueError(f"problem JSON {where}: {exc}") from None
    nodes = []
    for k, n in enumerate(_array(_field(data, "nodes", "the file"), "nodes", "node objects")):
        where = f"nodes[{k}]"
        n = _object(n, where)
        _known_keys(n, "node", where)
        poly = _points(_field(n, "polygon", where), f"{where}.polygon", "problem")
        reward = _number(_field(n, "reward", where), f"{where}.reward")
        try:
            nodes.append(Node(poly, reward))
        except ValueError as exc:
            raise ValueError(f"problem JSON {where}: {exc}") from None
    bounds = data.get("bounds")
    if bounds is not None and not (
        isinstance(bounds, list) and len(bounds) == 4 and all(map(_is_number, bounds))
    ):
        raise ValueError(
            "problem JSON: bounds must be null or [xmin, ymin, xmax, ymax] (4 numbers), got "
            f"{bounds!r}"
        )
    credit = data.get("credit", Credit.WAYPOINTS.value)
    if credit not in [c.value for c in Credit]:
        allowed = ", ".join(c.value for c in Credit)
        raise ValueError(f"problem JSON: credit must be one of {allowed}; got {credit!r}")
    box = None if bounds is None else tuple(float(v) for v in bounds)
    try:
        return Problem(tuple(robots), tuple(nodes), box, Credit(credit))  # type: ignore[arg-type]
    except ValueError as exc:
        raise ValueError(f"problem JSON: {exc}") from None


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    return {
        "format": "som-plan",
        "version": FORMAT_VERSION,
        "paths": [p.tolist() for p in plan.paths],
        "costs": list(plan.costs),
        "observed": [list(o) for o in plan.observed],
        "reward": plan.reward,
    }


def plan_from_dict(data: dict[str, Any], problem: Problem) -> Plan:
    """Rebuild a plan for ``problem``; it is re-evaluated from its paths, and a stored reward that
    disagrees with the re-evaluation is an error (wrong problem or a corrupted file)."""
    _expect(data, "som-plan")
    paths = _array(_field(data, "paths", "the file", "plan"), "paths", "waypoint arrays", "plan")
    if len(paths) != problem.n_robots:
        raise ValueError(
            f"plan JSON: paths has {len(paths)} entries but the problem has {problem.n_robots} "
            "robots (one waypoint array per robot)"
        )
    arrays = [_points(p, f"paths[{i}]", "plan") for i, p in enumerate(paths)]
    stored = _number(_field(data, "reward", "the file", "plan"), "reward", "plan")
    plan = Plan.evaluate(problem, arrays)
    if abs(plan.reward - stored) > 1e-9:
        raise ValueError(
            f"stored plan reward {data['reward']} differs from its re-evaluation {plan.reward} "
            "on this problem"
        )
    return plan


def write_json_atomic(path: str | os.PathLike, data: dict[str, Any]) -> None:
    """Write ``data`` as JSON to ``path`` atomically (temporary file, then rename)."""
    write_text_atomic(path, json.dumps(data, indent=1))


def save_problem(problem: Problem, path: str | os.PathLike) -> None:
    write_json_atomic(path, problem_to_dict(problem))


def load_problem(path: str | os.PathLike) -> Problem:
    return problem_from_dict(json.loads(Path(path).read_text()))


def save_plan(plan: Plan, path: str | os.PathLike) -> None:
    write_json_atomic(path, plan_to_dict(plan))


def load_plan(path: str | os.PathLike, problem: Problem) -> Plan:
    return plan_from_dict(json.loads(Path(path).read_text()), problem)
