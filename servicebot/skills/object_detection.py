"""Object detection on one RGB-D frame: colour regions + depth -> labelled objects with 3D centres.

The pipeline:

1. colour segmentation finds the regions of every catalog colour, and a region spanning two objects at
   different depths (a same-coloured thing in front of another) is split by 3D clustering
   (:func:`split_region_by_depth`);
2. the depth image becomes an organised point cloud, and each region's trustworthy points (eroded mask,
   depth outliers removed, :func:`~servicebot.skills.point_cloud.region_points`) are its *visible surface*;
3. PCA of these points (:func:`~servicebot.skills.shape_analysis.analyze_shape`) gives pose and size;
4. the object's centre is estimated from the visible surface and the catalog's shape (below);
5. a label and a confidence: from the optional neural :class:`~servicebot.skills.recognizer.Recognizer`,
   or else from how well the measured size matches the catalog's (a region cut by the image border or
   hidden in part by something in front, :func:`is_occluded`, gets at least ``PARTIAL_CONFIDENCE``: its size
   cannot be checked, and a search can centre it and look again).

**Why the surface centroid is not the object's centre.** A camera sees only the near side of an object, so
the mean of its points lies in front of the centre, toward the camera. For a cylinder of radius r seen from
the side, points spread evenly across the image width sit on average ``(pi/4) r`` in front of the axis
(``2/3 r`` for a sphere); seen from above, the top cap adds points at the top, pulling the mean upward by
centimetres. So the centre is corrected toward the axis along the viewing ray, by fitting the catalog's
known radius to the surface instead of guessing the offset:

* **cylinder**: the axis direction is "up" for a standing can or the horizontal main PCA axis for a lying
  one (standing when the points are taller along up than halfway between the catalog's height and
  diameter, or when they show no length at all, as a can whose side is hidden). Projected on the plane
  across the axis, the side points lie on a circle of the known radius and the top-cap points inside it;
  Gauss-Newton on ``|q_i - c| - r`` for side points and ``max(0, |q_i - c| - r)`` for cap points (started
  at the surface centroid moved by ``r`` along the viewing ray), with a trimmed refit, finds the axis.
  Along the axis, a standing can's centre is half its height below its top (taken from the un-eroded mask's
  points that lie on the fitted can, so erosion does not shave the top off).
* **sphere**: the same fit in 3D with the known radius.
* **box** (or unknown shape): the surface centroid moved along the viewing ray by half its smaller side.

On synthetic frames at 0.6-1.5 m (1 mm depth noise) and on PyBullet renders this lands within a few
millimetres of the true centre, where the surface centroid is about 3 cm off.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

import cv2
import numpy as np

from servicebot.skills.camera import CameraIntrinsics
from servicebot.skills.color_segmentation import Region, bgr_to_hsv, clean_mask, connected_regions, hsv_mask
from servicebot.skills.plane_fitting import euclidean_clusters, ransac_plane
from servicebot.skills.point_cloud import (masked_points, organized_cloud, region_points, to_base_and_map,
                                           window_cloud)
from servicebot.skills.recognizer import Recognizer, region_features
from servicebot.skills.shape_analysis import ShapeEstimate, analyze_shape

#: Regions with more trusted points are thinned (every k-th point) before PCA and the model fits.
MAX_FIT_POINTS = 2500
#: Confidence floor of a colour region cut by the image border or occluded (without a recognizer).
PARTIAL_CONFIDENCE = 0.25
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
    pose: str  # "standing" | "lying" | "round", from the catalog shape's fit
    shape: ShapeEstimate  # what PCA says: main axis, height, width (its own pose guess ignores the catalog)
    point_count: int
    touches_border: bool
    mask: np.ndarray  # boolean (H, W)
    occluded: bool = False  # something in front hides part of it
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


def fit_circle_known_radius(q: np.ndarray, radius: float, start: np.ndarray, inside: np.ndarray | None = None,
                            iterations: int = 15, trim_after: int = 4, min_tolerance: float = 0.002) -> np.ndarray:
    """Centre of a circle of known ``radius`` through 2-D points ``q`` (N, 2), by Gauss-Newton.

    ``inside`` (M, 2) are points known to lie within the circle, not on it (a can's top seen from above):
    each adds the one-sided residual ``max(0, |p - c| - r)``. After ``trim_after`` iterations, points whose
    residual exceeds 3 robust sigmas (at least ``min_tolerance`` metres) are dropped from the fit.
    """
    return _fit_known_radius(q, radius, start, inside, iterations, trim_after, min_tolerance)


def fit_sphere_known_radius(points: np.ndarray, radius: float, start: np.ndarray, iterations: int = 15,
                            trim_after: int = 4, min_tolerance: float = 0.002) -> np.ndarray:
    """Centre of a sphere of known ``radius`` through (N, 3) points, by trimmed Gauss-Newton."""
    return _fit_known_radius(points, radius, start, None, iterations, trim_after, min_tolerance)


def _fit_known_radius(points, radius, start, inside, iterations, trim_after, min_tolerance):
    centre = np.asarray(start, dtype=float).copy()
    dims = len(centre)
    inside = np.empty((0, dims)) if inside is None else inside
    active = points
    for iteration in range(iterations):
        offsets = np.vstack([active, inside]) - centre
        distances = np.maximum(np.linalg.norm(offsets, axis=1), 1e-9)
        residuals = distances - radius
        residuals[len(active):] = np.maximum(residuals[len(active):], 0.0)  # one-sided for inside points
        jacobian = -offsets / distances[:, None]  # d residual / d centre
        jacobian[len(active):][residuals[len(active):] == 0] = 0.0
        # Gauss-Newton step from the normal equations (2x2 or 3x3), slightly damped for flat directions.
        normal = jacobian.T @ jacobian
        step = np.linalg.solve(normal + 1e-9 * (np.trace(normal) + 1) * np.eye(dims), -jacobian.T @ residuals)
        centre = centre + step
        if iteration + 1 == trim_after and len(points) > dims:
            residuals = np.linalg.norm(points - centre, axis=1) - radius
            sigma = 1.4826 * np.median(np.abs(residuals - np.median(residuals)))
            keep = np.abs(residuals) <= max(3 * sigma, min_tolerance)
            if keep.sum() >= dims + 1:
                active = points[keep]
        if np.linalg.norm(step) < 1e-7:
            break
    return centre


#: Points this close below a standing can's top (m) count as its top cap: inside the circle, not on it.
CAP_BAND = 0.006


def cylinder_center(points: np.ndarray, radius: float, height: float, up: np.ndarray, shape: ShapeEstimate,
                    silhouette_points: np.ndarray | None = None) -> tuple[np.ndarray, str]:
    """Centre of a cylinder of known size from its visible surface points; also "standing" or "lying".

    ``points`` are the trusted (eroded-mask) surface points that fit the axis. ``silhouette_points``, all the
    points of the un-eroded mask, locate the top of a standing can: erosion would shave a few millimetres
    off it, and points that do not lie on the fitted cylinder (background seen past the rim) are ignored.
    """
    up = _unit(np.asarray(up, dtype=float))
    # A standing can is never wider across up than its diameter, whatever part of it is hidden; a lying one
    # is as wide as it is long (unless seen end-on, when it is also short along up).
    standing = shape.width <= 2 * radius * 1.3 or shape.height > (height + 2 * radius) / 2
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
    if standing:
        in_cap = along >= np.percentile(along, 99.5) - CAP_BAND
        side, cap = across[~in_cap], across[in_cap]
        # Seen from above the cap's centroid is near the axis; with little side visible it is the best start.
        start = cap.mean(axis=0) if len(side) < 30 else across.mean(axis=0) + radius * ray
        centre_2d = fit_circle_known_radius(side, radius, start, inside=cap)
        rim = points if silhouette_points is None else silhouette_points
        radial = np.linalg.norm(rim @ basis - centre_2d, axis=1)
        on_can = rim[radial <= radius + 0.005]
        top = np.percentile((on_can if len(on_can) >= 3 else points) @ axis, 99.5)
        centre_along = top - height / 2
    else:
        centre_2d = fit_circle_known_radius(across, radius, across.mean(axis=0) + radius * ray)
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
        # Seen from above a lying can shows between its upper half (r) and all of its diameter (2 r) along
        # up; its width is its length along the axis.
        expected = (1.5 * object_type.radius, sz)
    else:
        expected = (sz, max(sx, sy))
    measured = (max(shape.height, 1e-3), max(shape.width, 1e-3))
    log_ratios = np.log(np.array(measured) / np.array(expected))
    return float(np.exp(-np.sum(log_ratios ** 2) / (2 * tolerance ** 2)))


def occluded_fraction(region: Region, depth: np.ndarray, ring_pixels: int = 2, margin: float = 0.02) -> float:
    """The fraction of the pixels just outside the region's outline (a ring ``ring_pixels`` wide) that are
    closer to the camera than the region's nearest points (5th depth percentile) minus ``margin``: 0 for an
    object standing free, up to about a half for one mostly hidden behind something."""
    x, y, w, h = region.bbox
    y0, x0 = max(y - ring_pixels, 0), max(x - ring_pixels, 0)
    y1, x1 = min(y + h + ring_pixels, depth.shape[0]), min(x + w + ring_pixels, depth.shape[1])
    mask = region.mask[y0:y1, x0:x1]
    window = depth[y0:y1, x0:x1]
    inside = window[mask & (window > 0)]
    if len(inside) == 0:
        return 0.0
    kernel = np.ones((2 * ring_pixels + 1, 2 * ring_pixels + 1), np.uint8)
    ring = cv2.dilate(mask.astype(np.uint8), kernel).astype(bool) & ~mask
    around = window[ring]
    valid = around > 0
    if not valid.any():
        return 0.0
    return float((around[valid] < np.percentile(inside, 5) - margin).mean())


def is_occluded(region: Region, depth: np.ndarray, ring_pixels: int = 2, margin: float = 0.02,
                min_fraction: float = 0.05) -> bool:
    """Whether something in front hides part of the region: at least ``min_fraction`` of the pixels just
    outside its outline are closer to the camera than the region's nearest points (minus ``margin``),
    :func:`occluded_fraction`.

    An occluded object, like one cut by the image border, shows less than its size, so neither its height
    nor the size check can be trusted.
    """
    return occluded_fraction(region, depth, ring_pixels, margin) >= min_fraction


def border_cut(region: Region) -> float:
    """How much of the region the image border cuts off: its pixels on the outermost rows and columns of
    the frame over the square root of its area (0 when whole; about 1 when a square region is cut along one
    side)."""
    mask = region.mask
    on_border = mask[0, :].sum() + mask[-1, :].sum() + mask[1:-1, 0].sum() + mask[1:-1, -1].sum()
    return float(on_border / np.sqrt(max(region.area, 1)))


def split_region_by_depth(region: Region, depth: np.ndarray, intrinsics: CameraIntrinsics,
                          tolerance: float = 0.006, min_area: int = 40) -> list[Region]:
    """Split a colour region that covers several objects at different depths (two orange things, one in
    front of the other) into one region per 3D cluster of its points.

    Cheap first test: if no two neighbouring pixels of the region differ in depth by more than 4
    ``tolerance``, the region is one surface and is returned as it is. Otherwise its points are grouped by
    Euclidean clustering (:func:`~servicebot.skills.plane_fitting.euclidean_clusters`, voxels of side
    ``tolerance``: gaps below it always join, gaps above ``2 sqrt(3)`` of it always split). Pixels without
    depth are dropped from the pieces; pieces under ``min_area`` pixels are dropped.
    """
    x, y, w, h = region.bbox
    rows, cols = slice(y, y + h), slice(x, x + w)
    window = depth[rows, cols].astype(float)
    valid = region.mask[rows, cols] & np.isfinite(window) & (window > 0)
    jump = 4 * tolerance
    horizontal = valid[:, 1:] & valid[:, :-1] & (np.abs(np.diff(window, axis=1)) > jump)
    vertical = valid[1:, :] & valid[:-1, :] & (np.abs(np.diff(window, axis=0)) > jump)
    if not (horizontal.any() or vertical.any()):
        return [region]
    cloud = window_cloud(depth, intrinsics, x, y, x + w, y + h)
    pixel_rows, pixel_cols = np.nonzero(valid)
    clusters = euclidean_clusters(cloud[pixel_rows, pixel_cols], tolerance, min_points=min_area)
    if len(clusters) <= 1:
        return [region]
    pieces = []
    for members in clusters:
        r, c = pixel_rows[members] + y, pixel_cols[members] + x
        mask = np.zeros(region.mask.shape, dtype=bool)
        mask[r, c] = True
        bbox = (int(c.min()), int(r.min()), int(c.max() - c.min() + 1), int(r.max() - r.min() + 1))
        pieces.append(Region(region.label, len(members), (float(c.mean() + 0.5), float(r.mean() + 0.5)), bbox, mask))
    return pieces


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
    if depth.shape != (intrinsics.height, intrinsics.width):
        raise ValueError(f"depth image {depth.shape} does not match the camera {intrinsics.height}x{intrinsics.width}")
    if up is None:
        up = up_from_support_plane(organized_cloud(depth, intrinsics), rng)
        if up is None:
            up = IMAGE_UP
    up = _unit(np.asarray(up, dtype=float))
    selected = list(catalog) if names is None else list(names)
    detections: list[Detection] = []
    for colour_name in selected:
        mask = clean_mask(hsv_mask(hsv, catalog[colour_name].hsv_ranges))
        for region in _depth_separated_regions(mask, colour_name, depth, intrinsics, min_area):
            detection = _detect_region(region, hsv, depth, intrinsics, catalog, up, recognizer, min_points,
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


@dataclass(frozen=True)
class RegionCloud:
    """A colour region's 3D evidence: its image window, its trusted points (eroded mask, depth outliers
    dropped, thinned to ``MAX_FIT_POINTS``) and all finite points of its un-eroded mask."""

    rows: slice
    cols: slice
    points: np.ndarray
    silhouette: np.ndarray


def region_cloud(region: Region, depth: np.ndarray, intrinsics: CameraIntrinsics,
                 erode_pixels: int = 2) -> RegionCloud:
    """Back-project only the region's bounding box (plus a margin for the erosion) and pick its points."""
    x, y, w, h = region.bbox
    x0, y0 = max(x - 2, 0), max(y - 2, 0)
    x1, y1 = min(x + w + 2, depth.shape[1]), min(y + h + 2, depth.shape[0])
    rows, cols = slice(y0, y1), slice(x0, x1)
    cloud, mask = window_cloud(depth, intrinsics, x0, y0, x1, y1), region.mask[rows, cols]
    points = region_points(cloud, mask, erode_pixels)
    if len(points) > MAX_FIT_POINTS:  # a near object has many more points than the fits need
        points = points[::int(np.ceil(len(points) / MAX_FIT_POINTS))]
    return RegionCloud(rows, cols, points, masked_points(cloud, mask))


