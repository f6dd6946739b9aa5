"""The house file: what it describes, and one clear message for each kind of bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.errors import UserError
from servicebot.house import MIN_DOOR_WIDTH, load_house


def test_house_has_the_course_apartment(house):
    assert 9.5 <= house.size[0] <= 10.5 and 12.5 <= house.size[1] <= 13.5
    for name in ("home", "kitchen", "table", "desk", "living room", "shelf", "entrance"):
        assert name in house.locations
    assert {"drink", "pringles", "apple"} <= set(house.object_names())
    assert {"living room", "kitchen", "shelf room", "office"} <= {r.name for r in house.rooms}
    assert house.person is not None and house.person.image.is_file()


def test_objects_match_the_course_sizes(house):
    drink, pringles = house.catalog["drink"], house.catalog["pringles"]
    assert drink.shape == "cylinder" and drink.radius == pytest.approx(0.033) and drink.height == pytest.approx(0.12)
    assert pringles.radius == pytest.approx(0.033) and pringles.height == pytest.approx(0.225)
    assert 0.07 <= house.catalog["apple"].size[0] <= 0.09


def test_catalog_colours_fall_inside_their_hsv_ranges(house):
    import cv2

    for obj in house.catalog.values():
        rgb = np.uint8([[np.round(np.array(obj.color) * 255)]])
        h, s, v = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)[0, 0]
        inside = False
        for lo, hi in obj.hsv_ranges:
            hue_ok = lo[0] <= h <= hi[0] if lo[0] <= hi[0] else (h >= lo[0] or h <= hi[0])
            inside |= hue_ok and lo[1] <= s <= hi[1] and lo[2] <= v <= hi[2]
        assert inside, (obj.name, (h, s, v))


def test_doorways_are_wide_enough_and_objects_rest_on_their_places(house):
    assert len(house.doors) >= 5
    assert all(d.size[0] >= MIN_DOOR_WIDTH for d in house.doors)
    for obj in house.objects:
        place = house.places[obj.place]
        assert obj.position[2] == pytest.approx(place.height + obj.type.height / 2)
        assert place.area.contains(np.array(obj.position[:2]))


def expect_error(path, *fragments):
    with pytest.raises(UserError) as info:
        load_house(path)
    message = str(info.value)
    assert str(path) in message and "\n" not in message
    for fragment in fragments:
        assert fragment in message, message
    return message


def test_unknown_key_is_named_with_its_line(house_variant):
    path = house_variant(lambda d: d["furniture"][2].update(colour=[1, 0, 0]))
    message = expect_error(path, "furniture[2]", "unknown key 'colour'", "color")
    assert f"{path}:" in message  # a line number follows the file name


def test_missing_field(house_variant):
    path = house_variant(lambda d: d["furniture"][0].pop("size"))
    expect_error(path, "furniture[0]", "missing required key 'size'")


def test_wrong_type(house_variant):
    path = house_variant(lambda d: d["furniture"][1].update(size="big"))
    expect_error(path, "furniture[1].size", "expected 3 numbers", "'big'")


def test_object_inside_a_wall(house_variant):
    def change(d):
        d["places"].append({"name": "ledge", "furniture": "sofa back", "margin": 0.0})
        d["objects"][0].update(place="ledge", position=[2.0, 0.02])

    expect_error(house_variant(change), "objects[0].position", "inside a wall")


def test_location_outside_the_house(house_variant):
    path = house_variant(lambda d: d["locations"]["kitchen"].update(pose=[12.0, 2.0, 0]))
    expect_error(path, "locations.kitchen.pose", "outside the house")


def test_location_inside_furniture(house_variant):
    path = house_variant(lambda d: d["locations"]["desk"].update(pose=[7.0, 12.6, 90]))
    expect_error(path, "locations.desk.pose", "inside or against 'desk'")


def test_narrow_doorway(house_variant):
    path = house_variant(lambda d: d["walls"][4]["doors"][0].update(width=0.6))
    expect_error(path, "doors[0].width", f">= {MIN_DOOR_WIDTH}")


def test_unknown_object_and_place(house_variant):
    expect_error(house_variant(lambda d: d["objects"][0].update(name="teapot")), "'teapot' is not in the catalog")
    expect_error(house_variant(lambda d: d["objects"][0].update(place="roof")), "no place named 'roof'")


def test_malformed_yaml_and_missing_file(house_variant, tmp_path):
    path = house_variant(None, text="walls: [\n  {from: [0, 0]\n")
    expect_error(path, "not valid YAML")
    with pytest.raises(UserError, match="file not found"):
        load_house(tmp_path / "nope.yaml")


def test_house_geometry_yaw_is_radians(house):
    assert house.locations["desk"].pose[2] == pytest.approx(math.pi / 2)
