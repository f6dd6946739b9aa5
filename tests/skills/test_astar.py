import math
import sys
from pathlib import Path

import numpy as np
import pytest

from servicebot.skills.astar import AStarPlanner, bfs_planner, dijkstra_planner
from servicebot.skills.costmap import cost_map, free_mask
from servicebot.skills.gridmap import OCCUPIED, GridMap

from nav_maps import grid_from_rows

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import astar_reference  # noqa: E402

WALL_WITH_GAP = ["..........",
                 "..........",
                 "....#.....",
                 "....#.....",
                 "....#.....",
                 "....#.....",
                 "....#.....",
                 "....#.....",
                 "..........",
                 ".........."]


def test_a_star_cost_equals_dijkstras_in_both_connectivities():
    grid = grid_from_rows(WALL_WITH_GAP)
    costs = cost_map(grid, 2.0)
    blocked = grid.data == OCCUPIED
    for connectivity, heuristic in ((4, "manhattan"), (8, "euclidean"), (8, "octile")):
        astar = AStarPlanner(grid, costs, connectivity, heuristic).plan_cells((5, 0), (5, 9))
        dijkstra = dijkstra_planner(grid, costs, connectivity).plan_cells((5, 0), (5, 9))
        assert astar.success and dijkstra.success
        assert astar.cost == pytest.approx(dijkstra.cost, rel=1e-12)
        assert tuple(astar.cells[0]) == (5, 0) and tuple(astar.cells[-1]) == (5, 9)
        assert not blocked[astar.cells[:, 0], astar.cells[:, 1]].any()
        steps = np.abs(np.diff(astar.cells, axis=0))
        assert steps.max() == 1 and (steps.sum(axis=1) <= (1 if connectivity == 4 else 2)).all()


def test_straight_line_cost_on_an_empty_grid():
    grid = GridMap(np.zeros((5, 8), dtype=np.int8), 1.0)
    result = AStarPlanner(grid, None, 8).plan_cells((2, 0), (2, 7))
    assert result.cost == pytest.approx(7.0)
    diagonal = AStarPlanner(grid, None, 8).plan_cells((0, 0), (4, 4))
    assert diagonal.cost == pytest.approx(4 * math.sqrt(2))
    assert len(diagonal.cells) == 5


def test_bfs_path_length_is_the_fewest_steps():
    grid = GridMap(np.zeros((10, 10), dtype=np.int8), 1.0)
    four = bfs_planner(grid, 4).plan_cells((0, 0), (9, 9))
    eight = bfs_planner(grid, 8).plan_cells((0, 0), (9, 9))
    assert len(four.cells) == 19 and four.cost == 18
    assert len(eight.cells) == 10 and eight.cost == 9
    walled = grid_from_rows(WALL_WITH_GAP)
    around = bfs_planner(walled, 4).plan_cells((5, 0), (5, 9))
    # Up from row 5 to row 8 past the wall's end, across 9 columns, back down: 3 + 9 + 3 = 15 steps.
    assert around.cost == 15


def test_no_path_is_a_clear_failure_not_an_exception():
    grid = grid_from_rows(["....#....",
                           "....#....",
                           "....#...."])
    result = AStarPlanner(grid).plan_cells((1, 0), (1, 8))
    assert not result.success and "no path" in result.reason and math.isinf(result.cost)
    assert len(result.path) == 0
    blocked = AStarPlanner(grid).plan_cells((1, 0), (1, 4))
    assert not blocked.success and "blocked" in blocked.reason
    outside = AStarPlanner(grid).plan((-5.0, 0.5), (2.5, 0.5))
    assert not outside.success and "outside" in outside.reason
    unknown = grid_from_rows(["..?.."])
    assert "no path" in AStarPlanner(unknown).plan_cells((0, 0), (0, 4)).reason


def test_world_plan_runs_through_cell_centres():
    grid = GridMap(np.zeros((10, 10), dtype=np.int8), 0.5, (-1.0, 2.0))
    result = AStarPlanner(grid).plan((-0.9, 2.1), (3.6, 2.1))
    assert result.success
    assert np.allclose(result.path[0], (-0.75, 2.25)) and np.allclose(result.path[-1], (3.75, 2.25))
    assert result.length_m == pytest.approx(4.5)


def test_matches_the_plain_reference_on_random_maps():
    rng = np.random.default_rng(3)
    for trial in range(6):
        data = np.where(rng.random((30, 40)) < 0.25, OCCUPIED, 0).astype(np.int8)
        data[0, 0] = data[-1, -1] = 0
        grid = GridMap(data, 0.05)
        costs = cost_map(grid, 0.15)
        connectivity = 4 if trial % 2 else 8
        heuristic = "manhattan" if connectivity == 4 else "euclidean"
        planner = AStarPlanner(grid, costs, connectivity, heuristic)
        ours = planner.plan_cells((0, 0), (29, 39))
        ref_cost, ref_path = astar_reference.astar(free_mask(grid).tolist(), planner.cost.tolist(), (0, 0), (29, 39),
                                                   connectivity, heuristic)
        assert ours.success == bool(ref_path)
        if ours.success:
            assert ours.cost == pytest.approx(ref_cost, rel=1e-9)
            assert planner.path_cost(np.array(ref_path)) == pytest.approx(ref_cost, rel=1e-9)


def test_overestimating_heuristics_are_refused():
    grid = GridMap(np.zeros((3, 3), dtype=np.int8), 1.0)
    with pytest.raises(ValueError):
        AStarPlanner(grid, None, 8, "manhattan")
    with pytest.raises(ValueError):
        AStarPlanner(grid, None, 8, "euclidean", unit_costs=True)


def test_heap_pops_keys_in_order():
    from servicebot.skills.astar import _heap_pop, _heap_push
    rng = np.random.default_rng(4)
    keys = rng.random(200)
    heap_keys, heap_items = np.empty(200), np.empty(200, dtype=np.int32)
    size = 0
    for i, key in enumerate(keys):
        size = _heap_push(heap_keys, heap_items, size, key, i)
    popped = []
    while size:
        popped.append(_heap_pop(heap_keys, heap_items, size))
        size -= 1
    assert popped == np.argsort(keys).tolist()


def test_kernel_reports_an_unreachable_goal_itself():
    # The planner rejects this before searching (different regions); the kernel must still say so.
    grid = grid_from_rows(["..#..",
                           "..#..",
                           "..#.."])
    planner = AStarPlanner(grid, None, 4)
    cost, path, expanded = planner._search((1, 0), (1, 4))
    assert math.isinf(cost) and len(path) == 0 and expanded == 6  # the six cells left of the wall
