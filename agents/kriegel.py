"""Kriegel et al. (2015): greedy on the mean entropy of the voxels the sampled rays traverse.

No UCB term, no self-occlusion and no sensor model; M = 15 cameras sampled uniformly and
F = 10 % of their pixels, as in [P]'s comparison.
"""

from __future__ import annotations

from agents.ucb_entropy import InformationGainScheduler, InformationGainSettings


class KriegelScheduler(InformationGainScheduler):
    """Greedy mean-entropy view selection (Kriegel et al. 2015) on sampled cameras and rays."""

    name = "kriegel"

    @classmethod
    def default_settings(cls) -> InformationGainSettings:
        return InformationGainSettings(
            metric="entropy",
            n_sampled_cameras=15,
            pixel_fraction=0.10,
            prior=None,
            ucb=False,
            self_occlusion=False,
        )
