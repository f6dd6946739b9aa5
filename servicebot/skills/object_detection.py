"""Object detection on one RGB-D frame: colour regions + depth -> labelled objects with 3D centres.

The pipeline:

1. :func:`~servicebot.skills.color_segmentation.segment_catalog` finds the regions of every catalog colour;
2. the depth image becomes an organised point cloud, and each region's trustworthy points (eroded mask,
   depth outliers removed, :func:`~servicebot.skills.point_cloud.region_points`) are its *visible surface*;
3. PCA of these points (:func:`~servicebot.skills.shape_analysis.analyze_shape`) gives pose and size;
4. the object's centre is estimated from the visible surface and the catalog's shape (below);
5. a label and a confidence: from the optional neural :class:`~servicebot.skills.recognizer.Recognizer`,
   or else from how well the measured size matches the catalog's.

**Why the surface centroid is not the object's centre.** A camera sees only the near side of an object, so
the mean of its points lies in front of the centre, toward the camera. For a cylinder of radius r seen from
the side, points spread evenly across the image width sit on average ``(pi/4) r`` in front of the axis
(``2/3 r`` for a sphere); seen from above, the top cap adds points at the top, pulling the mean upward by
centimetres. So the centre is corrected toward the axis along the viewing ray, by fitting the catalog's
known radius to the surface instead of guessing the offset:

* **cylinder**: the axis direction is "up" for a standing can (the catalog height along up tells standing
  from lying) or the horizontal main PCA axis for a lying one. Projected on the plane across the axis, the
  side points lie on a circle of the known radius; Gauss-Newton on ``|q_i - c| - r`` (started at the
  surface centroid moved by ``r`` along the viewing ray) finds the axis, with a trimmed refit to drop top-cap
  points inside the circle. Along the axis, a standing can's centre is half its height below its top.
* **sphere**: the same fit in 3D with the known radius.
* **box** (or unknown shape): the surface centroid moved along the viewing ray by half the box's depth.

On clean synthetic frames at 0.6-1.5 m this lands within a few millimetres of the true centre.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from servicebot.skills.camera import CameraIntrinsics
from servicebot.skills.color_segmentation import Region, bgr_to_hsv, clean_mask, connected_regions, hsv_mask
from servicebot.skills.plane_fitting import ransac_plane
from servicebot.skills.point_cloud import masked_points, organized_cloud, region_points, to_base_and_map
from servicebot.skills.recognizer import Recognizer, region_features
from servicebot.skills.shape_analysis import ShapeEstimate, analyze_shape

#: In the optical frame (y down), image-up: the fallback "up" when nothing better is known.
IMAGE_UP = np.array([0.0, -1.0, 0.0])


@dataclass(frozen=True)
class Detection:
    """One object found in a frame. Positions are metres in the camera's optical frame."""

    label: str
    confidence: float
    pixel_centroid: tuple[float, float]  # (u, v), pixel centres at integer + 0.5
    bbox: tuple[int, int, int, int]  # x, y, width, height
    area_px: int
    position: np.ndarray  # estimated centre of the object (3,)
    surface_centroid: np.ndarray  # mean of the visible surface points (3,)
    shape: ShapeEstimate  # PCA pose (standing / lying / round), height, width
    point_count: int
    touches_border: bool
    mask: np.ndarray  # boolean (H, W)
    position_base: np.ndarray | None = None  # the centre in the base frame, when T_base_camera was given
    position_map: np.ndarray | None = None  # ... and in the map frame, when T_map_base was given too

    @property
    def distance(self) -> float:
        return float(np.linalg.norm(self.position))


def up_in_camera(T_base_camera: np.ndarray) -> np.ndarray:
    """The base frame's z axis expressed in the camera frame (third row of the camera-to-base rotation)."""
    return np.asarray(T_base_camera, dtype=float)[2, :3].copy()


def up_from_support_plane(cloud: np.ndarray, rng: np.random.Generator | int | None = 0,
                          max_points: int = 20000) -> np.ndarray | None:
    """Estimate "up" as the normal (toward the camera) of the dominant plane in view, e.g. the table."""
    points = cloud.reshape(-1, 3)
    points = points[np.isfinite(points).all(axis=1)]
    if len(points) < 100:
        return None
    rng = np.random.default_rng(rng)
    if len(points) > max_points:
        points = points[rng.choice(len(points), max_points, replace=False)]
    plane, _ = ransac_plane(points, rng, threshold=0.01, iterations=100)
    return plane.normal


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def fit_circle_known_radius(q: np.ndarray, radius: float, start: np.ndarray, iterations: int = 15,
                            trim_after: int = 4, min_tolerance: float = 0.002) -> np.ndarray:
    """Centre of a circle of known ``radius`` through 2-D points ``q`` (N, 2), by Gauss-Newton.

    After ``trim_after`` iterations, points whose residual exceeds 3 robust sigmas (at least
    ``min_tolerance`` metres) are dropped, so points inside the circle (a can's top) stop pulling the centre.
    """
    return _fit_known_radius(q, radius, start, iterations, trim_after, min_tolerance)


