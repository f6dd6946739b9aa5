import numpy as np

from servicebot.skills.costmap import inflate
from servicebot.skills.path_smoothing import curvature, resample_path, segments_free, smooth_path, smooth_path_safe

from nav_maps import add_box, box_room


def staircase(n: int = 20) -> np.ndarray:
    """A 4-connected grid path climbing a diagonal: right, up, right, up..."""
    steps = np.array([[1.0, 0.0] if i % 2 == 0 else [0.0, 1.0] for i in range(n)]) * 0.05
    return np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])


def test_smoothing_keeps_end_points_and_lowers_curvature():
    path = staircase()
    smoothed = smooth_path(path)
    assert np.array_equal(smoothed[0], path[0]) and np.array_equal(smoothed[-1], path[-1])
    assert curvature(smoothed) < 0.2 * curvature(path)
    assert np.abs(smoothed - path).max() < 0.05  # b keeps it near the original


def test_a_straight_evenly_spaced_path_is_already_optimal():
    path = np.column_stack([np.linspace(0, 1, 11), np.zeros(11)])
    assert np.allclose(smooth_path(path), path)


def test_more_weight_on_smoothness_smooths_more():
    path = staircase()
    assert curvature(smooth_path(path, a=0.9)) < curvature(smooth_path(path, a=0.2))


def test_safe_smoothing_falls_back_when_the_corner_would_be_cut():
    # An obstacle block whose corner the path hugs: full smoothing would cut into the inflated corner.
    grid = inflate(add_box(box_room(3.0, 3.0, 0.05), 1.0, 1.0, 3.2, 3.2), 0.05)
    corner = np.array([[0.3, 2.8], [0.925, 2.8], [0.925, 0.925], [2.8, 0.925]])  # last free cell centres
    path = resample_path(corner, 0.05)
    assert segments_free(path, grid)
    assert not segments_free(smooth_path(path, a=0.9), grid)
    safe, used = smooth_path_safe(path, grid)
    assert used < 0.9
    assert segments_free(safe, grid)
    assert np.array_equal(safe[0], path[0]) and np.array_equal(safe[-1], path[-1])


def test_resample_keeps_the_end_and_spacing():
    points = resample_path(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.3)
    assert np.allclose(points[:, 0], [0.3, 0.6, 0.9, 1.0])
