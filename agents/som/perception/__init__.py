"""Point-cloud active perception model of [S] §6.1: segmentation into object parts, viewpoint
regions from self-occlusions, rewards from descriptor discriminability, and a simplified Bayesian
recogniser to validate it ([S] §6.1.1)."""

from agents.som.perception.config import PerceptionConfig
from agents.som.perception.descriptor import esf_descriptor
from agents.som.perception.pipeline import Part, Perception, perceive
from agents.som.perception.regions import (
    occlusion_angles,
    sector_polygon,
    viewing_range,
    viewing_window,
)
from agents.som.perception.rewards import MahalanobisMetric, part_rewards
from agents.som.perception.segmentation import Segmentation, segment

__all__ = [
    "MahalanobisMetric",
    "Part",
    "Perception",
    "PerceptionConfig",
    "Segmentation",
    "esf_descriptor",
    "occlusion_angles",
    "part_rewards",
    "perceive",
    "sector_polygon",
    "segment",
    "viewing_range",
    "viewing_window",
]