def fit_sphere_known_radius(points: np.ndarray, radius: float, start: np.ndarray, iterations: int = 15,
                            trim_after: int = 4, min_tolerance: float = 0.002) -> np.ndarray:
    """Centre of a sphere of known ``radius`` through (N, 3) points, by trimmed Gauss-Newton."""
    return _fit_known_radius(points, radius, start, iterations, trim_after, min_tolerance)


def _fit_known_radius(points, radius, start, iterations, trim_after, min_tolerance):
    centre = np.asarray(start, dtype=float).copy()
    active = points
    for iteration in range(iterations):
        offsets = active - centre
        distances = np.maximum(np.linalg.norm(offsets, axis=1), 1e-9)
        residuals = distances - radius
        jacobian = -offsets / distances[:, None]  # d residual / d centre
        step, *_ = np.linalg.lstsq(jacobian, -residuals, rcond=None)
        centre = centre + step
        if iteration + 1 == trim_after:
            residuals = np.linalg.norm(points - centre, axis=1) - radius
            sigma = 1.4826 * np.median(np.abs(residuals - np.median(residuals)))
            keep = np.abs(residuals) <= max(3 * sigma, min_tolerance)
            if keep.sum() >= points.shape[1] + 1:
                active = points[keep]
        if np.linalg.norm(step) < 1e-7:
            break
    return centre


def cylinder_center(points: np.ndarray, radius: float, height: float, up: np.ndarray, shape: ShapeEstimate,
                    silhouette_points: np.ndarray | None = None) -> tuple[np.ndarray, str]:
    """Centre of a cylinder of known size from its visible surface points; also "standing" or "lying".

    ``points`` are the trusted (eroded-mask) surface points that fit the axis. ``silhouette_points``, all the
    points of the un-eroded mask, locate the top of a standing can: erosion would shave a few millimetres
    off it, and points that do not lie on the fitted cylinder (background seen past the rim) are ignored.
    """
    up = _unit(np.asarray(up, dtype=float))
    standing = shape.height > (height + 2 * radius) / 2
    if standing:
        axis = up
    else:
        axis = shape.main_axis - (shape.main_axis @ up) * up
        axis = _unit(axis) if np.linalg.norm(axis) > 1e-6 else _unit(np.cross(up, [1.0, 0.0, 0.0]))
    # An orthonormal basis (e1, e2) of the plane across the axis.
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = _unit(np.cross(axis, helper))
    e2 = np.cross(axis, e1)
    basis = np.stack([e1, e2], axis=1)
    across = points @ basis
    along = points @ axis
    surface = points.mean(axis=0)
    ray = _unit(surface) @ basis  # the viewing ray across the axis: the centre lies further along it
    ray = ray / np.linalg.norm(ray) if np.linalg.norm(ray) > 1e-6 else np.array([1.0, 0.0])
    centre_2d = fit_circle_known_radius(across, radius, across.mean(axis=0) + radius * ray)
    if standing:
        rim = points if silhouette_points is None else silhouette_points
        radial = np.linalg.norm(rim @ basis - centre_2d, axis=1)
        on_can = rim[radial <= radius + 0.005]
        top = np.percentile((on_can if len(on_can) >= 3 else points) @ axis, 99.5)
        centre_along = top - height / 2
    else:
        low, high = np.percentile(along, [1, 99])
        centre_along = (low + high) / 2
    return basis @ centre_2d + centre_along * axis, "standing" if standing else "lying"


def sphere_center(points: np.ndarray, radius: float) -> np.ndarray:
    surface = points.mean(axis=0)
    return fit_sphere_known_radius(points, radius, surface + (2 / 3) * radius * _unit(surface))


def box_center(points: np.ndarray, size: tuple[float, float, float]) -> np.ndarray:
    """Visible-face centroid moved along the viewing ray by half the box's smaller horizontal side."""
    surface = points.mean(axis=0)
    return surface + 0.5 * min(size[0], size[1]) * _unit(surface)


def estimate_center(points: np.ndarray, object_type, up: np.ndarray, shape: ShapeEstimate,
                    silhouette_points: np.ndarray | None = None) -> tuple[np.ndarray, str]:
    """The object's centre (camera frame) from its visible surface and its catalog type; and its pose."""
    if object_type.shape == "cylinder":
        return cylinder_center(points, object_type.radius, object_type.height, up, shape, silhouette_points)
    if object_type.shape == "sphere":
        return sphere_center(points, object_type.radius), "round"
    return box_center(points, object_type.size), shape.pose


