"""Occupancy grid mapping with known poses: log-odds updates from laser scans.

Every cell keeps ``l = log(p / (1 - p))`` of being occupied, starting at 0 (p = 0.5, unknown). For each
beam, the cells the beam passed through get ``l_free`` (negative) and the cell it ended in gets
``l_occ`` (positive), if the beam hit something before ``max_range``. Clamping to [l_min, l_max] keeps
the map able to change its mind. A cell touched several times by one scan is counted once.

Ray traversal is vectorized: all beams of a scan are sampled together at quarter-cell spacing along
their length (a (beams x samples) array) and converted to cell indices; the unique cells of the scan are
then updated with one fancy-index addition each for free and occupied cells.
"""
from __future__ import annotations

import math

import numpy as np

from servicebot.skills.gridmap import FREE, OCCUPIED, UNKNOWN, GridMap
from servicebot.skills.pose import Pose2D


class OccupancyGridMapper:
    """Accumulates scans into log-odds; :meth:`to_gridmap` thresholds them into a GridMap."""

    def __init__(self, shape: tuple[int, int], resolution: float, origin: tuple[float, float],
                 l_occ: float = 0.85, l_free: float = -0.4, l_min: float = -4.0, l_max: float = 4.0,
                 max_range: float = 10.0, sensor_offset: float = 0.17, hit_depth: float | None = None):
        self.log_odds = np.zeros(shape, dtype=np.float32)
        self.resolution, self.origin = resolution, (float(origin[0]), float(origin[1]))
        self.l_occ, self.l_free, self.l_min, self.l_max = l_occ, l_free, l_min, l_max
        self.max_range, self.sensor_offset = max_range, sensor_offset
        # A return lies on the obstacle's surface, and range noise puts half the raw end points in front of
        # it: the occupied evidence goes a quarter cell behind the measured point.
        self.hit_depth = resolution / 4 if hit_depth is None else hit_depth

    @classmethod
    def like(cls, grid: GridMap, **kwargs) -> "OccupancyGridMapper":
        return cls(grid.shape, grid.resolution, grid.origin, **kwargs)

    def _cells(self, xy: np.ndarray) -> np.ndarray:
        """Flat cell indices of world points; -1 outside the grid."""
        col = np.floor((xy[..., 0] - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((xy[..., 1] - self.origin[1]) / self.resolution).astype(np.int64)
        rows, cols = self.log_odds.shape
        ok = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
        return np.where(ok, row * cols + col, -1)

    def integrate(self, pose, ranges: np.ndarray, angles: np.ndarray) -> None:
        """Add one scan taken at a known base pose."""
        pose = Pose2D.of(pose)
        ranges, angles = np.asarray(ranges, dtype=float), np.asarray(angles, dtype=float)
        valid = np.isfinite(ranges) & (ranges > 0)
        ranges, angles = np.minimum(ranges[valid], self.max_range), angles[valid]
        hit = ranges < self.max_range
        origin = np.array([pose.x + self.sensor_offset * math.cos(pose.theta),
                           pose.y + self.sensor_offset * math.sin(pose.theta)])
        heading = pose.theta + angles
        direction = np.column_stack([np.cos(heading), np.sin(heading)])
        spacing = self.resolution / 4
        samples = np.arange(0.0, float(ranges.max(initial=0.0)), spacing)
        # Free space: samples strictly before the end of each beam (half a cell short of a hit).
        stop = np.where(hit, ranges - self.resolution / 2, ranges)
        along = samples[None, :] < stop[:, None]
        points = origin + samples[None, :, None] * direction[:, None, :]
        free_cells = np.unique(self._cells(points[along]))
        hit_cells = np.unique(self._cells(origin + (ranges[hit, None] + self.hit_depth) * direction[hit]))
        free_cells = np.setdiff1d(free_cells[free_cells >= 0], hit_cells)
        flat = self.log_odds.ravel()
        flat[free_cells] += self.l_free
        hit_cells = hit_cells[hit_cells >= 0]
        flat[hit_cells] += self.l_occ
        np.clip(self.log_odds, self.l_min, self.l_max, out=self.log_odds)

    def probability(self) -> np.ndarray:
        return 1.0 / (1.0 + np.exp(-self.log_odds))

    def to_gridmap(self, occupied_threshold: float = 0.65, free_threshold: float = 0.196) -> GridMap:
        """Trinary map with the map_server thresholds: occupied, free, else unknown."""
        p = self.probability()
        data = np.full(self.log_odds.shape, UNKNOWN, dtype=np.int8)
        data[p < free_threshold] = FREE
        data[p > occupied_threshold] = OCCUPIED
        return GridMap(data, self.resolution, self.origin)


def agreement(estimate: GridMap, truth: GridMap) -> tuple[float, int]:
    """Fraction of cells both maps call known (free or occupied) on which they agree, and that count."""
    both = estimate.known & truth.known
    count = int(both.sum())
    if count == 0:
        return 0.0, 0
    same = (estimate.data == truth.data) & both
    return float(same.sum()) / count, count
