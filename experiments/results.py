"""The experiments' result writers (:mod:`envs.result_files`), under the entry points' name."""

from envs.result_files import (
    RESULTS_ROOT,
    markdown_table,
    results_dir,
    save_figure,
    write_csv,
    write_text,
)

__all__ = [
    "RESULTS_ROOT",
    "markdown_table",
    "results_dir",
    "save_figure",
    "write_csv",
    "write_text",
]
