"""The URDF: generated from make_urdf.py, exactly 21 DoF in the groups the robot spec names."""
from __future__ import annotations

import importlib.util
import xml.etree.ElementTree as ET

from servicebot.robot_spec import GROUPS, MIMIC, URDF


def test_urdf_on_disk_is_what_the_generator_writes():
    spec = importlib.util.spec_from_file_location("make_urdf", URDF.parent / "make_urdf.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.urdf() == URDF.read_text(), "run python assets/robot/make_urdf.py"


def test_urdf_has_21_dof_in_the_spec_groups():
    root = ET.parse(URDF).getroot()
    movable = [j.get("name") for j in root.findall("joint") if j.get("type") != "fixed" and j.find("mimic") is None]
    mimics = {j.get("name"): j.find("mimic").get("joint") for j in root.findall("joint") if j.find("mimic") is not None}
    assert len(movable) == 21
    assert movable == [n for group in GROUPS.values() for n in group] or sorted(movable) == sorted(
        n for group in GROUPS.values() for n in group)
    assert mimics == {v: k for k, v in MIMIC.items()}
    links = {l.get("name") for l in root.findall("link")}
    assert {"laser_link", "camera_optical_frame", "la_grip_centre", "ra_grip_centre"} <= links
