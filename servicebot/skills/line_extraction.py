"""Line features from a laser scan by split-and-merge, in the least-squares normal form (rho, theta).

A line is the set of points with ``x cos(theta) + y sin(theta) = rho`` (rho >= 0 the distance from the
sensor, theta the direction of the normal). For points with centroid (xm, ym) and deviations dx, dy the
least-squares line is ``theta = 1/2 atan2(-2 sum dx dy, sum(dy^2 - dx^2))``, ``rho = xm cos theta + ym sin
theta``.

Split-and-merge on the scan points, in beam order:

1. break the scan where consecutive points are farther apart than ``gap`` (no line spans a gap);
2. **split**: fit the chord between the two end points of a run; if the farthest point is more than
   ``d0`` from it, split the run there and repeat on both halves;
3. drop runs with fewer than ``n_min`` points, fit each remaining run by least squares;
4. **merge** neighbouring lines whose rho differ by less than ``rho_tol`` and theta by less than
   ``theta_tol``, refitting the union.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from servicebot.skills.pose import wrap_angle


@dataclass(frozen=True)
class LineSegment:
    rho: float
    theta: float
    start: tuple[float, float]  # end points (projections of the first and last point on the line)
    end: tuple[float, float]
    n_points: int

    @property
    def length(self) -> float:
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])


def fit_line(points: np.ndarray) -> tuple[float, float]:
    """Least-squares (rho, theta) of points (N, 2), with rho >= 0 and theta in (-pi, pi]."""
    mean = points.mean(axis=0)
    d = points - mean
    theta = 0.5 * math.atan2(-2.0 * float((d[:, 0] * d[:, 1]).sum()), float((d[:, 1] ** 2 - d[:, 0] ** 2).sum()))
    rho = mean[0] * math.cos(theta) + mean[1] * math.sin(theta)
    if rho < 0:
        rho, theta = -rho, theta + math.pi
    return float(rho), float(wrap_angle(theta))


def scan_to_points(ranges: np.ndarray, angles: np.ndarray, max_range: float = 10.0) -> np.ndarray:
    """Valid returns as (N, 2) points in the sensor frame, in beam order."""
    ranges, angles = np.asarray(ranges, dtype=float), np.asarray(angles, dtype=float)
    valid = np.isfinite(ranges) & (ranges < max_range) & (ranges > 0)
    return np.column_stack([ranges[valid] * np.cos(angles[valid]), ranges[valid] * np.sin(angles[valid])])


def _split(points: np.ndarray, lo: int, hi: int, d0: float, out: list[tuple[int, int]]) -> None:
    """Recursive split of points[lo:hi] by the distance to the chord between its end points."""
    stack = [(lo, hi)]
    while stack:
        lo, hi = stack.pop()
        if hi - lo <= 2:
            out.append((lo, hi))
            continue
        a, b = points[lo], points[hi - 1]
        chord = b - a
        length = float(np.hypot(*chord))
        run = points[lo:hi]
        if length < 1e-9:
            distance = np.hypot(*(run - a).T)
        else:
            distance = np.abs(chord[0] * (run[:, 1] - a[1]) - chord[1] * (run[:, 0] - a[0])) / length
        k = int(np.argmax(distance))
        if distance[k] > d0 and 0 < k < hi - lo - 1:
            stack.append((lo + k, hi))  # the split point starts the second half
            stack.append((lo, lo + k + 1))  # ... and ends the first
        else:
            out.append((lo, hi))


def _segment(points: np.ndarray) -> LineSegment:
    rho, theta = fit_line(points)
    normal = np.array([math.cos(theta), math.sin(theta)])

    def project(p):
        q = p - (p @ normal - rho) * normal
        return float(q[0]), float(q[1])

    return LineSegment(rho, theta, project(points[0]), project(points[-1]), len(points))


def split_and_merge(points: np.ndarray, d0: float = 0.05, n_min: int = 8, rho_tol: float = 0.1,
                    theta_tol: float = math.radians(5), gap: float = 0.3) -> list[LineSegment]:
    """Lines in ``points`` (N, 2, in scan order), as LineSegments in the points' frame."""
    points = np.asarray(points, dtype=float)
    if len(points) < n_min:
        return []
    jumps = np.flatnonzero(np.hypot(*np.diff(points, axis=0).T) > gap) + 1
    bounds = np.concatenate([[0], jumps, [len(points)]])
    runs: list[tuple[int, int]] = []
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        pieces: list[tuple[int, int]] = []
        _split(points, int(lo), int(hi), d0, pieces)
        runs += sorted(pieces)
    runs = [(lo, hi) for lo, hi in runs if hi - lo >= n_min]
    # Merge neighbours that describe the same line.
    merged: list[tuple[list[np.ndarray], float, float]] = []
    for lo, hi in runs:
        chunk = points[lo:hi]
        rho, theta = fit_line(chunk)
        if merged:
            last_chunks, last_rho, last_theta = merged[-1]
            if abs(rho - last_rho) < rho_tol and abs(wrap_angle(theta - last_theta)) < theta_tol:
                chunks = last_chunks + [chunk]
                merged[-1] = (chunks, *fit_line(np.concatenate(chunks)))
                continue
        merged.append(([chunk], rho, theta))
    # A closed scan (360 deg) may split one line across its first and last run.
    if len(merged) > 2:
        first, last = merged[0], merged[-1]
        if abs(first[1] - last[1]) < rho_tol and abs(wrap_angle(first[2] - last[2])) < theta_tol:
            chunks = last[0] + first[0]
            merged = [(chunks, *fit_line(np.concatenate(chunks)))] + merged[1:-1]
    return [_segment(np.concatenate(chunks)) for chunks, _, _ in merged]


def extract_lines(ranges: np.ndarray, angles: np.ndarray, max_range: float = 10.0, **parameters) -> list[LineSegment]:
    """Split-and-merge straight from a scan (lines in the sensor frame)."""
    return split_and_merge(scan_to_points(ranges, angles, max_range), **parameters)
