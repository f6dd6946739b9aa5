"""The detection pipeline on ray-cast RGB-D frames: labels, 3D centres within 1 cm, poses, rejections."""
import math

import numpy as np
import pytest

from servicebot.house import ASSETS, load_catalog
from servicebot.skills.camera import CameraIntrinsics
from servicebot.skills.color_segmentation import bgr_to_hsv, segment_color
from servicebot.skills.object_detection import (border_cut, detect_in_frame, detect_objects, features_of_region,
                                                occluded_fraction, region_training_samples, up_in_camera)
from servicebot.skills.recognizer import FEATURE_NAMES
from servicebot.skills.recognizer import train_recognizer

from synthetic_scene import Cylinder, Sphere, Table, camera_frame_point, look_at, render

# The objects perception looks for; the catalog's clutter entries are for the sim-trained recognizer.
CATALOG = {n: t for n, t in load_catalog(ASSETS / "objects.yaml").items() if n in ("drink", "pringles", "apple")}
K = CameraIntrinsics.from_fov(640, 480, math.radians(60))
TABLE = Table((0.3, 2.5), (-0.8, 0.8), 0.75)
DRINK = CATALOG["drink"]


def drink_at(x, y):
    return Cylinder((x, y, TABLE.z + DRINK.height / 2), DRINK.radius, DRINK.height, DRINK.color)


def up_of(T_world_camera):
    """World z in the camera frame: what up_in_camera gives for T_base_camera with a level base."""
    return up_in_camera(T_world_camera)


@pytest.mark.parametrize("distance, camera_height", [(0.6, 1.35), (1.0, 1.35), (1.45, 1.35), (1.0, 0.95)])
def test_orange_cylinder_centre_within_1cm(distance, camera_height):
    can = drink_at(distance * 0.9, 0.25 * distance)
    T = look_at((0.0, 0.0, camera_height), (distance * 0.9, 0.0, 0.8))
    bgr, depth, _ = render(K, T, [can], TABLE, depth_noise=0.001, color_noise=0.01, rng=1)
    (det,) = detect_objects(bgr, depth, K, CATALOG, up=up_of(T))
    truth = camera_frame_point(T, can.center)
    assert det.label == "drink"
    assert det.pose == "standing"
    assert np.linalg.norm(det.position - truth) < 0.01
    assert np.linalg.norm(det.surface_centroid - truth) > 0.015  # the visible surface alone is not enough
    assert det.confidence > 0.5
    assert det.shape.height == pytest.approx(DRINK.height, abs=0.015)
    u, v = K.project(truth[None])[0]
    assert abs(det.pixel_centroid[0] - u) < 3 and abs(det.pixel_centroid[1] - v) < 15


def test_up_from_the_table_plane_when_no_transform_is_given():
    can = drink_at(1.0, -0.1)
    T = look_at((0.0, 0.0, 1.35), (1.0, 0.0, 0.8))
    bgr, depth, _ = render(K, T, [can], TABLE)
    (det,) = detect_objects(bgr, depth, K, CATALOG, up=None, rng=0)
    assert np.linalg.norm(det.position - camera_frame_point(T, can.center)) < 0.01


def test_drink_beside_apple_and_pringles_lying():
    pringles = CATALOG["pringles"]
    apple = CATALOG["apple"]
    shapes = [drink_at(1.0, 0.0),
              Sphere((1.0, DRINK.radius + apple.radius + 0.002, TABLE.z + apple.radius), apple.radius, apple.color),
              Cylinder((1.1, -0.25, TABLE.z + pringles.radius), pringles.radius, pringles.height, pringles.color,
                       axis="y")]
    T = look_at((0.0, 0.0, 1.35), (1.0, 0.0, 0.8))
    bgr, depth, _ = render(K, T, shapes, TABLE, light_direction=(-0.5, 0.4, 0.6))
    found = {d.label: d for d in detect_objects(bgr, depth, K, CATALOG, up=up_of(T))}
    assert set(found) == {"drink", "apple", "pringles"}
    for shape, name in zip(shapes, ("drink", "apple", "pringles")):
        assert np.linalg.norm(found[name].position - camera_frame_point(T, shape.center)) < 0.01, name
    assert found["pringles"].pose == "lying"
    assert found["drink"].pose == "standing"


