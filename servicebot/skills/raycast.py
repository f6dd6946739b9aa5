"""Vectorized laser ray casting on an occupancy grid, for many poses x beams at once.

Used by the particle filter (a simulated scan per particle) and by tests that need a synthetic laser.
A beam from ``origin`` along unit direction ``u`` returns the distance to the first occupied cell.

Method: distance-transform ray marching (sphere tracing). A precomputed Euclidean distance transform
gives, for every cell, a *safe* distance: no occupied cell is closer than ``EDT - sqrt(2) * resolution``
to any point of the cell. A ray may therefore jump that far without passing through an obstacle. Near
obstacles, where that jump gets shorter than the way out of the current cell, the ray steps exactly to
the next cell border instead (a grid traversal, as in Amanatides & Woo), so it visits every cell it
crosses and stops at the border of the first occupied one: the exact range on the grid, with 10-50x
fewer steps than a cell-by-cell traversal in open space. All rays advance together as numpy arrays;
finished rays are dropped every few steps.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from servicebot.skills.costmap import OCCUPIED_THRESHOLD
from servicebot.skills.gridmap import GridMap


EXIT_EPS = 1e-6  # cells past a border, so rounding cannot leave a ray on it
PAD = 16  # cells of "outside" ring around the map; a step never exceeds it, so no bounds checks


class RayCaster:
    """Precomputes the safe-step field of a grid; :meth:`cast` returns ranges for poses x beams."""

    def __init__(self, grid: GridMap, max_range: float = 10.0, min_range: float = 0.0,
                 unknown_is_obstacle: bool = False):
        self.grid, self.max_range, self.min_range = grid, float(max_range), float(min_range)
        obstacle = grid.data > OCCUPIED_THRESHOLD
        if unknown_is_obstacle:
            obstacle = obstacle | (grid.data < 0)
        clearance = ndimage.distance_transform_edt(~obstacle) if obstacle.any() else np.full(grid.shape, 1e3)
        # Safe step in cells (> 0 on free cells, at most PAD - 1); 0 on obstacles (a hit) and on the
        # outside ring, which ``outside`` tells apart (a ray that left the map returns max_range).
        step = np.clip(clearance - math.sqrt(2), 1e-6, PAD - 1)
        step[obstacle] = 0.0
        self.rows, self.cols = grid.shape
        self.width = self.cols + 2 * PAD
        self.step_cells = np.pad(step, PAD, constant_values=0.0).astype(np.float64).ravel()
        self.outside = np.pad(np.zeros(grid.shape, dtype=bool), PAD, constant_values=True).ravel()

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
        # Positions in padded-cell units: position = origin + t * direction. float64 keeps the tiny
        # border-crossing nudge (EXIT_EPS) larger than the rounding of positions.
        ox = np.clip((poses[:, 0] + sensor_offset * np.cos(poses[:, 2]) - x0) / res + PAD, 0, self.width - 1)
        oy = np.clip((poses[:, 1] + sensor_offset * np.sin(poses[:, 2]) - y0) / res + PAD, 0, self.rows + 2 * PAD - 1)
        px = np.broadcast_to(ox[:, None], shape).ravel().copy()
        py = np.broadcast_to(oy[:, None], shape).ravel().copy()
        dx, dy = np.cos(heading).ravel(), np.sin(heading).ravel()
        dx[np.abs(dx) < 1e-6] = 0.0
        dy[np.abs(dy) < 1e-6] = 0.0
        # Way out of the current cell along x: (1 - frac) / dx going up, frac / |dx| going down, i.e.
        # (base - frac) * (1 / dx) with base = 1 for dx >= 0 (an axis-parallel ray never exits in x).
        base_x, base_y = (dx >= 0).astype(float), (dy >= 0).astype(float)
        inv_x = 1.0 / np.where(dx == 0, 1e-12, dx)
        inv_y = 1.0 / np.where(dy == 0, 1e-12, dy)
        n = px.size
        # Every beam of a pose shares the first safe jump (from the laser's own cell): take it up front.
        origin_cells = np.floor(oy).astype(np.int64) * self.width + np.floor(ox).astype(np.int64)
        first_jump = np.maximum(self.step_cells[origin_cells], self.min_range / res)
        first_jump[self.step_cells[origin_cells] == 0] = self.min_range / res  # starts inside an obstacle
        t = np.repeat(first_jump, shape[1])
        ranges = np.empty(n)
        active = np.arange(n)
        field, width = self.step_cells, self.width
        limit = self.max_range / res
        # Scratch arrays reused every iteration (fresh large temporaries cost page faults).
        buf = {name: np.empty(n) for name in ("x", "y", "fx", "fy", "safe")}
        cell_x, cell_y = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
        iteration, max_iterations = 0, 4 * (self.width + self.rows + 2 * PAD)
        while active.size and iteration < max_iterations:
            m = active.size
            x, y, fx, fy, cx, cy = (buf["x"][:m], buf["y"][:m], buf["fx"][:m], buf["fy"][:m], cell_x[:m], cell_y[:m])
            np.multiply(t, dx, out=x)
            x += px
            np.multiply(t, dy, out=y)
            y += py
            np.floor(x, out=fx)
            np.floor(y, out=fy)
            cx[...] = fx
            cy[...] = fy
            cy *= width
            cy += cx  # flat cell index
            safe = np.take(field, cy, out=buf["safe"][:m])
            # Near obstacles the safe step is tiny; there the ray moves exactly to the next cell border
            # (plus EXIT_EPS), so it visits every cell it crosses. A zero safe step (obstacle) stops it.
            np.subtract(fx, x, out=fx)  # -frac
            fx += base_x
            fx *= inv_x
            np.subtract(fy, y, out=fy)
            fy += base_y
            fy *= inv_y
            np.minimum(fx, fy, out=fx)
            fx += EXIT_EPS
            np.maximum(fx, safe, out=fx)
            safe *= 1e12
            np.minimum(fx, safe, out=fx)  # 0 where the cell is an obstacle
            t += fx
            iteration += 1
            if iteration % 3 == 0 or m < 64:
                finished = (fx == 0) | (t > limit)
                done = np.flatnonzero(finished)
                if done.size:
                    self._finish(ranges, active[done], t[done], cy[done], limit)
                    # Integer take is several times faster than boolean-mask indexing here.
                    keep = np.flatnonzero(~finished)
                    active, px, py, dx, dy, t, base_x, base_y, inv_x, inv_y = (
                        a[keep] for a in (active, px, py, dx, dy, t, base_x, base_y, inv_x, inv_y))
        if active.size:  # only a ray stuck on a border could get here; report where it is
            ranges[active] = np.minimum(t * res, self.max_range)
        return ranges.reshape(shape)

    def _finish(self, ranges, which, t, index, limit) -> None:
        # A hit stopped EXIT_EPS past the border of the obstacle cell it entered.
        metres = np.maximum(t - EXIT_EPS, 0.0) * self.grid.resolution
        no_return = (t > limit) | self.outside[index]
        ranges[which] = np.where(no_return, self.max_range, np.minimum(metres, self.max_range))


def cast_rays(grid: GridMap, poses: np.ndarray, angles: np.ndarray, max_range: float = 10.0,
              sensor_offset: float = 0.0) -> np.ndarray:
    """One-off convenience: build a :class:`RayCaster` and cast (P, B) ranges."""
    return RayCaster(grid, max_range).cast(poses, angles, sensor_offset)


def laser_angles(count: int = 480, half_fov: float = 2.0944) -> np.ndarray:
    """The robot's beam angles: ``count`` beams evenly from -half_fov to +half_fov."""
    return np.linspace(-half_fov, half_fov, count)
