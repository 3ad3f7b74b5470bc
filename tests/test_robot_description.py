"""Robot description files: schema, strict validation against the URDF, the shipped robot's file."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from envs.assets.warec_like import POSTURES
from envs.robots.description import (
    SHIPPED_DESCRIPTION,
    description_from_dict,
    load_description,
    shipped_description,
)

ASSETS = SHIPPED_DESCRIPTION.parent


def shipped_data() -> dict:
    return yaml.safe_load(SHIPPED_DESCRIPTION.read_text())


def parse(data: dict):
    return description_from_dict(data, ASSETS)


def test_shipped_postures_are_the_generator_postures_exactly():
    description = shipped_description()
    assert set(description.postures) == set(POSTURES)
    for name, posture in POSTURES.items():
        assert dict(description.postures[name]) == dict(posture.joint_angles)
    assert [limb.name for limb in description.limbs] == ["FL", "FR", "RL", "RR"]
    np.testing.assert_array_equal(description.base_to_canonical(), np.eye(3))


def test_shipped_contact_points_touch_the_ground_when_standing():
    from envs.robot import Robot

    stand = POSTURES["stand"]
    with Robot(shipped_description().urdf) as robot:
        robot.set_configuration((0, 0, stand.base_height), (0, 0, 0, 1), stand.joint_angles)
        for limb in shipped_description().limbs:
            position, rotation = robot.link_pose(limb.end_effector)
            assert abs((position + rotation @ limb.contact_point)[2]) < 1e-5


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(colour="red"), "colour: unknown key"),
        (lambda d: d["limbs"][2].update(foot="x"), "limbs[2].foot: unknown key"),
        (lambda d: d["limbs"][0]["joints"].__setitem__(1, "nope"), "limbs[0].joints[1]: 'nope'"),
        (lambda d: d["limbs"][0]["joints"].pop(3), "limbs[0].joints must be"),
        (lambda d: d["limbs"][1].update(end_effector="FL_foot"), "limbs[1].joints must be"),
        (lambda d: d["limbs"][1].update(end_effector="toe"), "limbs[1].end_effector: unknown"),
        (lambda d: d["limbs"][0].update(contact_point=[0, 0]), "limbs[0].contact_point"),
        (lambda d: d["postures"]["stand"].pop("RR_knee_pitch"), "['RR_knee_pitch']"),
        (lambda d: d["postures"]["zero"].update(RR_knee=1.0), "postures.zero.RR_knee"),
        (lambda d: d["postures"]["zero"].update(RR_knee_pitch=3.0), "outside the joint's limits"),
        (lambda d: d["postures"]["zero"].update(RR_knee_pitch=float("nan")), "finite number"),
        (lambda d: d.update(reference_posture="sit"), "reference_posture must be one of"),
        (lambda d: d.update(up_axis="z"), "up_axis must be one of"),
        (lambda d: d.update(forward_axis="-z"), "perpendicular"),
        (lambda d: d.update(symmetry_planes=["x", "w"]), "symmetry_planes[1]"),
        (lambda d: d.update(excluded_links=["*_hand"]), "excluded_links[0]"),
        (lambda d: d.update(contact_tolerance=float("inf")), "contact_tolerance"),
        (lambda d: d.update(candidate_spacing=0), "candidate_spacing must be > 0"),
        (lambda d: d.update(urdf="missing.urdf"), "urdf: no such file"),
        (lambda d: d.pop("limbs"), "missing field 'limbs'"),
    ],
)
def test_bad_descriptions_name_the_field(edit, message):
    data = shipped_data()
    edit(data)
    with pytest.raises(ValueError) as error:
        parse(data)
    assert message in str(error.value)


def test_file_errors_name_the_file_and_duplicate_keys_are_refused(tmp_path: Path):
    text = SHIPPED_DESCRIPTION.read_text()
    text = text.replace("urdf: warec_like.urdf", f"urdf: {ASSETS}/warec_like.urdf")
    path = tmp_path / "robot.yaml"
    path.write_text(text + "name: again\n")
    with pytest.raises(ValueError, match=r"robot\.yaml.*'name' given twice"):
        load_description(path)
    path.write_text(text.replace("up_axis", "upaxis"))
    with pytest.raises(ValueError, match=r"robot\.yaml: upaxis: unknown key"):
        load_description(path)


def test_json_and_relative_urdf_and_pybullet_data_forms(tmp_path: Path):
    import json

    data = shipped_data()
    data["urdf"] = str(ASSETS / "warec_like.urdf")
    (tmp_path / "robot.json").write_text(json.dumps(data))
    assert load_description(tmp_path / "robot.json").urdf == shipped_description().urdf
    tree_data = {
        "name": "plane",
        "urdf": "pybullet_data:plane.urdf",
        "limbs": [],
        "postures": {"zero": {}},
        "reference_posture": "zero",
    }
    with pytest.raises(ValueError, match="limbs must be a non-empty list"):
        parse(tree_data)


def test_digest_follows_the_content_and_the_urdf_bytes(tmp_path: Path):
    data = shipped_data()
    (tmp_path / "warec_like.urdf").write_bytes((ASSETS / "warec_like.urdf").read_bytes())
    first = description_from_dict(copy.deepcopy(data), tmp_path)
    assert first.digest() == shipped_description().digest()  # where it lives does not matter
    data["candidate_spacing"] = 0.25
    assert description_from_dict(copy.deepcopy(data), tmp_path).digest() != first.digest()
    urdf = tmp_path / "warec_like.urdf"
    urdf.write_text(urdf.read_text().replace('velocity="6"', 'velocity="7"', 1))
    assert first.digest() != shipped_description().digest()
