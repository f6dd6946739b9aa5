"""Path smoothing by gradient descent on the course's cost, with a free-space check.

A grid path ``q`` zig-zags from cell to cell. The smoothed path ``p`` minimises

    J(p) = a/2 sum_i |p_i - p_{i-1}|^2 + b/2 sum_i |p_i - q_i|^2

(a pulls each point towards its neighbours, b keeps it near the original); the end points stay fixed.
Gradient descent with ``grad_i = a (2 p_i - p_{i-1} - p_{i+1}) + b (p_i - q_i)`` and ``p <- p - step *
grad`` runs until the total change of one iteration is below ``tol``. Each iteration updates every point
at once (numpy), not point by point.

Smoothing cuts corners, so :func:`smooth_path_safe` checks the result against the inflated map and, if
any segment crosses an obstacle cell, retries with a smaller ``a`` (less smoothing) down to the
original path, which is free by construction.
"""
from __future__ import annotations

import numpy as np

from servicebot.skills.costmap import free_mask
from servicebot.skills.gridmap import GridMap


def smooth_path(path: np.ndarray, a: float = 0.9, b: float = 0.1, step: float = 0.1, tol: float = 1e-5,
                max_iterations: int = 20000) -> np.ndarray:
    """Gradient descent on J; returns a new (N, 2) array with the same end points."""
    q = np.asarray(path, dtype=float)
    p = q.copy()
    if len(p) < 3:
        return p
    for _ in range(max_iterations):
        gradient = a * (2 * p[1:-1] - p[:-2] - p[2:]) + b * (p[1:-1] - q[1:-1])
        p[1:-1] -= step * gradient
        if step * np.abs(gradient).sum() < tol:
            break
    return p


def segments_free(path: np.ndarray, grid: GridMap, spacing: float | None = None,
                  free: np.ndarray | None = None) -> bool:
    """Whether every segment of a world path stays on free cells (sampled every quarter cell).

    ``free`` may pass a precomputed :func:`~servicebot.skills.costmap.free_mask` of ``grid``.
    """
    path = np.asarray(path, dtype=float)
    if len(path) == 0:
        return True
    spacing = spacing or grid.resolution / 4
    free = free_mask(grid) if free is None else free
    pieces = [path[:1]]
    for p0, p1 in zip(path[:-1], path[1:]):
        n = max(int(np.ceil(np.linalg.norm(p1 - p0) / spacing)), 1)
        pieces.append(p0 + (p1 - p0) * (np.arange(1, n + 1) / n)[:, None])
    points = np.concatenate(pieces)
    cells = grid.world_to_cell(points)
    inside = grid.in_bounds(cells)
    if not inside.all():
        return False
    return bool(free[cells[:, 0], cells[:, 1]].all())


def smooth_path_safe(path: np.ndarray, inflated: GridMap, a: float = 0.9, b: float = 0.1, step: float = 0.1,
                     tol: float = 1e-5, attempts: int = 6) -> tuple[np.ndarray, float]:
    """Smooth, then check on the inflated map; halve ``a`` until the path is free.

    Returns (path, the a that was used); a = 0 means the original path came back unchanged.
    """
    path = np.asarray(path, dtype=float)
    free = free_mask(inflated)
    weight = a
    for _ in range(attempts):
        smoothed = smooth_path(path, weight, b, step, tol)
        if segments_free(smoothed, inflated, free=free):
            return smoothed, weight
        weight /= 2
    return path.copy(), 0.0


def curvature(path: np.ndarray) -> float:
    """Sum of squared second differences: how much a path bends (0 for a straight, even path)."""
    path = np.asarray(path, dtype=float)
    if len(path) < 3:
        return 0.0
    return float((np.diff(path, n=2, axis=0) ** 2).sum())


def resample_path(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points every ``spacing`` metres along the path (end point kept): waypoints for the controller."""
    path = np.asarray(path, dtype=float)
    if len(path) < 2:
        return path.copy()
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    s = np.append(np.arange(spacing, arc[-1], spacing), arc[-1])
    return np.column_stack([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])])
