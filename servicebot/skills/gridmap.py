"""Occupancy grid: the map the robot plans and localizes on, in ROS map_server format.

Cells hold the ROS OccupancyGrid convention: 0 free, 100 occupied, -1 unknown, in an int8 array indexed
``[row, col]`` with row 0 at the map origin (the bottom of the map, smallest y). As in the course,
``x = col * resolution + origin_x`` and ``y = row * resolution + origin_y`` give a cell's lower-left corner;
:meth:`GridMap.cell_centers` gives centres.

On disk a map is a PGM image (row 0 is the *top*, as map_server reads it; occupied black 0, free white
254, unknown grey 205) plus a YAML file with ``image, resolution, origin, negate, occupied_thresh,
free_thresh``. :func:`rasterize_boxes` builds the ground-truth map from floor-plan boxes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Protocol

import numpy as np
import yaml

from servicebot.errors import UserError

FREE, OCCUPIED, UNKNOWN = 0, 100, -1
OCCUPIED_THRESH = 0.65
FREE_THRESH = 0.196


class Footprint(Protocol):
    """Anything with a floor-plan test, e.g. :class:`servicebot.house.Box`."""

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray: ...

    def corners(self) -> np.ndarray: ...


@dataclass
class GridMap:
    data: np.ndarray  # int8 (rows, cols): 0 free, 100 occupied, -1 unknown
    resolution: float  # metres per cell
    origin: tuple[float, float] = (0.0, 0.0)  # world (x, y) of cell (0, 0)'s lower-left corner

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape  # type: ignore[return-value]

    @property
    def occupied(self) -> np.ndarray:
        return self.data == OCCUPIED

    @property
    def free(self) -> np.ndarray:
        return self.data == FREE

    @property
    def known(self) -> np.ndarray:
        return self.data != UNKNOWN

    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """(..., 2) world points -> (..., 2) integer (row, col); may fall outside the grid."""
        xy = np.asarray(xy, dtype=float)
        col = np.floor((xy[..., 0] - self.origin[0]) / self.resolution).astype(int)
        row = np.floor((xy[..., 1] - self.origin[1]) / self.resolution).astype(int)
        return np.stack([row, col], axis=-1)

    def cell_to_world(self, rc: np.ndarray) -> np.ndarray:
        """(..., 2) (row, col) -> (..., 2) world (x, y) of the cell centres."""
        rc = np.asarray(rc, dtype=float)
        x = (rc[..., 1] + 0.5) * self.resolution + self.origin[0]
        y = (rc[..., 0] + 0.5) * self.resolution + self.origin[1]
        return np.stack([x, y], axis=-1)

    def in_bounds(self, rc: np.ndarray) -> np.ndarray:
        rc = np.asarray(rc)
        return (rc[..., 0] >= 0) & (rc[..., 0] < self.shape[0]) & (rc[..., 1] >= 0) & (rc[..., 1] < self.shape[1])

    def cell_centers(self) -> np.ndarray:
        """(rows, cols, 2) world coordinates of every cell centre."""
        rows, cols = np.indices(self.shape)
        return self.cell_to_world(np.stack([rows, cols], axis=-1))

    def is_free(self, xy: np.ndarray) -> np.ndarray:
        """Whether world points fall on free cells (outside the grid counts as not free)."""
        rc = self.world_to_cell(xy)
        ok = self.in_bounds(rc)
        out = np.zeros(ok.shape, dtype=bool)
        out[ok] = self.data[rc[ok][:, 0], rc[ok][:, 1]] == FREE
        return out

    # --- map_server files ---------------------------------------------------------------------------
    def save(self, directory: str | Path, name: str = "map") -> tuple[Path, Path]:
        """Write ``name.pgm`` and ``name.yaml``; returns both paths."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        pgm, meta = directory / f"{name}.pgm", directory / f"{name}.yaml"
        image = np.full(self.shape, 205, dtype=np.uint8)
        image[self.data == FREE] = 254
        image[self.data == OCCUPIED] = 0
        image = np.flipud(image)  # PGM row 0 is the top of the map
        header = f"P5\n# servicebot occupancy grid\n{image.shape[1]} {image.shape[0]}\n255\n".encode()
        pgm.write_bytes(header + image.tobytes())
        meta.write_text(yaml.safe_dump({
            "image": pgm.name, "resolution": self.resolution,
            "origin": [float(self.origin[0]), float(self.origin[1]), 0.0],
            "negate": 0, "occupied_thresh": OCCUPIED_THRESH, "free_thresh": FREE_THRESH,
        }, sort_keys=False))
        return pgm, meta

    @classmethod
    def load(cls, yaml_path: str | Path) -> "GridMap":
        """Read a map_server YAML + PGM pair (trinary interpretation, as map_server's default)."""
        yaml_path = Path(yaml_path)
        try:
            meta = yaml.safe_load(yaml_path.read_text())
        except (OSError, yaml.YAMLError) as error:
            raise UserError(f"{yaml_path}: cannot read the map YAML ({error.__class__.__name__}); "
                            "give the .yaml written by `servicebot map`") from None
        try:
            resolution = float(meta["resolution"])
            origin = meta["origin"]
            image_path = yaml_path.parent / meta["image"]
        except (TypeError, KeyError, ValueError) as error:
            raise UserError(f"{yaml_path}: map YAML lacks {error}; it needs image, resolution and origin") from None
        image = read_pgm(image_path)
        if meta.get("negate", 0):
            image = 255 - image
        occupancy = (255 - image.astype(float)) / 255.0
        data = np.full(image.shape, UNKNOWN, dtype=np.int8)
        data[occupancy > float(meta.get("occupied_thresh", OCCUPIED_THRESH))] = OCCUPIED
        data[occupancy < float(meta.get("free_thresh", FREE_THRESH))] = FREE
        return cls(np.flipud(data).copy(), resolution, (float(origin[0]), float(origin[1])))


