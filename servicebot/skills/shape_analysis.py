"""Principal component analysis of an object's points: main axis, standing or lying, height and width.

The covariance ``C = (1/N) sum (p - m)(p - m)^T`` of a point cloud is symmetric; its eigenvectors are the
cloud's principal axes and its eigenvalues the variances along them. Sorted ``l1 >= l2 >= l3``:

* the first eigenvector is the *main axis*, the direction the object is longest in;
* one eigenvalue much smaller than the others means the points lie on a **plane** (its eigenvector is the
  plane's normal); two small eigenvalues mean a **line** (the remaining eigenvector is its direction);
  three comparable ones, a volume (a blob). This is the course's reading of PCA.

For an object on a table the world's "up" direction is known (the table's normal or the base's z). An
elongated object (``l1`` clearly above ``l2``) whose main axis is within ``standing_angle`` of up is
*standing*; one whose main axis is nearly horizontal is *lying*; an object with no clear main axis (a sphere,
a cube) is *round*. Height is the extent of the points along up; width the largest horizontal extent; length
the extent along the main axis. Extents use percentiles so that a few stray points do not inflate them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PrincipalAxes:
    """Mean, variances (descending) and unit axes (columns, matching the variances) of a point cloud."""

    mean: np.ndarray
    variances: np.ndarray
    axes: np.ndarray

    @property
    def main_axis(self) -> np.ndarray:
        return self.axes[:, 0]


def principal_axes(points: np.ndarray) -> PrincipalAxes:
    """PCA of (N >= 3, 3) points: eigen-decomposition of their covariance, largest variance first."""
    points = np.asarray(points, dtype=float)
    if len(points) < 3:
        raise ValueError("PCA needs at least 3 points")
    mean = points.mean(axis=0)
    centred = points - mean
    covariance = centred.T @ centred / len(points)
    variances, axes = np.linalg.eigh(covariance)  # ascending
    order = np.argsort(variances)[::-1]
    return PrincipalAxes(mean, np.clip(variances[order], 0.0, None), axes[:, order])


def dimensionality(variances: np.ndarray, small_ratio: float = 0.05) -> str:
    """The course's reading: ``"line"`` (two small eigenvalues), ``"plane"`` (one), ``"volume"`` (none).

    An eigenvalue is small when it is below ``small_ratio`` times the largest one.
    """
    largest = float(variances[0])
    if largest <= 0:
        return "point"
    small = int(np.sum(np.asarray(variances[1:]) < small_ratio * largest))
    return {2: "line", 1: "plane", 0: "volume"}[small]


def extent(values: np.ndarray, trim_percent: float = 1.0) -> float:
    """Spread max - min of 1-D values between the ``trim_percent`` and ``100 - trim_percent`` percentiles."""
    low, high = np.percentile(values, [trim_percent, 100 - trim_percent])
    return float(high - low)


@dataclass(frozen=True)
class ShapeEstimate:
    """What PCA says about an object's points (all lengths in metres, directions unit vectors)."""

    centroid: np.ndarray
    main_axis: np.ndarray
    variances: np.ndarray
    pose: str  # "standing" | "lying" | "round"
    kind: str  # "line" | "plane" | "volume"
    height: float  # extent along up
    width: float  # largest extent across up
    length: float  # extent along the main axis
    elongation: float  # sqrt(l1 / l2): 1 for round objects, larger for elongated ones


def analyze_shape(points: np.ndarray, up: np.ndarray = np.array([0.0, 0.0, 1.0]), standing_angle_deg: float = 30.0,
                  min_elongation: float = 1.25, trim_percent: float = 1.0) -> ShapeEstimate:
    """PCA-based pose and size of one object's (N, 3) points, in any frame where ``up`` is given."""
    points = np.asarray(points, dtype=float)
    up = np.asarray(up, dtype=float)
    up = up / np.linalg.norm(up)
    pca = principal_axes(points)
    main = pca.main_axis
    if main @ up < 0:
        main = -main  # a deterministic sign: the main axis points up when it can
    elongation = float(np.sqrt(pca.variances[0] / max(pca.variances[1], 1e-12)))
    if elongation < min_elongation:
        pose = "round"
    elif abs(main @ up) >= np.cos(np.radians(standing_angle_deg)):
        pose = "standing"
    else:
        pose = "lying"

    centred = points - pca.mean
    height = extent(centred @ up, trim_percent)
    # Width: the largest extent among horizontal directions, found from the PCA of the horizontal components.
    horizontal = centred - np.outer(centred @ up, up)
    h_cov = horizontal.T @ horizontal / len(points)
    h_var, h_axes = np.linalg.eigh(h_cov)
    width = extent(horizontal @ h_axes[:, -1], trim_percent)
    length = extent(centred @ main, trim_percent)
    return ShapeEstimate(pca.mean, main, pca.variances, pose, dimensionality(pca.variances), height, width,
                         length, elongation)
