"""The occupancy grid rasterized from the house file, in map_server format."""
from __future__ import annotations

import numpy as np
import yaml

from servicebot.house import occupancy_map
from servicebot.skills.gridmap import FREE, OCCUPIED, UNKNOWN, GridMap


def test_map_round_trips_through_pgm_and_yaml(house, tmp_path):
    grid = occupancy_map(house)
    pgm, meta = grid.save(tmp_path)
    info = yaml.safe_load(meta.read_text())
    assert info["resolution"] == 0.05 and info["occupied_thresh"] == 0.65 and info["free_thresh"] == 0.196
    assert pgm.read_bytes().startswith(b"P5")
    back = GridMap.load(meta)
    assert back.resolution == grid.resolution and back.origin == grid.origin
    assert np.array_equal(back.data, grid.data)


def test_map_agrees_with_the_house_file(house):
    grid = occupancy_map(house)
    assert grid.resolution == 0.05
    value = lambda x, y: grid.data[tuple(grid.world_to_cell(np.array([x, y])))]  # noqa: E731
    assert value(5.0, 0.0) == OCCUPIED  # south outer wall
    assert value(6.0, 2.0) == OCCUPIED  # living room | kitchen wall
    assert value(6.0, 3.5) == FREE  # its doorway
    assert value(7.0, 12.65) == OCCUPIED  # the desk
    assert value(-0.3, 5.0) == UNKNOWN  # outside the house
    for loc in house.locations.values():
        assert value(*loc.pose[:2]) == FREE
    # Every wall and furniture centre is occupied; the free area is most of the floor.
    for box in house.static_obstacles():
        assert value(*box.center) == OCCUPIED
    inside = grid.known.sum()
    assert 0.75 < (grid.data == FREE).sum() / inside < 0.95


def test_world_cell_conversions_invert(house):
    grid = occupancy_map(house)
    rc = np.array([[10, 20], [100, 150]])
    assert np.array_equal(grid.world_to_cell(grid.cell_to_world(rc)), rc)