def test_object_at_the_image_border_is_flagged_and_absent_objects_are_not_found():
    can = drink_at(1.0, 0.0)
    T = look_at((0.0, 0.0, 1.35), (1.0, -0.66, 0.8))  # the can is cut by the left edge of the image
    bgr, depth, labels = render(K, T, [can], TABLE)
    wider = CameraIntrinsics(K.width + 200, K.height, K.fx, K.fy, K.cx + 200, K.cy)  # same view, 200 px more on the left
    full = render(wider, T, [can], TABLE)[2]
    assert (labels == 0).sum() < 0.8 * (full == 0).sum()  # a good part of it is outside the frame
    detections = detect_objects(bgr, depth, K, CATALOG, up=up_of(T))
    assert [d.label for d in detections] == ["drink"]
    assert detections[0].touches_border
    assert np.linalg.norm(detections[0].position - camera_frame_point(T, can.center)) < 0.01
    (region,) = segment_color(bgr, DRINK.hsv_ranges)
    # The cut runs the can's whole visible height: its border pixels are about its height in pixels.
    rows = np.nonzero(region.mask.any(axis=1))[0]
    assert border_cut(region) == pytest.approx((rows.max() - rows.min() + 1) / np.sqrt(region.area), rel=0.15)
    features = dict(zip(FEATURE_NAMES, features_of_region(region, bgr_to_hsv(bgr), depth, K, up_of(T))))
    assert features["border_cut"] > 0.5 and features["occluded_fraction"] == 0.0
    (whole,) = segment_color(*render(K, look_at((0.0, 0.0, 1.35), (1.0, 0.0, 0.8)), [can], TABLE)[:1],
                             DRINK.hsv_ranges)
    assert border_cut(whole) == 0.0
    assert detect_objects(bgr, depth, K, CATALOG, up=up_of(T), names=["pringles", "apple"]) == []


def test_recognizer_rejects_an_orange_ball_that_colour_alone_calls_a_drink():
    def scene(seed):
        rng = np.random.default_rng(seed)
        d = rng.uniform(0.7, 1.3)
        T = look_at((0.0, 0.0, 1.35), (d, 0.0, 0.8))
        shapes = [drink_at(d, 0.12), Sphere((d, -0.12, TABLE.z + 0.05), 0.05, DRINK.color)]
        bgr, depth, labels = render(K, T, shapes, TABLE, light_direction=(rng.uniform(-1, 1), rng.uniform(-1, 1), 1))
        return T, shapes, bgr, depth, labels

    features, names = [], []
    for seed in range(8):
        T, _, bgr, depth, labels = scene(seed)
        f, n = region_training_samples(bgr, depth, K, CATALOG, up_of(T), labels, {0: "drink"})
        features += f
        names += n
    assert sorted(names) == ["drink"] * 8 + ["none"] * 8  # the ball is a region of the drink's colour
    recognizer, _ = train_recognizer(np.array(features), names, hidden=8, epochs=150, seed=0)

    T, shapes, bgr, depth, _ = scene(50)
    by_colour = detect_objects(bgr, depth, K, CATALOG, up=up_of(T), min_confidence=0.0)
    assert [d.label for d in by_colour] == ["drink", "drink"]
    (det,) = detect_objects(bgr, depth, K, CATALOG, up=up_of(T), recognizer=recognizer)
    assert det.label == "drink" and det.confidence > 0.9
    assert np.linalg.norm(det.position - camera_frame_point(T, shapes[0].center)) < 0.01


def test_detect_in_frame_gives_base_and_map_positions():
    can = drink_at(1.0, 0.1)
    T_world_camera = look_at((0.0, 0.0, 1.35), (1.0, 0.0, 0.8))
    bgr, depth, _ = render(K, T_world_camera, [can], TABLE)
    # Say the base sits at the world origin: T_base_camera = T_world_camera; the map is shifted and turned.
    T_map_base = np.array([[0.0, -1.0, 0.0, 3.0], [1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0], [0, 0, 0, 1.0]])
    (det,) = detect_in_frame(bgr, depth, K, CATALOG, T_world_camera, T_map_base)
    assert np.linalg.norm(det.position_base - np.array(can.center)) < 0.01
    x, y, z = can.center
    assert np.linalg.norm(det.position_map - np.array([3.0 - y, 1.0 + x, z])) < 0.01


