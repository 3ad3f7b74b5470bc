"""Same seed, same episode, bit for bit, against fingerprints stored from the code before the
speed-ups (tests/team/data, written by ``python -m tests.team.episode_snapshots``)."""

from __future__ import annotations

import pytest

from tests.team.episode_snapshots import (
    TINY,
    default_episode,
    differences,
    load,
    machine,
    tiny_episode,
)


def _stored(name: str) -> dict:
    """The stored fingerprint; skips where it was recorded on another kind of machine."""
    stored = load(name)
    if str(stored["machine"]) != machine():
        pytest.skip(
            f"{name}.npz was recorded on {stored['machine']}; this is {machine()} (run "
            "python -m tests.team.episode_snapshots on the code before a speed-up to compare)"
        )
    return stored


@pytest.mark.parametrize("name", sorted(TINY))
def test_tiny_episodes_match_the_stored_fingerprints(name, tmp_path):
    world, planner = TINY[name]
    fresh = tiny_episode(tmp_path, world, planner)
    assert differences(_stored(name), fresh) == []


def test_differences_notices_a_changed_bit():
    stored = load("tiny_adapt")
    changed = {k: v.copy() for k, v in stored.items()}
    changed["positions"].flat[7] += 1e-12
    assert differences(stored, changed) == ["positions"]
    assert differences(stored, {**stored, "plans": stored["plans"][:-1]}) == ["plans"]


@pytest.mark.slow
def test_default_episode_matches_the_stored_fingerprint():
    """One episode of the Fig. 14-16 sweeps (default world, SOM full horizon, seed 0)."""
    assert differences(_stored("default"), default_episode()) == []
