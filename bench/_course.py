"""The course's colour-segmentation recipe, the baseline the perception benchmarks compare against."""
from __future__ import annotations

import cv2
import numpy as np

from servicebot.skills.color_segmentation import split_wrapping_range

_KERNEL = np.ones((3, 3), np.uint8)


def course_mask(bgr: np.ndarray, entry) -> np.ndarray:
    """cvtColor, inRange over the entry's HSV ranges, erode, dilate: the course's mask of one object."""
    hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
    mask = np.zeros(bgr.shape[:2], np.uint8)
    for r in entry.hsv_ranges:
        for lo, hi in split_wrapping_range(r):
            mask |= cv2.inRange(hsv, np.array(lo, np.uint8), np.array(hi, np.uint8))
    return cv2.dilate(cv2.erode(mask, _KERNEL), _KERNEL)