def read_pgm(path: str | Path) -> np.ndarray:
    """Read a binary (P5) 8-bit PGM into a uint8 array."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError:
        raise UserError(f"{path}: map image not found") from None
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 4:
        while pos < len(raw) and raw[pos:pos + 1].isspace():
            pos += 1
        if raw[pos:pos + 1] == b"#":
            pos = raw.index(b"\n", pos) + 1
            continue
        end = pos
        while end < len(raw) and not raw[end:end + 1].isspace():
            end += 1
        tokens.append(raw[pos:end])
        pos = end
    if tokens[0] != b"P5":
        raise UserError(f"{path}: not a binary PGM (P5) image")
    width, height, maxval = int(tokens[1]), int(tokens[2]), int(tokens[3])
    if maxval > 255:
        raise UserError(f"{path}: 16-bit PGM maps are not supported; save it as 8-bit")
    pixels = np.frombuffer(raw[pos + 1:pos + 1 + width * height], dtype=np.uint8)
    return pixels.reshape(height, width)


def rasterize_boxes(obstacles: Iterable[Footprint], extent: tuple[float, float, float, float],
                    resolution: float = 0.05, known_area: Footprint | None = None) -> GridMap:
    """Occupancy grid of floor-plan boxes over ``extent = (x_min, y_min, x_max, y_max)``.

    A cell is occupied when its centre lies in a box grown by half a cell, so a 0.1 m wall always covers
    two full cells. Cells outside ``known_area`` (e.g. the house outline) are unknown.
    """
    x_min, y_min, x_max, y_max = extent
    cols = int(math.ceil((x_max - x_min) / resolution))
    rows = int(math.ceil((y_max - y_min) / resolution))
    grid = GridMap(np.zeros((rows, cols), dtype=np.int8), resolution, (x_min, y_min))
    centers = grid.cell_centers()
    if known_area is not None:
        grid.data[~known_area.contains(centers)] = UNKNOWN
    half = resolution / 2
    for box in obstacles:
        # Only test the cells under the box's bounding rectangle.
        corners = box.corners()
        (r0, c0), (r1, c1) = grid.world_to_cell(corners.min(axis=0) - half), grid.world_to_cell(corners.max(axis=0) + half)
        r0, c0 = max(r0, 0), max(c0, 0)
        r1, c1 = min(r1 + 1, rows), min(c1 + 1, cols)
        if r0 >= r1 or c0 >= c1:
            continue
        inside = box.contains(centers[r0:r1, c0:c1], half)
        grid.data[r0:r1, c0:c1][inside] = OCCUPIED
    return grid
