"""Resumable training logs: CSV tables rewritten atomically, TensorBoard with purge on resume.

A killed run leaves log rows for steps after its last checkpoint; resuming from that checkpoint
first drops them (:func:`truncate_table`, TensorBoard's ``purge_step``), so the resumed logs are
exactly those of an uninterrupted run.
"""

from __future__ import annotations

import csv
import sys
import warnings
from pathlib import Path
from typing import Any

from stable_baselines3.common.logger import HumanOutputFormat, KVWriter, Logger

from envs.result_files import write_csv

STEP_COLUMN = "timesteps"


def read_table(path: Path) -> list[dict[str, str]]:
    """Rows of a CSV file (empty if it does not exist)."""
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def truncate_table(path: Path, last_step: int) -> None:
    """Keep only rows with ``timesteps <= last_step``."""
    rows = read_table(path)
    if rows:
        kept = [r for r in rows if int(float(r[STEP_COLUMN])) <= last_step]
        write_csv(path, kept, list(rows[0]))


class Table:
    """A CSV table with a ``timesteps`` column, appended in memory and rewritten atomically."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.rows: list[dict[str, Any]] = read_table(path)
        self.columns: list[str] = list(self.rows[0]) if self.rows else []

    def append(self, row: dict[str, Any]) -> None:
        self.rows.append(row)
        self.columns += [k for k in row if k not in self.columns]

    def flush(self) -> None:
        if self.rows:
            write_csv(
                self.path,
                [{c: r.get(c, "") for c in self.columns} for r in self.rows],
                self.columns,
            )


class TableOutput(KVWriter):
    """SB3 logger output into a :class:`Table` (one row per dump, keyed by timesteps)."""

    def __init__(self, path: Path) -> None:
        self.table = Table(path)

    def write(
        self, key_values: dict[str, Any], key_excluded: dict[str, Any], step: int = 0
    ) -> None:
        row = {STEP_COLUMN: step}
        for key, value in key_values.items():
            excluded = key_excluded.get(key)
            if excluded is not None and "csv" in excluded:
                continue
            row[key] = value
        self.table.append(row)
        self.table.flush()

    def close(self) -> None:
        self.table.flush()


def tensorboard_output(folder: Path, purge_step: int | None) -> KVWriter | None:
    """TensorBoard output dropping events at steps >= ``purge_step``, or None (with a warning)
    when the ``tensorboard`` package is missing."""
    try:
        from stable_baselines3.common.logger import TensorBoardOutputFormat
        from torch.utils.tensorboard import SummaryWriter
    except ImportError:
        warnings.warn(
            "tensorboard is not installed: training runs without TensorBoard logs "
            "(progress.csv has the same numbers); pip install tensorboard to enable them",
            stacklevel=2,
        )
        return None

    class PurgingTensorBoard(TensorBoardOutputFormat):
        def __init__(self) -> None:
            self.writer = SummaryWriter(log_dir=str(folder), purge_step=purge_step)
            self._is_closed = False

    return PurgingTensorBoard()


def make_logger(run_dir: Path, resume_step: int | None, verbose: bool) -> Logger:
    """Logger writing ``progress.csv``, ``tb/`` (if available) and optionally stdout."""
    if resume_step is not None:
        truncate_table(run_dir / "progress.csv", resume_step)
    outputs: list[KVWriter] = [TableOutput(run_dir / "progress.csv")]
    board = tensorboard_output(run_dir / "tb", None if resume_step is None else resume_step + 1)
    if board is not None:
        outputs.append(board)
    if verbose:
        outputs.append(HumanOutputFormat(sys.stdout))
    return Logger(folder=str(run_dir), output_formats=outputs)
