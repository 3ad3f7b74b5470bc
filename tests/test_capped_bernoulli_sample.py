"""The k = 1 sampler of CappedBernoulliDistribution: same draws as the sequential rule, exact."""

from __future__ import annotations

import pytest
import torch as th

from agents.rl.actor_critic.distributions import CappedBernoulliDistribution


@pytest.mark.parametrize("scale", [0.1, 2.0, 30.0])
def test_k1_sampler_draws_what_the_sequential_rule_draws(scale: float) -> None:
    """Same torch seed → the same actions as the general bit-by-bit sampler (reproducibility
    of seeded sampled evaluations), on 20 cameras, logits from tiny to saturated."""
    th.manual_seed(1)
    logits = th.randn(5000, 20) * scale
    dist = CappedBernoulliDistribution(20, 1).proba_distribution(logits)
    th.manual_seed(7)
    fast = dist.sample()
    th.manual_seed(7)
    sequential = dist._sample_sequential()
    th.testing.assert_close(fast, sequential, rtol=0, atol=0)
    assert fast.sum(1).max() <= 1


def test_k1_sampler_follows_the_marginals() -> None:
    """Frequencies match the exact marginals (``no camera`` included) within sampling error."""
    th.manual_seed(0)
    logits = th.tensor([[2.0, 1.0, 0.5, -1.0, 0.0]]).expand(40000, 5)
    dist = CappedBernoulliDistribution(5, 1).proba_distribution(logits)
    samples = dist.sample()
    expected = th.softmax(th.cat([logits[0], th.zeros(1)]), dim=0)  # cameras, then none
    th.testing.assert_close(samples.mean(0), expected[:5], atol=0.01, rtol=0)
    th.testing.assert_close(1 - samples.sum(1).mean(), expected[5], atol=0.01, rtol=0)
