"""Laser ray casting on an occupancy grid, for many poses x beams at once.

Used by the particle filter (a simulated scan per particle) and by tests that need a synthetic laser.
A beam from ``origin`` along unit direction ``u`` returns the distance to the first occupied cell.

Method: distance-transform ray marching (sphere tracing). A precomputed Euclidean distance transform
gives, for every cell, a *safe* distance: how far the nearest occupied cell is from any point of this
cell (the gap between the two squares). A ray may therefore jump that far without passing through an
obstacle. Near obstacles, where that jump gets shorter than the way out of the current cell, the ray
steps exactly to the next cell border instead (a grid traversal, as in Amanatides & Woo), so it visits
every cell it crosses and stops at the border of the first occupied one: the exact range on the grid,
with 10-50x fewer steps than a cell-by-cell traversal in open space (about 8 steps per beam in the
house). The march is a plain loop compiled with numba (``@njit(cache=True)``, loaded from
``__pycache__`` after the first run). It runs on one thread: on a small shared machine, waiting for a
second thread's share of the rays costs more than it saves.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy import ndimage

from servicebot.skills.costmap import OCCUPIED_THRESHOLD
from servicebot.skills.gridmap import GridMap


EXIT_EPS = 1e-6  # cells past a border, so rounding cannot leave a ray on it
PAD = 16  # cells of "outside" ring around the map (at least); a step never crosses it, so no bounds checks
# Columns of the kernel's per-ray state (one row of 8 floats = one cache line per ray).
ALONG, DIR_X, DIR_Y, BASE_X, BASE_Y, INV_X, INV_Y = range(7)


@numba.njit(cache=True, error_model="numpy")
def cast_all(step_cells: np.ndarray, outside: np.ndarray, width: int, origin_x: np.ndarray,
             origin_y: np.ndarray, cos_pose: np.ndarray, sin_pose: np.ndarray, cos_beam: np.ndarray,
             sin_beam: np.ndarray, first_jump: np.ndarray, limit: float, max_steps: int, resolution: float,
             max_range: float, ranges: np.ndarray) -> None:
    """Fill ranges (P, B) in metres: the distance to the first occupied cell, or max_range for none.

    ``step_cells`` is the flat safe-step field (0 on obstacles and on the outside ring, which
    ``outside`` marks) of a padded grid ``width`` cells wide, in cell units. Ray (p, b) starts at
    (origin_x[p], origin_y[p]) in padded-cell units, ``first_jump[p]`` cells along the heading of pose
    p + beam b (given by its cosines and sines). A ray past ``limit`` cells or off the map gives
    max_range; a pose whose laser is off the map sees nothing.

    The beams of one pose advance together, one step each per pass over the rays still flying: one
    ray's steps depend on each other (position -> cell -> safe step -> position), so marching several
    side by side lets the processor overlap them. Indices are unsigned because they cannot be
    negative here, which spares numba's negative-index wraparound on every lookup.
    """
    beams = cos_beam.size
    ray = np.empty((beams, 8))
    flying = np.empty(beams, dtype=np.uint64)
    row_length = np.uint64(width)
    for p in range(origin_x.size):
        x, y = origin_x[p], origin_y[p]
        if outside[np.uint64(math.floor(y)) * row_length + np.uint64(math.floor(x))]:
            ranges[p, :] = max_range
            continue
        for b in range(beams):
            # cos/sin of (pose heading + beam angle) by the angle-sum identities.
            dx = cos_pose[p] * cos_beam[b] - sin_pose[p] * sin_beam[b]
            dy = sin_pose[p] * cos_beam[b] + cos_pose[p] * sin_beam[b]
            dx = 0.0 if abs(dx) < 1e-6 else dx
            dy = 0.0 if abs(dy) < 1e-6 else dy
            state = ray[b]
            state[ALONG], state[DIR_X], state[DIR_Y] = first_jump[p], dx, dy
            # Way out of the current cell along x: (1 - frac) / dx going up, frac / |dx| going down,
            # i.e. (base - frac) * (1 / dx) with base = 1 for dx >= 0; an axis-parallel ray never
            # exits in x (1e12 cells).
            state[BASE_X], state[BASE_Y] = (1.0 if dx >= 0.0 else 0.0), (1.0 if dy >= 0.0 else 0.0)
            state[INV_X] = 1.0 / dx if dx != 0.0 else 1e12
            state[INV_Y] = 1.0 / dy if dy != 0.0 else 1e12
            flying[b] = b
        count = beams
        for _ in range(max_steps):
            if count == 0:
                break
            still = 0
            for i in range(count):
                b = flying[i]
                state = ray[b]
                t = state[ALONG]
                px, py = x + t * state[DIR_X], y + t * state[DIR_Y]
                cell_x, cell_y = np.floor(px), np.floor(py)
                cell = np.uint64(cell_y) * row_length + np.uint64(cell_x)
                safe = step_cells[cell]  # 0: an obstacle (a hit, EXIT_EPS past its border) or the outside ring
                # Written on every step and kept from the step that stops the ray: a hit's range, or
                # max_range for a ray past the limit or off the map.
                no_return = (t > limit) | outside[cell]
                ranges[p, b] = max_range if no_return else min(max(t - EXIT_EPS, 0.0) * resolution, max_range)
                # Near obstacles the safe step is tiny; there the ray moves exactly to the next cell
                # border (plus EXIT_EPS), so it visits every cell it crosses.
                to_border = min((cell_x - px + state[BASE_X]) * state[INV_X],
                                (cell_y - py + state[BASE_Y]) * state[INV_Y])
                state[ALONG] = t + max(to_border + EXIT_EPS, safe)
                # Keep the ray flying unless it stopped; counting without a branch (which ray stops
                # when is unpredictable) makes the loop about a quarter faster.
                flying[still] = b
                still += (safe != 0.0) & (t <= limit)
            count = still
        for i in range(count):  # only a ray stuck on a border could get here; report where it is
            b = flying[i]
            ranges[p, b] = min(ray[b, ALONG] * resolution, max_range)


class RayCaster:
    """Precomputes the safe-step field of a grid; :meth:`cast` returns ranges for poses x beams."""

    def __init__(self, grid: GridMap, max_range: float = 10.0, min_range: float = 0.0,
                 unknown_is_obstacle: bool = False):
        self.grid, self.max_range, self.min_range = grid, float(max_range), float(min_range)
        obstacle = grid.data > OCCUPIED_THRESHOLD
        if unknown_is_obstacle:
            obstacle = obstacle | (grid.data < 0)
        # The outside ring must also hold the min_range jump from the map's edge.
        self.pad = max(PAD, int(math.ceil(self.min_range / grid.resolution)) + 2)
        # Safe step: the distance between this cell's square and the nearest obstacle's square, which
        # for cells (di, dj) apart is hypot(max(|di| - 1, 0), max(|dj| - 1, 0)) - the distance from
        # the centre to the nearest centre of the obstacles grown by one cell (a 3 x 3 dilation).
        # From any point of the cell a ray can move that far without entering an obstacle.
        grown = ndimage.binary_dilation(obstacle, np.ones((3, 3), dtype=bool))
        clearance = ndimage.distance_transform_edt(~grown) if grown.any() else np.full(grid.shape, 1e3)
        # In cells (> 0 on free cells, at most pad - 1); 0 on obstacles (a hit) and on the outside
        # ring, which ``outside`` tells apart (a ray that left the map returns max_range).
        step = np.clip(clearance, 1e-6, self.pad - 1)
        step[obstacle] = 0.0
        self.rows, self.cols = grid.shape
        self.width = self.cols + 2 * self.pad
        self.step_cells = np.pad(step, self.pad, constant_values=0.0).astype(np.float64).ravel()
        self.outside = np.pad(np.zeros(grid.shape, dtype=bool), self.pad, constant_values=True).ravel()
        self.max_steps = 4 * (self.width + self.rows + 2 * self.pad)  # far more than any ray needs
        # Compile (or load from the numba cache) now, so the first real cast is not the slow one.
        self.cast(np.zeros((1, 3)), np.zeros(1))

    def cast(self, poses: np.ndarray, angles: np.ndarray, sensor_offset: float = 0.0) -> np.ndarray:
        """Ranges (P, B) for poses (P, 3) = (x, y, theta) of the base and beam angles (B,) in its frame.

        The laser sits ``sensor_offset`` metres ahead of the base centre. Beams that hit nothing within
        ``max_range`` (or leave the map) return ``max_range``.
        """
        poses = np.atleast_2d(np.asarray(poses, dtype=np.float64))
        angles = np.asarray(angles, dtype=np.float64)
        if not np.isfinite(angles).all():
            raise ValueError("beam angles must be finite numbers")
        res, x0, y0, pad = self.grid.resolution, self.grid.origin[0], self.grid.origin[1], self.pad
        # Laser positions in padded-cell units (float64 keeps the tiny border-crossing nudge EXIT_EPS
        # larger than the rounding of positions), clipped onto the padded grid.
        with np.errstate(invalid="ignore"):  # cos(inf) is NaN; such poses are handled below
            cos_pose, sin_pose = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        ox = np.clip((poses[:, 0] + sensor_offset * cos_pose - x0) / res + pad, 0, self.width - 1)
        oy = np.clip((poses[:, 1] + sensor_offset * sin_pose - y0) / res + pad, 0, self.rows + 2 * pad - 1)
        # A pose with a NaN or infinity in it sees nothing: its laser goes to the outside ring (the
        # kernel trusts its indices, so no non-finite position may reach it).
        broken = ~(np.isfinite(ox) & np.isfinite(oy) & np.isfinite(cos_pose))
        if broken.any():
            ox[broken], oy[broken], cos_pose[broken], sin_pose[broken] = 0.0, 0.0, 1.0, 0.0
        # Every beam of a pose shares the first safe jump (from the laser's own cell), at least min_range.
        # (A laser inside an obstacle has step 0 there, so it starts at min_range.)
        origin_step = self.step_cells[np.floor(oy).astype(np.int64) * self.width + np.floor(ox).astype(np.int64)]
        first_jump = np.maximum(origin_step, self.min_range / res)
        ranges = np.empty((len(poses), len(angles)))
        cast_all(self.step_cells, self.outside, self.width, ox, oy, cos_pose, sin_pose, np.cos(angles),
                 np.sin(angles), first_jump, self.max_range / res, self.max_steps, res, self.max_range, ranges)
        return ranges


def cast_rays(grid: GridMap, poses: np.ndarray, angles: np.ndarray, max_range: float = 10.0,
              sensor_offset: float = 0.0) -> np.ndarray:
    """One-off convenience: build a :class:`RayCaster` and cast (P, B) ranges."""
    return RayCaster(grid, max_range).cast(poses, angles, sensor_offset)


def laser_angles(count: int = 480, half_fov: float = 2.0944) -> np.ndarray:
    """The robot's beam angles: ``count`` beams evenly from -half_fov to +half_fov."""
    return np.linspace(-half_fov, half_fov, count)