def test_can_cut_by_the_bottom_border_still_located_from_its_top():
    """Only the top and a sliver of side are in view (the head looks too far): standing, centre from the top."""
    can = drink_at(0.7, 0.0)
    T = look_at((0.0, 0.0, 1.35), (1.5, 0.0, 0.95))
    bgr, depth, labels = render(K, T, [can], TABLE)
    rows = np.nonzero((labels == 0).any(axis=1))[0]
    assert rows.max() == K.height - 1  # the can leaves the image at the bottom
    (det,) = detect_objects(bgr, depth, K, CATALOG, up=up_of(T))
    assert det.touches_border and det.pose == "standing"
    assert det.shape.height < 0.5 * DRINK.height  # the size check alone would call it something else
    assert np.linalg.norm(det.position - camera_frame_point(T, can.center)) < 0.01


def test_same_colour_objects_overlapping_in_the_image_are_split_by_depth():
    """An orange ball in front of the drink makes one orange region; depth splits it in two."""
    from servicebot.skills.color_segmentation import bgr_to_hsv, segment_color
    from servicebot.skills.object_detection import split_region_by_depth

    can = drink_at(1.0, 0.0)
    ball = Sphere((0.85, 0.04, TABLE.z + 0.05), 0.05, DRINK.color)
    T = look_at((0.0, 0.0, 1.35), (1.0, 0.0, 0.8))
    bgr, depth, labels = render(K, T, [can, ball], TABLE)
    (merged,) = segment_color(bgr, DRINK.hsv_ranges, "drink")
    assert (labels[merged.mask] == 0).any() and (labels[merged.mask] == 1).any()
    pieces = split_region_by_depth(merged, depth, K)
    assert len(pieces) == 2
    for piece in pieces:
        ids, counts = np.unique(labels[piece.mask], return_counts=True)
        assert counts.max() >= 0.98 * piece.area  # each piece is one object
    found = detect_objects(bgr, depth, K, CATALOG, up=up_of(T), min_confidence=0.0)
    best = min(found, key=lambda d: np.linalg.norm(d.position - camera_frame_point(T, can.center)))
    assert np.linalg.norm(best.position - camera_frame_point(T, can.center)) < 0.01
    bgr_alone, depth_alone, _ = render(K, T, [can], TABLE)
    (region,) = segment_color(bgr_alone, DRINK.hsv_ranges)
    assert split_region_by_depth(region, depth_alone, K) == [region]  # one object: left as it is


def test_drink_half_hidden_behind_a_box_is_occluded_standing_and_located():
    from synthetic_scene import Block

    can = drink_at(1.0, 0.0)
    box = Block((0.82, 0.0, TABLE.z + 0.07), (0.04, 0.12, 0.14), (0.25, 0.3, 0.7))  # blue, in front
    T = look_at((0.0, 0.0, 1.2), (1.0, 0.0, 0.8))
    bgr, depth, labels = render(K, T, [can, box], TABLE)
    alone = render(K, T, [can], TABLE)[2]
    assert (labels == 0).sum() < 0.7 * (alone == 0).sum()  # a good part of the can is hidden
    (det,) = detect_objects(bgr, depth, K, CATALOG, up=up_of(T))
    assert det.occluded and not det.touches_border
    assert det.pose == "standing"
    assert np.linalg.norm(det.position - camera_frame_point(T, can.center)) < 0.01
    (clear,) = detect_objects(*render(K, T, [can], TABLE)[:2], K, CATALOG, up=up_of(T))
    assert not clear.occluded
    # The recognizer's feature: the box covers one side of the can's outline (roughly, well below a half).
    (region,) = segment_color(bgr, DRINK.hsv_ranges)
    assert 0.1 < occluded_fraction(region, depth) < 0.6
    assert occluded_fraction(segment_color(*render(K, T, [can], TABLE)[:1], DRINK.hsv_ranges)[0],
                             render(K, T, [can], TABLE)[1]) == 0.0
