"""The atomic writers (``envs.atomic_files``, ``envs.result_files``): complete files or the old
ones, never halves."""

from __future__ import annotations

import csv

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from envs.atomic_files import atomic_path, write_bytes_atomic, write_text_atomic  # noqa: E402
from envs.result_files import markdown_table, save_figure, write_csv, write_text  # noqa: E402


def test_writers_replace_whole_files(tmp_path):
    write_text(tmp_path / "a" / "report.md", "old")
    write_text(tmp_path / "a" / "report.md", "new")
    assert (tmp_path / "a" / "report.md").read_text() == "new"
    rows = [{"x": 1, "y": 0.5}, {"x": 2, "y": 0.25}]
    write_csv(tmp_path / "rows.csv", rows, ["x", "y"])
    with (tmp_path / "rows.csv").open() as handle:
        assert list(csv.DictReader(handle)) == [{"x": "1", "y": "0.5"}, {"x": "2", "y": "0.25"}]
    figure, _ = plt.subplots()
    save_figure(figure, tmp_path / "plot.png")
    plt.close(figure)
    assert (tmp_path / "plot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.rglob(".*")) == []


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "rows.csv"
    write_csv(target, [{"x": 1}], ["x"])
    with pytest.raises(ValueError):
        write_csv(target, [{"x": 2, "unexpected": 3}], ["x"])  # DictWriter refuses the key
    assert target.read_text().splitlines() == ["x", "1"]
    assert [p.name for p in tmp_path.iterdir()] == ["rows.csv"]


def test_markdown_table_columns_default_to_the_first_row():
    rows = [{"a": 1, "b": 0.123456}]
    assert markdown_table(rows) == markdown_table(rows, ["a", "b"])
    assert markdown_table(rows) == "| a | b |\n|---|---|\n| 1 | 0.1235 |\n"
    assert markdown_table([]) == "(no rows)\n"


def test_atomic_path_keeps_the_old_file_when_the_writer_fails(tmp_path):
    target = tmp_path / "state.bin"
    write_bytes_atomic(target, b"old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("interrupted")
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["state.bin"]


def test_atomic_files_get_the_permissions_of_a_plain_write(tmp_path):
    (tmp_path / "plain.txt").write_text("x")
    write_text_atomic(tmp_path / "atomic.txt", "x")
    mode = (tmp_path / "plain.txt").stat().st_mode
    assert (tmp_path / "atomic.txt").stat().st_mode == mode
