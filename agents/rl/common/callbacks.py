"""The training callback: progress bar with time estimate, episode log, evaluation, checkpoints.

Evaluation and checkpoints run at the start of a rollout (after the previous policy update and
log dump), on multiples of their periods, and once more when training ends.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from agents.rl.common.checkpoints import save_checkpoint
from agents.rl.common.logs import STEP_COLUMN, Table


class TrainingCallback(BaseCallback):
    """Logs, evaluates and checkpoints a run (see module docstring).

    Args:
        run_dir: the run folder (``episodes.csv``, ``evaluations.csv``, ``checkpoints/``).
        total_timesteps: the run's total steps (for the bar and the time estimate).
        eval_every: evaluation period in steps (0 = never).
        checkpoint_every: checkpoint period in steps.
        evaluate: ``f(model) -> dict`` of evaluation metrics (``None`` = no evaluation).
        off_policy: also checkpoint the replay buffer.
        keep_checkpoints: how many checkpoints to keep.
        progress: show the progress bar.
    """

    def __init__(
        self,
        run_dir: Path,
        total_timesteps: int,
        eval_every: int,
        checkpoint_every: int,
        evaluate: Callable[[Any], dict[str, float]] | None,
        off_policy: bool,
        keep_checkpoints: int,
        progress: bool = True,
    ) -> None:
        super().__init__()
        self.run_dir = run_dir
        self.total_timesteps = total_timesteps
        self.eval_every = eval_every
        self.checkpoint_every = checkpoint_every
        self.evaluate = evaluate
        self.off_policy = off_policy
        self.keep_checkpoints = keep_checkpoints
        self.show_progress = progress
        self.episodes = Table(run_dir / "episodes.csv")
        self.evaluations = Table(run_dir / "evaluations.csv")
        self._done_at: set[tuple[str, int]] = set()
        self._bar: tqdm | None = None

    # ------------------------------------------------------------------ SB3 hooks
    def _on_training_start(self) -> None:
        self._start_steps = self.num_timesteps
        self._start_time = time.perf_counter()
        self._done_at = {("eval", self.num_timesteps), ("checkpoint", self.num_timesteps)}
        self._bar = tqdm(
            total=self.total_timesteps,
            initial=self.num_timesteps,
            unit="step",
            desc="training",
            disable=not self.show_progress,
            dynamic_ncols=True,
        )

    def _on_step(self) -> bool:
        for rank, info in enumerate(self.locals.get("infos", [])):
            summary, episode = info.get("episode_summary"), info.get("episode")
            if summary is None or episode is None:
                continue
            reduction = summary["final_map_entropy"] + episode["r"] - summary["ig_per_step"]
            self.episodes.append(
                {
                    STEP_COLUMN: self.num_timesteps,
                    "env": rank,
                    "return_bits": episode["r"],
                    "ig_per_step": summary["ig_per_step"],
                    "entropy_reduction_per_step": reduction,
                }
            )
            self.logger.record_mean("rollout/entropy_reduction_per_step", reduction)
        if self._bar is not None:
            self._bar.update(self.num_timesteps - self._bar.n)
            self._bar.set_postfix_str(self._estimate())
        return True

    def _on_rollout_start(self) -> None:
        self._periodic(final=False)

    def _on_training_end(self) -> None:
        self._periodic(final=True)
        if self._bar is not None:
            self._bar.close()

    # ------------------------------------------------------------------ helpers
    def _estimate(self) -> str:
        done = self.num_timesteps - self._start_steps
        elapsed = time.perf_counter() - self._start_time
        if done <= 0:
            return "estimating time…"
        rate = done / elapsed
        left = (self.total_timesteps - self.num_timesteps) / rate
        return f"{rate:.0f} steps/s, ~{left / 60:.1f} min left"

    def _due(self, kind: str, every: int, final: bool) -> bool:
        step = self.num_timesteps
        if (kind, step) in self._done_at:
            return False
        if final or (every > 0 and step % every == 0):
            self._done_at.add((kind, step))
            return True
        return False

    def _periodic(self, final: bool) -> None:
        self.episodes.flush()
        if (
            self.evaluate is not None
            and self.eval_every > 0
            and self._due("eval", self.eval_every, final)
        ):
            metrics = self.evaluate(self.model)
            self.evaluations.append({STEP_COLUMN: self.num_timesteps, **metrics})
            self.evaluations.flush()
            for key, value in metrics.items():
                self.logger.record(f"eval/{key}", value)
            self.logger.dump(self.num_timesteps)  # so a checkpoint right after includes it
            if self._bar is not None:
                self._bar.write(
                    f"step {self.num_timesteps}: eval entropy reduction/step "
                    f"{metrics['entropy_reduction_per_step']:.1f} bits ({self._estimate()})"
                )
        if self._due("checkpoint", self.checkpoint_every, final):
            save_checkpoint(
                self.model,
                self.training_env,
                self.run_dir,
                {"episode_rows": len(self.episodes.rows), "eval_rows": len(self.evaluations.rows)},
                self.off_policy,
                self.keep_checkpoints,
            )


def mean_metrics(results: list[Any]) -> dict[str, float]:
    """Mean IG/S, entropy reduction and SC/S of harness results."""
    return {
        key: float(np.mean([getattr(r, key) for r in results]))
        for key in ("ig_per_step", "entropy_reduction_per_step", "sc_per_step")
    }
