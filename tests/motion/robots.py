"""Limb specs of test robots: pybullet_data's quadrupeds (loaded from the installed package)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
import pybullet_data

DATA = pybullet_data.getDataPath()


@dataclass(frozen=True)
class Limb:
    name: str
    joints: tuple[str, ...]
    end_effector: str
    contact_point: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Spec:
    """Minimal robot description: URDF, base frame, limbs and a posture."""

    name: str
    urdf: str
    limbs: tuple[Limb, ...]
    canonical: np.ndarray = field(default_factory=lambda: np.eye(3))
    posture: dict[str, float] | None = None  # all limb joints zero if None
    reference_posture: str = "reference"

    @property
    def postures(self) -> dict[str, dict[str, float]]:
        if self.posture is not None:
            return {"reference": dict(self.posture)}
        return {"reference": {j: 0.0 for limb in self.limbs for j in limb.joints}}

    def base_to_canonical(self) -> np.ndarray:
        return self.canonical


def _aliengo() -> Spec:
    limbs = tuple(
        Limb(leg, (f"{leg}_hip_joint", f"{leg}_upper_joint", f"{leg}_lower_joint"), f"{leg}_toe")
        for leg in ("FR", "FL", "RR", "RL")
    )
    posture = {}
    for leg in ("FR", "FL", "RR", "RL"):
        posture |= {f"{leg}_hip_joint": 0.0, f"{leg}_upper_joint": 0.7, f"{leg}_lower_joint": -1.4}
    return Spec("aliengo", os.path.join(DATA, "aliengo/aliengo.urdf"), limbs, posture=posture)


def _mini_cheetah() -> Spec:
    tags = {"FR": "fr", "FL": "fl", "RR": "hr", "RL": "hl"}
    limbs = tuple(
        Limb(
            leg,
            (f"torso_to_abduct_{t}_j", f"abduct_{t}_to_thigh_{t}_j", f"thigh_{t}_to_knee_{t}_j"),
            f"toe_{t}",
        )
        for leg, t in tags.items()
    )
    return Spec("mini_cheetah", os.path.join(DATA, "mini_cheetah/mini_cheetah.urdf"), limbs)


def _laikago() -> Spec:
    limbs = tuple(
        Limb(
            leg,
            (
                f"{leg}_hip_motor_2_chassis_joint",
                f"{leg}_upper_leg_2_hip_motor_joint",
                f"{leg}_lower_leg_2_upper_leg_joint",
            ),
            f"toe{leg}",
        )
        for leg in ("FR", "FL", "RR", "RL")
    )
    # Base frame: z forward, x left, y up.
    canonical = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    return Spec("laikago", os.path.join(DATA, "laikago/laikago_toes.urdf"), limbs, canonical)


SPECS = {"aliengo": _aliengo, "mini_cheetah": _mini_cheetah, "laikago": _laikago}


def _shipped() -> Spec:
    from envs.assets.warec_like import JOINTS, LIMBS, POSTURES, SOLE_OFFSET, limb_signs
    from envs.robot import default_urdf_path

    limbs = tuple(
        Limb(
            limb,
            tuple(f"{limb}_{j}" for j in JOINTS),
            f"{limb}_foot",
            (limb_signs(limb)[0] * SOLE_OFFSET, 0.0, 0.0),
        )
        for limb in LIMBS
    )
    posture = dict(POSTURES["stand"].joint_angles)
    return Spec("warec_like", str(default_urdf_path()), limbs, posture=posture)


SPECS["warec_like"] = _shipped
