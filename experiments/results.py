"""Atomic writers for experiment outputs under ``results/<name>/``.

Every file is written to a temporary name in its final folder and renamed into place, so an
interrupted run never leaves a half-written CSV, figure or report behind.
"""

from __future__ import annotations

import csv
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

RESULTS_ROOT = Path("results")


def results_dir(name: str, root: str | os.PathLike[str] = RESULTS_ROOT) -> Path:
    """``root/name``, created if needed."""
    folder = Path(root) / name
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _atomic_path(target: Path) -> tuple[int, str]:
    target.parent.mkdir(parents=True, exist_ok=True)
    return tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    target = Path(path)
    fd, tmp = _atomic_path(target)
    with os.fdopen(fd, "w") as handle:
        handle.write(text)
    os.replace(tmp, target)
    return target


def write_csv(
    path: str | os.PathLike[str], rows: Iterable[Mapping[str, Any]], columns: Sequence[str]
) -> Path:
    """Write ``rows`` (dicts keyed by ``columns``) as CSV atomically."""
    target = Path(path)
    fd, tmp = _atomic_path(target)
    with os.fdopen(fd, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, target)
    return target


def save_figure(figure: Figure, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically (format from the suffix)."""
    target = Path(path)
    fd, tmp = _atomic_path(target)
    os.close(fd)
    figure.savefig(tmp, dpi=dpi, format=target.suffix.lstrip(".") or "png", bbox_inches="tight")
    os.replace(tmp, target)
    return target


def markdown_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """GitHub-flavoured Markdown table of ``rows``; floats with 4 significant digits."""

    def cell(value: Any) -> str:
        return f"{value:.4g}" if isinstance(value, float) else str(value)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r[c]) for c in columns) + " |" for r in rows]
    return "\n".join(lines) + "\n"
