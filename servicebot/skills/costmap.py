"""Map processing for navigation: inflation, the course's cost map, brushfire distances and the GVD.

All four are image operations on the occupancy grid, so they are done with ``scipy.ndimage`` on whole
arrays, never cell by cell:

* **Inflation (dilation).** The robot is planned as a point, so every obstacle grows by the robot's
  radius. The course marks the square neighbourhood ``|k1|, |k2| <= n`` of every occupied cell
  (``n = r_i / resolution``), i.e. a binary dilation with a (2n+1) x (2n+1) square - a maximum filter.
  ``shape="disc"`` grows by the Euclidean radius instead (a little less conservative in diagonals).
* **Cost map.** Around each occupied cell, cell (r+k1, c+k2) gets ``r_c - max(|k1|, |k2|) + 1`` for
  ``max(|k1|, |k2|) <= r_c`` (r_c in cells), keeping the largest value when obstacles overlap. The largest
  value comes from the *nearest* obstacle in the chessboard metric, so the cost map is simply
  ``max(0, r_c + 1 - d8)`` with ``d8`` the chessboard distance transform. A* adds it to the step length so
  paths keep away from walls.
* **Brushfire.** Distance of every free cell to the nearest obstacle, the BFS wavefront from all
  obstacles at once. A BFS with 4 (8) neighbours yields exactly the taxicab (chessboard) distance
  transform, which ``distance_transform_cdt`` computes in two raster passes; ``"euclidean"`` is the exact
  Euclidean transform.
* **Generalized Voronoi diagram.** Cells equidistant from two or more obstacles are the ridges of the
  brushfire map: cells that are a local maximum across the ridge, i.e. along at least one of the four
  line directions (horizontal, vertical, two diagonals) they are >= both neighbours and > one of them.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from servicebot.skills.gridmap import FREE, OCCUPIED, UNKNOWN, GridMap

#: Occupancy values above this are obstacles (the course blocks cells > 40-50).
OCCUPIED_THRESHOLD = 50


def obstacle_mask(grid: GridMap, unknown_is_obstacle: bool = False) -> np.ndarray:
    """Boolean mask of obstacle cells: occupied (> 50) and, optionally, unknown (< 0)."""
    mask = grid.data > OCCUPIED_THRESHOLD
    if unknown_is_obstacle:
        mask |= grid.data < 0
    return mask


def radius_in_cells(radius_m: float, resolution: float) -> int:
    return int(round(radius_m / resolution))


def inflate(grid: GridMap, radius_m: float, shape: str = "square") -> GridMap:
    """The course's dilation: a copy of ``grid`` whose obstacles are grown by ``radius_m``.

    ``shape`` is ``"square"`` (the course: every cell with max(|k1|, |k2|) <= n) or ``"disc"``
    (k1^2 + k2^2 <= n^2). Grown cells become OCCUPIED; the rest keeps its value (free or unknown).
    """
    n = radius_in_cells(radius_m, grid.resolution)
    occupied = obstacle_mask(grid)
    if n <= 0:
        grown = occupied
    elif shape == "square":
        grown = ndimage.maximum_filter(occupied, size=2 * n + 1, mode="constant", cval=False)
    elif shape == "disc":
        k1, k2 = np.mgrid[-n:n + 1, -n:n + 1]
        grown = ndimage.binary_dilation(occupied, structure=k1 ** 2 + k2 ** 2 <= n ** 2)
    else:
        raise ValueError(f"inflation shape must be 'square' or 'disc', got {shape!r}")
    data = grid.data.copy()
    data[grown] = OCCUPIED
    return GridMap(data, grid.resolution, grid.origin)


def cost_map(grid: GridMap, radius_m: float) -> np.ndarray:
    """The course's cost map (int32, same shape as the grid), in cell units.

    cost = r_c - max(|k1|, |k2|) + 1 for the nearest obstacle within ``r_c = radius_m / resolution``
    cells (chessboard metric), 0 farther away; obstacle cells themselves get r_c + 1.
    """
    n = radius_in_cells(radius_m, grid.resolution)
    occupied = obstacle_mask(grid)
    if n <= 0 or not occupied.any():
        return np.zeros(grid.shape, dtype=np.int32)
    chessboard = ndimage.distance_transform_cdt(~occupied, metric="chessboard")
    return np.maximum(n + 1 - chessboard, 0).astype(np.int32)


def brushfire(grid: GridMap, metric: str = "chessboard", unknown_is_obstacle: bool = True) -> np.ndarray:
    """Distance in cells from every cell to the nearest obstacle (0 on obstacles).

    ``metric``: ``"taxicab"`` (BFS with 4 neighbours), ``"chessboard"`` (BFS with 8 neighbours, the
    course's brushfire) or ``"euclidean"``. Cells outside the grid do not count as obstacles.
    """
    obstacles = obstacle_mask(grid, unknown_is_obstacle)
    if not obstacles.any():
        return np.full(grid.shape, np.inf)
    if metric == "euclidean":
        return ndimage.distance_transform_edt(~obstacles)
    if metric not in ("taxicab", "chessboard"):
        raise ValueError(f"brushfire metric must be taxicab, chessboard or euclidean, got {metric!r}")
    return ndimage.distance_transform_cdt(~obstacles, metric=metric).astype(float)


def voronoi(distance: np.ndarray, min_clearance: float = 1.0) -> np.ndarray:
    """The generalized Voronoi diagram of a brushfire map: its ridge cells, as a boolean mask.

    A cell is on a ridge when, along at least one of the four line directions, it is >= both of its
    neighbours and strictly > one of them. Cells with distance < ``min_clearance`` (cells) are dropped
    (they are obstacle boundaries, not places equidistant from two obstacles).
    """
    d = np.pad(np.asarray(distance, dtype=float), 1, mode="edge")
    centre = d[1:-1, 1:-1]
    ridge = np.zeros(centre.shape, dtype=bool)
    rows, cols = centre.shape
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        before = d[1 - dr:1 - dr + rows, 1 - dc:1 - dc + cols]
        after = d[1 + dr:1 + dr + rows, 1 + dc:1 + dc + cols]
        ridge |= (centre >= before) & (centre >= after) & ((centre > before) | (centre > after))
    return ridge & (centre >= min_clearance) & np.isfinite(centre)


def free_mask(grid: GridMap) -> np.ndarray:
    """Cells a planner may enter: known and not occupied (the course blocks > 50 and < 0)."""
    return (grid.data >= 0) & (grid.data <= OCCUPIED_THRESHOLD)


__all__ = ["FREE", "OCCUPIED", "UNKNOWN", "OCCUPIED_THRESHOLD", "obstacle_mask", "radius_in_cells", "inflate",
           "cost_map", "brushfire", "voronoi", "free_mask"]
