import numpy as np
import pytest

from servicebot.skills.costmap import brushfire, cost_map, inflate, voronoi
from servicebot.skills.gridmap import FREE, OCCUPIED, GridMap

from nav_maps import grid_from_rows


def single_obstacle(size: int = 7) -> GridMap:
    data = np.zeros((size, size), dtype=np.int8)
    data[size // 2, size // 2] = OCCUPIED
    return GridMap(data, 0.1)


def test_inflating_one_cell_by_one_cell_marks_its_square_neighbourhood():
    grown = inflate(single_obstacle(), 0.1)
    expected = np.zeros((7, 7), dtype=bool)
    expected[2:5, 2:5] = True
    assert np.array_equal(grown.data == OCCUPIED, expected)
    assert set(np.unique(grown.data)) == {FREE, OCCUPIED}


def test_disc_inflation_is_a_plus_for_radius_one_and_keeps_unknown_cells():
    grid = single_obstacle()
    grid.data[0, 0] = -1
    grown = inflate(grid, 0.1, shape="disc")
    occupied = np.argwhere(grown.data == OCCUPIED)
    assert {tuple(rc) for rc in occupied} == {(3, 3), (2, 3), (4, 3), (3, 2), (3, 4)}
    assert grown.data[0, 0] == -1
    assert grid.data[2, 3] == FREE  # the input is not modified


def test_cost_map_values_follow_the_course_formula():
    costs = cost_map(single_obstacle(11), 0.3)  # r_c = 3 cells
    centre = 5
    for k in range(0, 6):
        expected = max(3 - k + 1, 0)
        assert costs[centre, centre + k] == expected
        assert costs[centre - k, centre + k] == expected  # chessboard rings: max(|k1|, |k2|)
    assert costs[centre + 2, centre - 1] == 2


def test_cost_map_keeps_the_maximum_of_overlapping_obstacles():
    data = np.zeros((1, 9), dtype=np.int8)
    data[0, 0] = data[0, 8] = OCCUPIED
    costs = cost_map(GridMap(data, 0.1), 0.5)  # r_c = 5
    # Each cell takes the value from its nearer obstacle: 5 - d + 1.
    assert costs[0].tolist() == [6, 5, 4, 3, 2, 3, 4, 5, 6]


def test_brushfire_distances_in_a_corridor():
    grid = grid_from_rows(["#######",
                           "#.....#",
                           "#.....#",
                           "#.....#",
                           "#######"])
    d8 = brushfire(grid, "chessboard")
    assert d8[2].tolist() == [0, 1, 2, 2, 2, 1, 0]
    assert d8[:, 3].tolist() == [0, 1, 2, 1, 0]
    d4 = brushfire(grid, "taxicab")
    assert d4[1, 1] == 1 and d4[2, 2] == 2 and d4[2, 3] == 2
    with pytest.raises(ValueError):
        brushfire(grid, "hamming")


def test_voronoi_of_a_corridor_is_its_centre_line():
    grid = grid_from_rows(["###########",
                           "#.........#",
                           "#.........#",
                           "#.........#",
                           "#.........#",
                           "#.........#",
                           "###########"])
    ridge = voronoi(brushfire(grid, "euclidean"))
    # Rows 1..5 are free; row 3 is equidistant from both long walls.
    assert ridge[3, 3:8].all()
    # Away from the end walls (whose corners add their own diagonal branches) nothing else is a ridge.
    assert not ridge[[1, 2, 4, 5], 4:7].any()
    assert not ridge[0].any() and not ridge[6].any()  # walls are never on the diagram


def test_voronoi_of_a_square_room_contains_the_centre_and_the_diagonals():
    grid = grid_from_rows(["#########"] + ["#.......#"] * 7 + ["#########"])
    ridge = voronoi(brushfire(grid, "chessboard"))
    assert ridge[4, 4]
    assert ridge[2, 2] and ridge[6, 6] and ridge[2, 6]
    assert not ridge[1, 4]  # next to a wall
