"""Colour segmentation on synthetic images with known answers."""
import cv2
import numpy as np
import pytest

from servicebot.house import ASSETS, load_catalog
from servicebot.skills.color_segmentation import (bgr_to_hsv, clean_mask, connected_regions, hsv_mask,
                                                  segment_catalog, segment_color, split_wrapping_range)

# The objects perception looks for; the catalog's clutter entries are for the sim-trained recognizer.
CATALOG = {n: t for n, t in load_catalog(ASSETS / "objects.yaml").items() if n in ("drink", "pringles", "apple")}


def bgr_of(rgb01):
    return tuple(int(round(c * 255)) for c in rgb01[::-1])


def disc_mask(shape, center, radius):
    """Pixels whose centre (integer + 0.5) lies inside the disc."""
    v, u = np.mgrid[0:shape[0], 0:shape[1]] + 0.5
    return (u - center[0]) ** 2 + (v - center[1]) ** 2 <= radius ** 2


def grey_image(h=480, w=640):
    return np.full((h, w, 3), 128, dtype=np.uint8)


def test_disc_centroid_area_and_bbox():
    image = grey_image()
    mask = disc_mask(image.shape[:2], (200.3, 150.7), 30.0)
    image[mask] = bgr_of(CATALOG["drink"].color)
    regions = segment_color(image, CATALOG["drink"].hsv_ranges, "drink")
    assert len(regions) == 1
    region = regions[0]
    assert region.centroid == pytest.approx((200.3, 150.7), abs=0.05)
    assert region.area == pytest.approx(np.pi * 30 ** 2, rel=0.01)
    x, y, w, h = region.bbox
    assert (x, y, w, h) == (170, 121, 60, 60)  # pixel i is inside when |i + 0.5 - centre| <= 30
    assert region.mask.sum() == region.area and (region.mask & ~mask).sum() == 0


def test_wrapping_range_is_split_in_two():
    assert split_wrapping_range(((170, 120, 40), (5, 255, 255))) == [((170, 120, 40), (179, 255, 255)),
                                                                      ((0, 120, 40), (5, 255, 255))]
    assert split_wrapping_range(((10, 200, 50), (20, 255, 255))) == [((10, 200, 50), (20, 255, 255))]


def test_wrap_around_red_hues_on_both_ends():
    hsv = np.zeros((60, 300, 3), dtype=np.uint8)
    for i, hue in enumerate([176, 2, 90, 10, 179]):  # red, red, green, orange, red
        hsv[:, i * 60:(i + 1) * 60] = (hue, 230, 200)
    mask = hsv_mask(hsv, CATALOG["apple"].hsv_ranges) > 0
    inside = [mask[:, i * 60:(i + 1) * 60].all() for i in range(5)]
    outside = [not mask[:, i * 60:(i + 1) * 60].any() for i in range(5)]
    assert inside == [True, True, False, False, True]
    assert outside == [False, False, True, True, False]
    # Without the split, OpenCV's inRange with low H > high H selects nothing: the wrap matters.
    (lo, hi), = CATALOG["apple"].hsv_ranges
    assert not cv2.inRange(hsv, np.array(lo, np.uint8), np.array(hi, np.uint8)).any()


def test_close_colours_touching_are_separated():
    image = grey_image()
    drink = disc_mask(image.shape[:2], (300.0, 240.0), 40.0)
    apple = disc_mask(image.shape[:2], (379.0, 240.0), 40.0) & ~drink  # touching the drink's disc
    image[drink] = bgr_of(CATALOG["drink"].color)
    image[apple] = bgr_of(CATALOG["apple"].color)
    found = segment_catalog(image, CATALOG)
    assert set(found) == {"drink", "pringles", "apple"}
    assert found["pringles"] == []
    (d,), (a,) = found["drink"], found["apple"]
    assert d.centroid == pytest.approx((300.0, 240.0), abs=0.5)
    assert a.centroid[0] == pytest.approx(379.0, abs=1.0)
    assert (d.mask & apple).sum() == 0 and (a.mask & drink).sum() == 0


def test_shading_keeps_the_hue():
    """A darker (shadowed) half of the same object is still the object: hue and saturation are kept."""
    image = grey_image()
    mask = disc_mask(image.shape[:2], (320.0, 240.0), 50.0)
    bright = np.array(bgr_of(CATALOG["pringles"].color), dtype=float)
    image[mask] = bright.astype(np.uint8)
    left = mask.copy()
    left[:, 320:] = False
    image[left] = (bright * 0.45).astype(np.uint8)
    (region,) = segment_color(image, CATALOG["pringles"].hsv_ranges)
    assert region.area == mask.sum()


def test_speckles_removed_and_small_regions_filtered():
    rng = np.random.default_rng(3)
    image = grey_image()
    rows, cols = rng.integers(0, 480, 300), rng.integers(0, 640, 300)
    image[rows, cols] = bgr_of(CATALOG["drink"].color)  # isolated pixels of the right colour
    image[100:104, 100:104] = bgr_of(CATALOG["drink"].color)  # 16 pixels: below min_area
    raw = hsv_mask(bgr_to_hsv(image), CATALOG["drink"].hsv_ranges)
    assert raw.sum() // 255 > 300
    assert clean_mask(raw).sum() // 255 <= 16
    assert segment_color(image, CATALOG["drink"].hsv_ranges, min_area=30) == []


def test_regions_sorted_by_area_and_border_flag():
    mask = np.zeros((100, 200), dtype=np.uint8)
    mask[10:20, 10:20] = 255
    mask[50:100, 150:200] = 255  # touches the bottom-right corner
    regions = connected_regions(mask, "x", min_area=10)
    assert [r.area for r in regions] == [2500, 100]
    assert regions[0].touches_border and not regions[1].touches_border
