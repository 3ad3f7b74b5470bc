"""Atomic writers for result files (CSV, figures, text), e.g. under ``results/<name>/``.

Every file is written to a temporary name in its final folder and renamed into place, so an
interrupted run never leaves a half-written CSV, figure or report behind.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from envs.atomic_files import atomic_path
from envs.atomic_files import write_text_atomic as write_text

__all__ = [
    "RESULTS_ROOT",
    "markdown_table",
    "results_dir",
    "save_figure",
    "write_csv",
    "write_text",
]

RESULTS_ROOT = Path("results")


def results_dir(name: str, root: str | os.PathLike[str] = RESULTS_ROOT) -> Path:
    """``root/name``, created if needed."""
    folder = Path(root) / name
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def write_csv(
    path: str | os.PathLike[str], rows: Iterable[Mapping[str, Any]], columns: Sequence[str]
) -> Path:
    """Write ``rows`` (dicts keyed by ``columns``) as CSV atomically."""
    with atomic_path(path) as tmp, tmp.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns))
        writer.writeheader()
        writer.writerows(rows)
    return Path(path)


def save_figure(figure: Figure, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically (format from the suffix)."""
    target = Path(path)
    with atomic_path(target, suffix=target.suffix) as tmp:
        figure.savefig(tmp, dpi=dpi, bbox_inches="tight")
    return target


def markdown_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str] | None = None) -> str:
    """GitHub-flavoured Markdown table of ``rows``; floats with 4 significant digits.

    ``columns`` defaults to the keys of the first row.
    """
    if not rows:
        return "(no rows)\n"
    columns = list(rows[0]) if columns is None else columns

    def cell(value: Any) -> str:
        return f"{value:.4g}" if isinstance(value, float) else str(value)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r[c]) for c in columns) + " |" for r in rows]
    return "\n".join(lines) + "\n"
