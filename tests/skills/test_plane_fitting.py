"""RANSAC plane, points above it and Euclidean clusters: a table with boxes on it, plus outliers."""
import numpy as np
import pytest

from servicebot.skills.plane_fitting import (Plane, euclidean_clusters, fit_plane_least_squares,
                                             points_above_plane, ransac_iterations, ransac_plane,
                                             segment_tabletop)


def random_rotation(rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def box_surface(rng, center, size, count):
    """Points on the top and the four sides of an axis-aligned box standing on z = its bottom."""
    center, size = np.asarray(center), np.asarray(size)
    points = rng.uniform(-0.5, 0.5, size=(count, 3)) * size
    face = rng.integers(0, 5, count)  # 0: top, 1-4: sides
    points[face == 0, 2] = size[2] / 2
    points[face == 1, 0] = size[0] / 2
    points[face == 2, 0] = -size[0] / 2
    points[face == 3, 1] = size[1] / 2
    points[face == 4, 1] = -size[1] / 2
    return points + center


def table_scene(seed=0):
    """A 1 x 0.8 m table top at z = 0.75 (noise 2 mm), two boxes on it, 25 % outliers; randomly rotated."""
    rng = np.random.default_rng(seed)
    table = np.column_stack([rng.uniform(0, 1.0, 6000), rng.uniform(0, 0.8, 6000),
                             0.75 + rng.normal(0, 0.002, 6000)])
    box_a = box_surface(rng, (0.3, 0.4, 0.80), (0.06, 0.06, 0.10), 800)
    box_b = box_surface(rng, (0.7, 0.3, 0.81), (0.05, 0.08, 0.12), 800)
    outliers = rng.uniform((-0.5, -0.5, 0.0), (1.5, 1.3, 1.6), size=(2500, 3))
    points = np.vstack([table, box_a, box_b, outliers])
    rotation = random_rotation(rng)
    shift = np.array([0.2, -0.4, 1.5])
    return points @ rotation.T + shift, rotation, shift, len(table), (box_a, box_b)


def test_least_squares_plane_is_exact_on_a_plane():
    rng = np.random.default_rng(1)
    normal = np.array([1.0, 2.0, 2.0]) / 3
    base = rng.normal(size=(200, 3))
    points = base - np.outer(base @ normal - 0.5, normal)  # project onto n.p = 0.5
    plane = fit_plane_least_squares(points)
    assert abs(plane.normal @ normal) == pytest.approx(1.0)
    assert np.abs(plane.signed_distance(points)).max() < 1e-12


def test_ransac_finds_the_table_despite_outliers_and_objects():
    points, rotation, shift, n_table, _ = table_scene()
    plane, inliers = ransac_plane(points, rng=7, threshold=0.008, toward=shift + rotation @ [0.5, 0.4, 2.0])
    true_normal = rotation @ [0.0, 0.0, 1.0]
    assert np.degrees(np.arccos(min(plane.normal @ true_normal, 1.0))) < 0.5  # oriented up, toward the camera
    on_table = shift + rotation @ [0.5, 0.4, 0.75]
    assert abs(plane.signed_distance(on_table)) < 0.001
    assert inliers[:n_table].mean() > 0.99
    assert inliers[n_table:].mean() < 0.1


def test_same_seed_same_plane_and_plain_least_squares_is_dragged():
    points, rotation, shift, _, _ = table_scene(seed=2)
    a, _ = ransac_plane(points, rng=5)
    b, _ = ransac_plane(points, rng=5)
    assert np.array_equal(a.normal, b.normal) and a.offset == b.offset
    naive = fit_plane_least_squares(points)
    true_normal = rotation @ [0.0, 0.0, 1.0]
    assert np.degrees(np.arccos(abs(naive.normal @ true_normal))) > 2.0  # what RANSAC is for


def test_clusters_above_the_plane_are_the_boxes():
    points, rotation, shift, _, boxes = table_scene()
    camera = shift + rotation @ [0.5, 0.4, 2.0]
    scene = segment_tabletop(points, rng=3, threshold=0.008, min_height=0.01, max_height=0.3, tolerance=0.02,
                             min_points=100, toward=camera)
    assert len(scene.clusters) == 2
    centroids = sorted((points[c].mean(axis=0) for c in scene.clusters), key=lambda p: -len(p))
    expected = [b.mean(axis=0) @ rotation.T + shift for b in boxes]
    for truth in expected:
        assert min(np.linalg.norm(c - truth) for c in centroids) < 0.01
    # Each cluster is (almost only) one box's points: at most a few stray outliers joined it.
    for cluster in scene.clusters:
        assert 700 <= len(cluster) <= 830


def test_points_above_plane_window():
    plane = Plane(np.array([0.0, 0.0, 1.0]), -0.75)
    points = np.array([[0, 0, 0.755], [0, 0, 0.80], [0, 0, 1.5], [0, 0, 0.5]])
    assert points_above_plane(points, plane, 0.01, 0.5).tolist() == [False, True, False, False]
    assert plane.flipped().oriented_towards(np.array([0, 0, 2.0])).normal @ [0, 0, 1] == 1.0


def test_euclidean_clusters_split_at_gaps():
    rng = np.random.default_rng(0)
    a = rng.uniform(0, 0.05, size=(300, 3))
    b = rng.uniform(0, 0.05, size=(200, 3)) + [0.12, 0, 0]  # 7 cm gap
    chain = np.column_stack([np.linspace(0.3, 0.6, 100), np.zeros(100), np.zeros(100)])  # 3 mm steps
    clusters = euclidean_clusters(np.vstack([a, b, chain]), tolerance=0.02, min_points=50)
    assert [len(c) for c in clusters] == [300, 200, 100]
    assert set(clusters[1]) == set(range(300, 500))


def test_ransac_iterations_formula():
    assert ransac_iterations(0.5, 0.99) == 35
    assert ransac_iterations(0.9, 0.99) < ransac_iterations(0.3, 0.99)