def features_of_region(region: Region, hsv: np.ndarray, depth: np.ndarray, intrinsics: CameraIntrinsics,
                       up: np.ndarray, erode_pixels: int = 2, cloud: RegionCloud | None = None) -> np.ndarray | None:
    """The recognizer's feature vector of a colour region, exactly as detection computes it (None when the
    region has too few points with depth). Training data must come from this function too."""
    cloud = region_cloud(region, depth, intrinsics, erode_pixels) if cloud is None else cloud
    if len(cloud.points) < 3:
        return None
    return region_features(hsv[cloud.rows, cloud.cols], region.mask[cloud.rows, cloud.cols], cloud.points,
                           _unit(np.asarray(up, dtype=float)), intrinsics.fx,
                           occluded_fraction=occluded_fraction(region, depth), border_cut=border_cut(region))


def region_training_samples(bgr: np.ndarray, depth: np.ndarray, intrinsics: CameraIntrinsics,
                            catalog: Mapping[str, object], up: np.ndarray, truth: np.ndarray,
                            names_by_id: Mapping[int, str], none_label: str = "none", min_area: int = 40,
                            min_points: int = 20, purity: float = 0.6) -> tuple[list[np.ndarray], list[str]]:
    """Features and labels of every colour region of a rendered frame, for :func:`train_recognizer`.

    ``truth`` is the renderer's per-pixel object id (PyBullet's segmentation mask, or any id image) and
    ``names_by_id`` maps the ids of catalog objects to their names. A region is labelled with the object
    covering most of its pixels, or ``none_label`` when that is no catalog object (a distractor of the same
    colour) or when no object covers at least ``purity`` of it.
    """
    hsv = bgr_to_hsv(bgr)
    features, labels = [], []
    for colour_name in catalog:
        mask = clean_mask(hsv_mask(hsv, catalog[colour_name].hsv_ranges))
        for region in _depth_separated_regions(mask, colour_name, depth, intrinsics, min_area):
            cloud = region_cloud(region, depth, intrinsics)
            if len(cloud.points) < min_points:
                continue
            ids, counts = np.unique(truth[region.mask], return_counts=True)
            best = int(np.argmax(counts))
            name = names_by_id.get(int(ids[best]), none_label)
            if counts[best] < purity * region.area:
                name = none_label
            features.append(features_of_region(region, hsv, depth, intrinsics, up, cloud=cloud))
            labels.append(name)
    return features, labels


