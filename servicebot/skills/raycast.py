"""Vectorized laser ray casting on an occupancy grid, for many poses x beams at once.

Used by the particle filter (a simulated scan per particle) and by tests that need a synthetic laser.
A beam from ``origin`` along unit direction ``u`` returns the distance to the first occupied cell.

Method: distance-transform ray marching (sphere tracing). A precomputed Euclidean distance transform
gives, for every cell, a *safe* distance: no occupied cell is closer than ``EDT - sqrt(2) * resolution``
to any point of the cell. A ray may therefore jump that far without passing through an obstacle; near
obstacles the jump shrinks to a fixed fine step (a quarter cell), so the march ends in the first
occupied cell it enters - the same answer as marching in quarter-cell steps all the way, with 10-50x
fewer steps in open space. All rays advance together as numpy arrays, and finished rays are dropped.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from servicebot.skills.costmap import OCCUPIED_THRESHOLD
from servicebot.skills.gridmap import GridMap


class RayCaster:
    """Precomputes the safe-step field of a grid; :meth:`cast` returns ranges for poses x beams."""

    def __init__(self, grid: GridMap, max_range: float = 10.0, min_range: float = 0.0,
                 unknown_is_obstacle: bool = False, fine_step_cells: float = 0.25):
        self.grid, self.max_range, self.min_range = grid, float(max_range), float(min_range)
        obstacle = grid.data > OCCUPIED_THRESHOLD
        if unknown_is_obstacle:
            obstacle = obstacle | (grid.data < 0)
        res = grid.resolution
        clearance = ndimage.distance_transform_edt(~obstacle) * res if obstacle.any() else np.full(grid.shape, 1e3)
        self.fine_step = fine_step_cells * res
        # Step field in cells, padded by one ring of -1 cells: a ray reaching the ring left the map.
        step = np.maximum(clearance / res - math.sqrt(2), fine_step_cells)
        step[obstacle] = 0.0  # zero step marks a hit
        self.rows, self.cols = grid.shape
        self.step_cells = np.pad(step, 1, constant_values=-1.0).astype(np.float32).ravel()

    def cast(self, poses: np.ndarray, angles: np.ndarray, sensor_offset: float = 0.0) -> np.ndarray:
        """Ranges (P, B) for poses (P, 3) = (x, y, theta) of the base and beam angles (B,) in its frame.

        The laser sits ``sensor_offset`` metres ahead of the base centre. Beams that hit nothing within
        ``max_range`` (or leave the map) return ``max_range``.
        """
        poses = np.atleast_2d(np.asarray(poses, dtype=np.float64))
        angles = np.asarray(angles, dtype=np.float64)
        heading = poses[:, 2][:, None] + angles[None, :]
        shape = heading.shape
        res, x0, y0 = self.grid.resolution, self.grid.origin[0], self.grid.origin[1]
        # Work in padded-cell units (float32): position = origin + t * direction, +1 for the pad ring.
        ox = (poses[:, 0] + sensor_offset * np.cos(poses[:, 2]) - x0) / res + 1.0
        oy = (poses[:, 1] + sensor_offset * np.sin(poses[:, 2]) - y0) / res + 1.0
        px = np.broadcast_to(ox[:, None], shape).astype(np.float32).ravel()
        py = np.broadcast_to(oy[:, None], shape).astype(np.float32).ravel()
        dx = np.cos(heading).astype(np.float32).ravel()
        dy = np.sin(heading).astype(np.float32).ravel()
        t = np.full(px.shape, self.min_range / res, dtype=np.float32)
        ranges = np.full(px.shape, self.max_range, dtype=np.float32)
        active = np.arange(px.size)
        field, width = self.step_cells, self.cols + 2
        high_x, high_y = np.float32(self.cols + 1), np.float32(self.rows + 1)
        limit = np.float32(self.max_range / res)
        half_fine = np.float32(self.fine_step / res / 2)
        while active.size:
            # np.clip sends far-away points onto the pad ring (value -1: left the map).
            c = np.clip(px + t * dx, 0, high_x).astype(np.int32)
            r = np.clip(py + t * dy, 0, high_y).astype(np.int32)
            step = field[r * width + c]
            stop = step <= 0
            hit = step == 0
            # The ray entered the cell within the last fine step: report the middle of that step.
            ranges[active[hit]] = np.maximum(t[hit] - half_fine, 0) * res
            t += step
            stop |= t > limit
            if stop.any():
                keep = ~stop
                active, px, py, dx, dy, t = (a[keep] for a in (active, px, py, dx, dy, t))
        np.minimum(ranges, self.max_range, out=ranges)
        return ranges.reshape(shape).astype(np.float64)


def cast_rays(grid: GridMap, poses: np.ndarray, angles: np.ndarray, max_range: float = 10.0,
              sensor_offset: float = 0.0) -> np.ndarray:
    """One-off convenience: build a :class:`RayCaster` and cast (P, B) ranges."""
    return RayCaster(grid, max_range).cast(poses, angles, sensor_offset)


def laser_angles(count: int = 480, half_fov: float = 2.0944) -> np.ndarray:
    """The robot's beam angles: ``count`` beams evenly from -half_fov to +half_fov."""
    return np.linspace(-half_fov, half_fov, count)
