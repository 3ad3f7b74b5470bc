"""JSON load/save of problems and plans (world coordinates, units as in ``problem.py``)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from agents.som.plan import Plan
from agents.som.problem import Node, Problem, Robot

FORMAT_VERSION = 1


def problem_to_dict(problem: Problem) -> dict[str, Any]:
    return {
        "format": "som-problem",
        "version": FORMAT_VERSION,
        "bounds": list(problem.bounds),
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


def _expect(data: dict[str, Any], kind: str) -> None:
    if data.get("format") != kind:
        raise ValueError(f"expected a JSON object with format {kind!r}, got {data.get('format')!r}")
    if data.get("version") != FORMAT_VERSION:
        raise ValueError(
            f"unsupported {kind} version {data.get('version')!r}; "
            f"this code reads version {FORMAT_VERSION}"
        )


def _field(obj: dict[str, Any], key: str, where: str) -> Any:
    try:
        return obj[key]
    except (KeyError, TypeError):
        raise ValueError(f"problem JSON: {where} is missing the field {key!r}") from None


def problem_from_dict(data: dict[str, Any]) -> Problem:
    """Inverse of ``problem_to_dict``; missing fields and invalid values raise ValueError naming
    the offending entry."""
    _expect(data, "som-problem")
    robots = []
    for i, r in enumerate(_field(data, "robots", "the file")):
        where = f"robots[{i}]"
        start, end = r.get("start"), r.get("end")
        try:
            robots.append(
                Robot(
                    speed=float(_field(r, "speed", where)),
                    budget=float(_field(r, "budget", where)),
                    mode=_field(r, "mode", where),
                    start=None if start is None else tuple(start),
                    end=None if end is None else tuple(end),
                )
            )
        except ValueError as exc:
            raise ValueError(f"problem JSON {where}: {exc}") from None
    nodes = []
    for k, n in enumerate(_field(data, "nodes", "the file")):
        where = f"nodes[{k}]"
        try:
            poly = np.asarray(_field(n, "polygon", where), dtype=float)
            nodes.append(Node(poly, float(_field(n, "reward", where))))
        except ValueError as exc:
            raise ValueError(f"problem JSON {where}: {exc}") from None
    return Problem(tuple(robots), tuple(nodes), tuple(_field(data, "bounds", "the file")))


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
    plan = Plan.evaluate(problem, [np.asarray(p, dtype=float) for p in data["paths"]])
    if abs(plan.reward - float(data["reward"])) > 1e-9:
        raise ValueError(
            f"stored plan reward {data['reward']} differs from its re-evaluation {plan.reward} "
            "on this problem"
        )
    return plan


def write_json_atomic(path: str | os.PathLike, data: dict[str, Any]) -> None:
    """Write JSON via a temporary file in the same folder and os.replace it into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=1)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def save_problem(problem: Problem, path: str | os.PathLike) -> None:
    write_json_atomic(path, problem_to_dict(problem))


def load_problem(path: str | os.PathLike) -> Problem:
    return problem_from_dict(json.loads(Path(path).read_text()))


def save_plan(plan: Plan, path: str | os.PathLike) -> None:
    write_json_atomic(path, plan_to_dict(plan))


def load_plan(path: str | os.PathLike, problem: Problem) -> Plan:
    return plan_from_dict(json.loads(Path(path).read_text()), problem)