def size_confidence(shape: ShapeEstimate, object_type, pose: str, tolerance: float = 0.3) -> float:
    """How well the measured height and width match the catalog's, as exp(-sum(log ratio^2) / (2 tol^2))."""
    sx, sy, sz = object_type.size
    if object_type.shape == "sphere":
        # Seen from above only part of a sphere's height is visible; its width always is.
        return float(np.exp(-np.log(max(shape.width, 1e-3) / (2 * object_type.radius)) ** 2 / (2 * tolerance ** 2)))
    if object_type.shape == "cylinder" and pose == "lying":
        expected = (2 * object_type.radius, sz)  # height across, width along the lying axis
    else:
        expected = (sz, max(sx, sy))
    measured = (max(shape.height, 1e-3), max(shape.width, 1e-3))
    log_ratios = np.log(np.array(measured) / np.array(expected))
    return float(np.exp(-np.sum(log_ratios ** 2) / (2 * tolerance ** 2)))


def detect_objects(bgr: np.ndarray, depth: np.ndarray, intrinsics: CameraIntrinsics, catalog: Mapping[str, object],
                   up: np.ndarray | None = None, recognizer: Recognizer | None = None,
                   names: list[str] | None = None, min_area: int = 40, min_points: int = 20,
                   min_confidence: float = 0.2, erode_pixels: int = 2,
                   rng: np.random.Generator | int | None = 0) -> list[Detection]:
    """Every catalog object (or only ``names``) visible in an RGB-D frame, most confident first.

    ``up``: the world's up direction in the camera frame (:func:`up_in_camera` of ``T_base_camera``); when
    None it is the normal of the dominant plane in view (RANSAC, seeded by ``rng``). With a ``recognizer``
    the network names each colour region (and may reject it as a class not in the catalog); without one the
    colour range names it and the size match gives the confidence.
    """
    hsv = bgr_to_hsv(bgr)
    cloud = organized_cloud(depth, intrinsics)
    if up is None:
        up = up_from_support_plane(cloud, rng)
        if up is None:
            up = IMAGE_UP
    up = _unit(np.asarray(up, dtype=float))
    selected = list(catalog) if names is None else list(names)
    detections: list[Detection] = []
    for colour_name in selected:
        mask = clean_mask(hsv_mask(hsv, catalog[colour_name].hsv_ranges))
        for region in connected_regions(mask, colour_name, min_area):
            detection = _detect_region(region, hsv, cloud, intrinsics, catalog, up, recognizer, min_points,
                                       erode_pixels)
            if detection is not None and detection.confidence >= min_confidence:
                detections.append(detection)
    detections.sort(key=lambda d: -d.confidence)
    return detections


def detect_in_frame(bgr: np.ndarray, depth: np.ndarray, intrinsics: CameraIntrinsics,
                    catalog: Mapping[str, object], T_base_camera: np.ndarray, T_map_base: np.ndarray | None = None,
                    **options) -> list[Detection]:
    """:func:`detect_objects` with "up" taken from ``T_base_camera`` and every centre also expressed in the
    base frame (and in the map frame when ``T_map_base`` is given): what a mission step needs.

    With a simulator frame: ``detect_in_frame(img.bgr, img.depth, img.intrinsics, catalog,
    img.base_from_camera, T_map_base)``.
    """
    detections = detect_objects(bgr, depth, intrinsics, catalog, up=up_in_camera(T_base_camera), **options)
    located = []
    for detection in detections:
        in_base, in_map = to_base_and_map(detection.position, T_base_camera, T_map_base)
        located.append(replace(detection, position_base=in_base, position_map=in_map))
    return located


def _detect_region(region: Region, hsv, cloud, intrinsics, catalog, up, recognizer, min_points,
                   erode_pixels) -> Detection | None:
    # Work on the region's bounding box (plus a margin for the erosion): much less to index than the frame.
    x, y, w, h = region.bbox
    rows = slice(max(y - 2, 0), y + h + 2)
    cols = slice(max(x - 2, 0), x + w + 2)
    crop_cloud, crop_mask = cloud[rows, cols], region.mask[rows, cols]
    points = region_points(crop_cloud, crop_mask, erode_pixels)
    if len(points) < min_points:
        return None
    shape = analyze_shape(points, up)
    label, confidence = region.label, None
    if recognizer is not None:
        label, confidence = recognizer.classify(region_features(hsv[rows, cols], crop_mask, points, up,
                                                                intrinsics.fx))
        if label not in catalog:
            return None  # the network says this region is none of the catalog's objects
    object_type = catalog[label]
    position, pose = estimate_center(points, object_type, up, shape, masked_points(crop_cloud, crop_mask))
    if confidence is None:
        confidence = size_confidence(shape, object_type, pose)
        if region.touches_border:
            confidence *= 0.8  # part of the object may be outside the frame
    return Detection(label, confidence, region.centroid, region.bbox, region.area, position, points.mean(axis=0),
                     shape, len(points), region.touches_border, region.mask)
