import numpy as np

from servicebot.skills.costmap import inflate
from servicebot.skills.path_smoothing import segments_free
from servicebot.skills.rrt import RRTPlanner

from nav_maps import add_box, box_room


def walled_room():
    """4 x 3 m room with a wall across x = 2 leaving a gap at the top; inflated by 0.1 m."""
    grid = add_box(box_room(4.0, 3.0, 0.05), 1.95, -0.2, 2.05, 2.2)
    return inflate(grid, 0.1)


def test_rrt_and_birrt_find_collision_free_paths_through_the_gap():
    grid = walled_room()
    start, goal = (0.5, 0.5), (3.5, 0.5)
    for bidirectional in (False, True):
        result = RRTPlanner(grid, epsilon=0.5, max_iterations=3000, bidirectional=bidirectional, rng=4).plan(start, goal)
        assert result.success, result.reason
        assert np.allclose(result.path[0], start) and np.allclose(result.path[-1], goal)
        assert segments_free(result.path, grid)
        assert (np.linalg.norm(np.diff(result.path, axis=0), axis=1) <= 0.5 + 1e-9).all()
        assert result.path[:, 1].max() > 2.2  # it went through the gap, not through the wall
        assert result.cost == result.length_m


def test_same_seed_same_tree():
    grid = walled_room()
    a = RRTPlanner(grid, rng=7).plan((0.5, 0.5), (3.5, 0.5))
    b = RRTPlanner(grid, rng=7).plan((0.5, 0.5), (3.5, 0.5))
    assert np.array_equal(a.path, b.path)


def test_failures_are_results_with_reasons():
    grid = walled_room()
    blocked = RRTPlanner(grid, rng=1).plan((0.5, 0.5), (2.0, 1.0))
    assert not blocked.success and "blocked" in blocked.reason
    sealed = inflate(add_box(box_room(4.0, 3.0, 0.05), 1.95, -0.2, 2.05, 3.2), 0.1)
    for bidirectional in (False, True):
        result = RRTPlanner(sealed, max_iterations=300, bidirectional=bidirectional, rng=1).plan((0.5, 0.5), (3.5, 0.5))
        assert not result.success and "no path found in 300 samples" in result.reason
