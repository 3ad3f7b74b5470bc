"""``CappedBernoulliDistribution``: K independent Bernoulli bits conditioned on at most k ones.

With logits ℓ (K,), a camera set S (|S| ≤ k) has probability

    P(S) = exp(Σ_{i∈S} ℓ_i) / Z,    Z = Σ_{|T| ≤ k} exp(Σ_{i∈T} ℓ_i),

i.e. the product of Bernoulli(σ(ℓ_i)) restricted to legal actions and renormalised. Z is a sum
of elementary symmetric polynomials of exp(ℓ), computed in log space by an O(K·k) recursion;
samples are drawn exactly, bit by bit, from the suffix sums of the same recursion; the mode
takes the (at most k) highest positive logits. For k = 1 this is a softmax over "camera i" and
"no camera" (logit 0). Every sample and mode is a legal ``CameraSelection`` action.
"""

from __future__ import annotations

import torch as th
from stable_baselines3.common.distributions import BernoulliDistribution

#: log(0) stand-in: finite, so gradients through logaddexp stay finite.
LOG_ZERO = -1.0e9


def log_elementary(logits: th.Tensor, k: int) -> th.Tensor:
    """(..., K) logits → (..., k + 1): log e_j(exp ℓ) for j = 0 … k (LOG_ZERO for empty sums)."""
    empty = logits.new_zeros((*logits.shape[:-1], 1))  # e_0 = 1
    if k == 0:
        return empty
    if k == 1:  # closed form, the common case (one camera per step)
        return th.cat([empty, th.logsumexp(logits, dim=-1, keepdim=True)], dim=-1)
    table = logits.new_full((*logits.shape[:-1], k + 1), LOG_ZERO)
    table[..., 0] = 0.0
    for i in range(logits.shape[-1]):
        item = logits[..., i : i + 1]
        table = th.cat([table[..., :1], th.logaddexp(table[..., 1:], table[..., :-1] + item)], -1)
    return table


class CappedBernoulliDistribution(BernoulliDistribution):
    """Bernoulli bits over ``action_dims`` cameras conditioned on at most ``k_max`` ones.

    Args:
        action_dims: K, the number of cameras.
        k_max: the most cameras one action may select.
    """

    def __init__(self, action_dims: int, k_max: int) -> None:
        super().__init__(action_dims)
        if not 1 <= k_max <= action_dims:
            raise ValueError(f"k_max must be in [1, {action_dims}], got {k_max}")
        self.k_max = k_max
        self.logits: th.Tensor

    def proba_distribution(self, action_logits: th.Tensor) -> CappedBernoulliDistribution:
        self.logits = action_logits
        self._log_z = th.logsumexp(log_elementary(action_logits, self.k_max), dim=-1)
        return self

    def log_prob(self, actions: th.Tensor) -> th.Tensor:
        """(B, K) 0/1 actions → (B,) log-probabilities."""
        return (actions * self.logits).sum(dim=1) - self._log_z

    def marginals(self) -> th.Tensor:
        """(B, K) probability that each camera is selected."""
        k = self.k_max
        n = self.action_dims
        eye = th.eye(n, dtype=th.bool, device=self.logits.device)
        leave_one_out = self.logits.unsqueeze(-2).expand(-1, n, n).masked_fill(eye, LOG_ZERO)
        log_rest = th.logsumexp(log_elementary(leave_one_out, k - 1), dim=-1)  # (B, K)
        return th.exp(self.logits + log_rest - self._log_z.unsqueeze(-1))

    def entropy(self) -> th.Tensor:
        """(B,) exact entropy, log Z − Σ_i ℓ_i·P(i selected) (nats)."""
        return self._log_z - (self.logits * self.marginals()).sum(dim=1)

    def sample(self) -> th.Tensor:
        """(B, K) exact samples (uses torch's global generator: one (B, K) uniform draw)."""
        if self.k_max == 1:
            return self._sample_one()
        return self._sample_sequential()

    def _sample_one(self) -> th.Tensor:
        """k = 1 in closed form, the same draws as :meth:`_sample_sequential` (vectorised).

        Bit i is taken when u_i < exp(ℓ_i) / (1 + Σ_{j≥i} exp ℓ_j) and no earlier bit was: the
        sequential rule for a budget of one, so a seeded policy samples the same actions as
        before (~10x fewer torch calls per rollout step with 20 cameras; bench_rl).
        """
        logits = self.logits.detach()
        tail = th.logcumsumexp(logits.flip(1), dim=1).flip(1)  # log Σ_{j≥i} exp ℓ_j
        log_take = logits - th.nn.functional.softplus(tail)  # softplus(x) = log(1 + e^x)
        hits = th.rand(logits.shape, device=logits.device) < log_take.exp()
        first = hits.to(th.uint8).argmax(dim=1, keepdim=True)
        chosen = hits.any(dim=1, keepdim=True).to(logits.dtype)
        return th.zeros_like(logits).scatter(1, first, chosen)

    def _sample_sequential(self) -> th.Tensor:
        """Any k: bit by bit, from the suffix sums of the recursion of :func:`log_elementary`."""
        logits = self.logits.detach()
        batch, n = logits.shape
        suffix = [logits.new_zeros(batch, self.k_max + 1)]  # suffix[j]: items n-j … n-1
        for i in reversed(range(n)):
            table = suffix[-1]
            item = logits[:, i : i + 1]
            suffix.append(
                th.cat([table[:, :1], th.logaddexp(table[:, 1:], table[:, :-1] + item)], -1)
            )
        suffix.reverse()  # suffix[i]: items i … n-1
        budget = th.full((batch,), self.k_max, dtype=th.long, device=logits.device)
        uniform = th.rand(batch, n, device=logits.device)
        actions = th.zeros_like(logits)
        for i in range(n):
            b = budget.clamp(min=1).unsqueeze(1)
            log_take = (
                logits[:, i]
                + suffix[i + 1].gather(1, b - 1).squeeze(1)
                - suffix[i].gather(1, b).squeeze(1)
            )
            take = (budget > 0) & (uniform[:, i] < log_take.exp())
            actions[:, i] = take.to(logits.dtype)
            budget = budget - take.long()
        return actions

    def mode(self) -> th.Tensor:
        """(B, K) most probable action: the at most k_max highest logits that are positive."""
        top = th.sort(self.logits, dim=1, descending=True, stable=True).indices[:, : self.k_max]
        chosen = (self.logits.gather(1, top) > 0).to(self.logits.dtype)
        return th.zeros_like(self.logits).scatter(1, top, chosen)
