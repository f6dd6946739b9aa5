"""From a depth image to 3D points, the 3D centroid of a segmented region, and changes of frame.

A depth camera gives, for every pixel (u, v), the distance z along the optical axis. The pinhole model
inverts the projection: ``x = (u - cx) z / fx``, ``y = (v - cy) z / fy``
(:meth:`servicebot.skills.camera.CameraIntrinsics.backproject`), which yields an organised point cloud:
an (H, W, 3) array aligned with the image, so a colour mask selects the object's points directly.

The region's 3D centroid is where the course puts "the object". Two things spoil a plain mean:

* pixels on the silhouette mix the object with the background behind it (a depth edge), and a few of them
  land tens of centimetres away; eroding the mask by a pixel or two drops them;
* the remaining outliers (holes, specks of the same colour elsewhere) are rejected by distance from the
  median depth (a MAD test), and the centroid is the mean of the survivors (or their per-axis median).

Frames: points come out in the camera's optical frame (z forward, x right, y down). A 4x4 homogeneous
transform ``T_target_source`` maps them to another frame, e.g. ``T_base_camera`` to the robot's base and
``T_map_base @ T_base_camera`` to the map; the frame tree that knows these transforms lives elsewhere.
"""
from __future__ import annotations

import cv2
import numpy as np

from servicebot.skills.camera import CameraIntrinsics


def organized_cloud(depth: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Depth (H, W) in metres -> (H, W, 3) optical-frame points; invalid depth gives NaN points."""
    if depth.shape != (intrinsics.height, intrinsics.width):
        raise ValueError(f"depth image {depth.shape} does not match the camera {intrinsics.height}x{intrinsics.width}")
    return intrinsics.backproject(depth)


def window_cloud(depth: np.ndarray, intrinsics: CameraIntrinsics, x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """The organised cloud of the image window ``[y0:y1, x0:x1]`` only: (y1 - y0, x1 - x0, 3).

    A crop of an image is what a camera with the same focal lengths and a principal point shifted by
    (x0, y0) would see, so :meth:`CameraIntrinsics.backproject` of that camera gives the window's points
    without back-projecting the whole frame.
    """
    window = depth[y0:y1, x0:x1]
    camera = CameraIntrinsics(window.shape[1], window.shape[0], intrinsics.fx, intrinsics.fy,
                              intrinsics.cx - x0, intrinsics.cy - y0, intrinsics.near, intrinsics.far)
    return camera.backproject(window)


def masked_points(cloud: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """The finite points of an organised cloud (H, W, 3), optionally only where ``mask`` is true: (N, 3)."""
    points = cloud.reshape(-1, 3) if mask is None else cloud[np.asarray(mask, dtype=bool)]
    return points[np.isfinite(points).all(axis=1)]


def erode_mask(mask: np.ndarray, pixels: int = 2) -> np.ndarray:
    """Shrink a boolean mask by ``pixels`` (3x3 cross steps), dropping the mixed-depth silhouette pixels.

    When the region is so small that erosion would empty it, the original mask is returned.
    """
    mask = np.asarray(mask, dtype=bool)
    if pixels <= 0:
        return mask
    kernel = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    eroded = cv2.erode(mask.astype(np.uint8), kernel, iterations=pixels).astype(bool)
    return eroded if eroded.sum() >= 3 else mask


def reject_depth_outliers(points: np.ndarray, max_mads: float = 3.5, min_tolerance: float = 0.01) -> np.ndarray:
    """Keep points whose depth (z) is within ``max_mads`` median absolute deviations of the median depth.

    ``min_tolerance`` (metres) stops a very flat region (MAD near 0) from rejecting honest points.
    """
    if len(points) == 0:
        return points
    z = points[:, 2]
    median = np.median(z)
    mad = 1.4826 * np.median(np.abs(z - median))  # consistent with a Gaussian sigma
    keep = np.abs(z - median) <= max(max_mads * mad, min_tolerance)
    return points[keep]


def region_points(cloud: np.ndarray, mask: np.ndarray, erode_pixels: int = 2, max_mads: float = 3.5) -> np.ndarray:
    """The trustworthy points of a segmented region: eroded mask, finite depth, depth outliers removed."""
    return reject_depth_outliers(masked_points(cloud, erode_mask(mask, erode_pixels)), max_mads)


def robust_centroid(points: np.ndarray, method: str = "mean") -> np.ndarray:
    """Centroid of (N, 3) points: ``"mean"`` (after outlier rejection) or the per-axis ``"median"``."""
    if len(points) == 0:
        raise ValueError("no valid points to take a centroid of")
    if method == "mean":
        return points.mean(axis=0)
    if method == "median":
        return np.median(points, axis=0)
    raise ValueError(f"unknown centroid method '{method}'; use 'mean' or 'median'")


def region_centroid(depth: np.ndarray, mask: np.ndarray, intrinsics: CameraIntrinsics, erode_pixels: int = 2,
                    method: str = "mean") -> np.ndarray | None:
    """3D centroid (optical frame) of the visible surface under ``mask``; None when no pixel has depth."""
    points = region_points(organized_cloud(depth, intrinsics), mask, erode_pixels)
    if len(points) == 0:
        return None
    return robust_centroid(points, method)


def transform_points(transform: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 homogeneous transform ``T_target_source`` to (N, 3) or (3,) points of the source frame."""
    transform = np.asarray(transform, dtype=float)
    if transform.shape != (4, 4):
        raise ValueError(f"expected a 4x4 homogeneous transform, got shape {transform.shape}")
    points = np.asarray(points, dtype=float)
    return points @ transform[:3, :3].T + transform[:3, 3]


def transform_directions(transform: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Rotate (N, 3) or (3,) direction vectors by the rotation part of a 4x4 transform (no translation)."""
    return np.asarray(vectors, dtype=float) @ np.asarray(transform, dtype=float)[:3, :3].T


def to_base_and_map(point_camera: np.ndarray, T_base_camera: np.ndarray,
                    T_map_base: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """A camera-frame point expressed in the base frame and (when ``T_map_base`` is given) in the map frame."""
    in_base = transform_points(T_base_camera, point_camera)
    in_map = None if T_map_base is None else transform_points(T_map_base, in_base)
    return in_base, in_map


def voxel_downsample(points: np.ndarray, voxel: float) -> np.ndarray:
    """One point (the mean) per occupied cube of side ``voxel``: thins dense clouds before heavier steps."""
    if len(points) == 0:
        return points
    keys = np.floor(points / voxel).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    sums = np.stack([np.bincount(inverse, weights=points[:, k], minlength=len(counts)) for k in range(3)], axis=1)
    return sums / counts[:, None]
