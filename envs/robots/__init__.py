"""Robot descriptions: the file that says what a URDF's limbs, postures and symmetries are.

``python -m envs.robots describe URDF > robot.yaml`` drafts one from a URDF.
"""

from envs.robots.description import (
    Limb,
    RobotDescription,
    load_description,
    shipped_description,
)

__all__ = ["Limb", "RobotDescription", "load_description", "shipped_description"]