def _depth_separated_regions(mask, label, depth, intrinsics, min_area) -> list[Region]:
    regions = []
    for region in connected_regions(mask, label, min_area):
        regions += split_region_by_depth(region, depth, intrinsics, min_area=min_area)
    return regions


def _detect_region(region: Region, hsv, depth, intrinsics, catalog, up, recognizer, min_points,
                   erode_pixels) -> Detection | None:
    cloud = region_cloud(region, depth, intrinsics, erode_pixels)
    points = cloud.points
    if len(points) < min_points:
        return None
    shape = analyze_shape(points, up)
    label, confidence = region.label, None
    if recognizer is not None:
        label, confidence = recognizer.classify(features_of_region(region, hsv, depth, intrinsics, up, cloud=cloud))
        if label not in catalog:
            return None  # the network says this region is none of the catalog's objects
    object_type = catalog[label]
    occluded = is_occluded(region, depth)
    partial = region.touches_border or occluded
    position, pose = estimate_center(points, object_type, up, shape, cloud.silhouette)
    if confidence is None:
        confidence = size_confidence(shape, object_type, pose)
        if partial:
            # Part of the object is outside the frame or hidden, so its size proves little either way: report
            # it with a modest confidence (PARTIAL_CONFIDENCE at least) so a search can look again.
            confidence = max(0.8 * confidence, PARTIAL_CONFIDENCE)
    return Detection(label, confidence, region.centroid, region.bbox, region.area, position, points.mean(axis=0),
                     pose, shape, len(points), region.touches_border, region.mask, occluded=occluded)
