"""Robot descriptions of test robots: pybullet_data's quadrupeds (URDFs from the installed
package, never copied) and the shipped robot."""

from __future__ import annotations

from pathlib import Path

from envs.robots.description import (
    RobotDescription,
    description_from_dict,
    shipped_description,
)

LEGS = ("FR", "FL", "RR", "RL")


def _description(name, urdf, limbs, postures, **extra) -> RobotDescription:
    data = {
        "name": name,
        "urdf": f"pybullet_data:{urdf}",
        "limbs": [
            {"name": leg, "joints": list(joints), "end_effector": foot, "contact_point": point}
            for leg, joints, foot, point in limbs
        ],
        "postures": postures,
        "reference_posture": "reference",
        **extra,
    }
    return description_from_dict(data, Path("."))


def _zero(limbs) -> dict[str, float]:
    return {joint: 0.0 for _, joints, _, _ in limbs for joint in joints}


def aliengo() -> RobotDescription:
    limbs = [
        (
            leg,
            (f"{leg}_hip_joint", f"{leg}_upper_joint", f"{leg}_lower_joint"),
            f"{leg}_toe",
            [0, 0, -0.0265],
        )
        for leg in LEGS
    ]
    stand = {j: {"hip": 0.0, "upper": 0.7, "lower": -1.4}[j.split("_")[1]] for j in _zero(limbs)}
    # The zero posture (straight legs) breaks aliengo's knee limit [-2.775, -0.646].
    return _description("aliengo", "aliengo/aliengo.urdf", limbs, {"reference": stand})


def mini_cheetah() -> RobotDescription:
    tags = {"FR": "fr", "FL": "fl", "RR": "hr", "RL": "hl"}
    limbs = [
        (
            leg,
            (f"torso_to_abduct_{t}_j", f"abduct_{t}_to_thigh_{t}_j", f"thigh_{t}_to_knee_{t}_j"),
            f"toe_{t}",
            [0, 0, 0],  # the toe sphere's centre: the model finds the 15 mm to its bottom
        )
        for leg, t in tags.items()
    ]
    return _description(
        "mini_cheetah", "mini_cheetah/mini_cheetah.urdf", limbs, {"reference": _zero(limbs)}
    )


def laikago() -> RobotDescription:
    limbs = [
        (
            leg,
            (
                f"{leg}_hip_motor_2_chassis_joint",
                f"{leg}_upper_leg_2_hip_motor_joint",
                f"{leg}_lower_leg_2_upper_leg_joint",
            ),
            f"toe{leg}",
            [0.0, -0.0297, 0.0],
        )
        for leg in LEGS
    ]
    # The URDF base frame is z forward, x left, y up.
    return _description(
        "laikago",
        "laikago/laikago_toes.urdf",
        limbs,
        {"reference": _zero(limbs)},
        up_axis="+y",
        forward_axis="+z",
    )


SPECS = {
    "aliengo": aliengo,
    "mini_cheetah": mini_cheetah,
    "laikago": laikago,
    "warec_like": shipped_description,
}
