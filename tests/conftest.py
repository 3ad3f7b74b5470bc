"""Test-wide settings.

Hypothesis draws its examples from a fixed seed by default, so a test run is reproducible and
CI sees the examples the developers saw; ``--hypothesis-profile=explore`` draws fresh ones
each run (use it to hunt for new counterexamples, then pin them with ``@example``).
"""

from __future__ import annotations

from hypothesis import settings

settings.register_profile("deterministic", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("deterministic")
