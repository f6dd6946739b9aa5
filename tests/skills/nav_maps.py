"""Small hand-made maps shared by the navigation skill tests."""
from __future__ import annotations

import numpy as np

from servicebot.skills.gridmap import FREE, OCCUPIED, GridMap


def box_room(width: float, height: float, resolution: float = 0.05, wall_cells: int = 2,
             margin_cells: int = 0) -> GridMap:
    """A rectangular room: interior [0, width] x [0, height] free, walls ``wall_cells`` thick outside it.

    ``margin_cells`` of unknown space surround the walls (never seen by a laser inside).
    """
    inner_c, inner_r = int(round(width / resolution)), int(round(height / resolution))
    pad = wall_cells + margin_cells
    data = np.full((inner_r + 2 * pad, inner_c + 2 * pad), -1, dtype=np.int8)
    data[margin_cells:data.shape[0] - margin_cells, margin_cells:data.shape[1] - margin_cells] = OCCUPIED
    data[pad:pad + inner_r, pad:pad + inner_c] = FREE
    return GridMap(data, resolution, (-pad * resolution, -pad * resolution))


def add_box(grid: GridMap, x0: float, y0: float, x1: float, y1: float) -> GridMap:
    """Mark the cells whose centres fall in [x0, x1] x [y0, y1] occupied (in place); returns the grid."""
    centres = grid.cell_centers()
    inside = (centres[..., 0] >= x0) & (centres[..., 0] <= x1) & (centres[..., 1] >= y0) & (centres[..., 1] <= y1)
    grid.data[inside] = OCCUPIED
    return grid


def grid_from_rows(rows: list[str], resolution: float = 1.0) -> GridMap:
    """A grid from text, top line = highest row: '#' occupied, '.' free, '?' unknown."""
    values = {"#": OCCUPIED, ".": FREE, "?": -1}
    data = np.array([[values[ch] for ch in line] for line in reversed(rows)], dtype=np.int8)
    return GridMap(data, resolution, (0.0, 0.0))
