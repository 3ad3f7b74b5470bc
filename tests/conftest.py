"""Test-wide settings.

Hypothesis draws its examples from a fixed seed by default, so a test run is reproducible and
CI sees the examples the developers saw; ``--hypothesis-profile=explore`` draws fresh ones
each run (use it to hunt for new counterexamples, then pin them with ``@example``).
"""

from __future__ import annotations

import pytest
from hypothesis import settings

settings.register_profile("deterministic", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("deterministic")


@pytest.fixture
def episodes(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Keys of the episodes the harness actually runs (the harness is imported only here: most
    tests do not need the scheduling stack)."""
    import experiments.harness as harness

    ran: list[str] = []
    real = harness.run_episode

    def counting(spec: harness.RunSpec) -> harness.RunResult:
        ran.append(spec.key)
        return real(spec)

    monkeypatch.setattr(harness, "run_episode", counting)
    return ran
