"""Colour segmentation: which pixels of an image have an object's colour, grouped into regions.

The course's recipe, step by step:

1. Convert BGR to HSV (``cv2.cvtColor``). Hue separates colours independently of how bright the light is,
   which makes a threshold on H (plus a floor on saturation and value) stable under shading.
2. Threshold with ``cv2.inRange`` for each of the object's ranges. OpenCV's hue runs 0-179 and red sits at
   both ends, so a range whose low H is greater than its high H wraps around: it is split into
   ``[low H, 179]`` and ``[0, high H]`` and the two masks are OR-ed.
3. Clean the mask with morphology: an *opening* (erode then dilate) removes isolated speckles, a *closing*
   (dilate then erode) fills small holes such as specular highlights.
4. Group pixels into connected components (``cv2.connectedComponentsWithStats``), drop components smaller
   than ``min_area`` pixels, and report each region's area, bounding box and centroid (the mean of its pixel
   coordinates, what the course computes with ``findNonZero`` + mean).

Pixel coordinates follow :class:`servicebot.skills.camera.CameraIntrinsics`: pixel centres sit at
integer + 0.5, so the region's centroid can be back-projected directly.

The HSV conversion is done once per frame and shared by every object of the catalog; on a 640x480 frame the
whole catalog takes a few milliseconds.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import cv2
import numpy as np

HsvTriple = tuple[int, int, int]
HsvRange = tuple[HsvTriple, HsvTriple]

#: Hue upper bound of OpenCV's 8-bit HSV (H is 0..179).
HUE_MAX = 179


@dataclass(frozen=True)
class Region:
    """One connected region of an object's colour.

    ``centroid`` is (u, v) in pixels with pixel centres at integer + 0.5; ``bbox`` is (x, y, width, height)
    in integer pixel indices; ``mask`` is a boolean image of the frame's size holding only this region.
    """

    label: str
    area: int
    centroid: tuple[float, float]
    bbox: tuple[int, int, int, int]
    mask: np.ndarray

    @property
    def touches_border(self) -> bool:
        """True when the region reaches the image border (the object may be cut off by the frame)."""
        x, y, w, h = self.bbox
        rows, cols = self.mask.shape
        return x == 0 or y == 0 or x + w == cols or y + h == rows


def split_wrapping_range(hsv_range: HsvRange) -> list[HsvRange]:
    """A range whose low hue exceeds its high hue wraps around red: return it as one or two plain ranges."""
    (h_lo, s_lo, v_lo), (h_hi, s_hi, v_hi) = hsv_range
    if h_lo <= h_hi:
        return [((h_lo, s_lo, v_lo), (h_hi, s_hi, v_hi))]
    return [((h_lo, s_lo, v_lo), (HUE_MAX, s_hi, v_hi)), ((0, s_lo, v_lo), (h_hi, s_hi, v_hi))]


def bgr_to_hsv(bgr: np.ndarray) -> np.ndarray:
    """8-bit BGR image -> 8-bit HSV image (H 0-179, S and V 0-255)."""
    if bgr.dtype != np.uint8 or bgr.ndim != 3 or bgr.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) uint8 BGR image, got {bgr.dtype} {bgr.shape}")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)


def hsv_mask(hsv: np.ndarray, ranges: Iterable[HsvRange]) -> np.ndarray:
    """Pixels of ``hsv`` inside any of ``ranges`` (wrap-around hue allowed): uint8 mask, 255 inside."""
    mask = np.zeros(hsv.shape[:2], dtype=np.uint8)
    for hsv_range in ranges:
        for lo, hi in split_wrapping_range(hsv_range):
            mask |= cv2.inRange(hsv, np.array(lo, dtype=np.uint8), np.array(hi, dtype=np.uint8))
    return mask


def clean_mask(mask: np.ndarray, open_size: int = 3, close_size: int = 5) -> np.ndarray:
    """Opening (removes speckles smaller than ``open_size``) then closing (fills holes up to ``close_size``).

    Elliptical structuring elements keep round objects round; a size of 0 or 1 skips that step.
    """
    out = mask
    if open_size > 1:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (open_size, open_size))
        out = cv2.morphologyEx(out, cv2.MORPH_OPEN, kernel)
    if close_size > 1:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (close_size, close_size))
        out = cv2.morphologyEx(out, cv2.MORPH_CLOSE, kernel)
    return out


def connected_regions(mask: np.ndarray, label: str = "", min_area: int = 30,
                      max_regions: int | None = None) -> list[Region]:
    """Connected components (8-connectivity) of ``mask`` with at least ``min_area`` pixels, largest first."""
    binary = (mask > 0).astype(np.uint8)
    # Label only the bounding rectangle of the non-zero pixels: objects cover a small part of a frame.
    x0, y0, width, height = cv2.boundingRect(binary)
    if width == 0 or height == 0:
        return []
    count, labels, stats, centroids = cv2.connectedComponentsWithStats(binary[y0:y0 + height, x0:x0 + width],
                                                                       connectivity=8)
    order = sorted(range(1, count), key=lambda i: -stats[i, cv2.CC_STAT_AREA])
    regions: list[Region] = []
    for i in order:
        area = int(stats[i, cv2.CC_STAT_AREA])
        if area < min_area:
            break
        x, y, w, h = (int(stats[i, k]) for k in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP,
                                                  cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT))
        # OpenCV's centroid puts pixel centres at integers; ours (like the camera model) at integer + 0.5.
        centroid = (float(centroids[i, 0]) + 0.5 + x0, float(centroids[i, 1]) + 0.5 + y0)
        region_mask = np.zeros(mask.shape, dtype=bool)
        region_mask[y0 + y:y0 + y + h, x0 + x:x0 + x + w] = labels[y:y + h, x:x + w] == i
        regions.append(Region(label, area, centroid, (x + x0, y + y0, w, h), region_mask))
        if max_regions is not None and len(regions) >= max_regions:
            break
    return regions


def segment_color(bgr: np.ndarray, ranges: Sequence[HsvRange], label: str = "", min_area: int = 30,
                  open_size: int = 3, close_size: int = 5, hsv: np.ndarray | None = None) -> list[Region]:
    """The whole recipe for one colour: HSV, inRange over ``ranges``, opening/closing, regions >= ``min_area``.

    Pass ``hsv`` when it is already computed (several objects in one frame) to skip the conversion.
    """
    if hsv is None:
        hsv = bgr_to_hsv(bgr)
    mask = clean_mask(hsv_mask(hsv, ranges), open_size, close_size)
    return connected_regions(mask, label, min_area)


def segment_catalog(bgr: np.ndarray, catalog: Mapping[str, object], min_area: int = 30,
                    open_size: int = 3, close_size: int = 5,
                    names: Iterable[str] | None = None) -> dict[str, list[Region]]:
    """Regions of every catalog object (or only ``names``) in view: ``{name: [Region, ...]}``, largest first.

    ``catalog`` maps names to :class:`servicebot.house.ObjectType` (anything with ``.hsv_ranges``). Objects
    with no region in the frame map to an empty list.
    """
    hsv = bgr_to_hsv(bgr)
    selected = list(catalog) if names is None else list(names)
    return {name: segment_color(bgr, catalog[name].hsv_ranges, name, min_area, open_size, close_size, hsv=hsv)
            for name in selected}
