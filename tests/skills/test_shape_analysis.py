"""PCA of object points: standing and lying cylinders, spheres, planes and lines."""
import numpy as np
import pytest

from servicebot.skills.shape_analysis import analyze_shape, dimensionality, principal_axes


def cylinder_points(rng, radius, height, axis, count=3000, visible_half=None):
    """Points on a cylinder's side (and caps) around ``axis`` through the origin."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    angle = rng.uniform(0, 2 * np.pi, count) if visible_half is None else rng.uniform(-np.pi / 2, np.pi / 2, count)
    along = rng.uniform(-height / 2, height / 2, count)
    side = np.outer(np.cos(angle) * radius, e1) + np.outer(np.sin(angle) * radius, e2) + np.outer(along, axis)
    return side


def test_standing_cylinder():
    rng = np.random.default_rng(0)
    points = cylinder_points(rng, 0.033, 0.225, (0, 0, 1)) + [1.0, 0.2, 0.86]
    shape = analyze_shape(points)
    assert shape.pose == "standing"
    assert abs(shape.main_axis @ [0, 0, 1]) > 0.999
    assert shape.height == pytest.approx(0.225, abs=0.006)
    assert shape.width == pytest.approx(0.066, abs=0.003)
    assert shape.centroid == pytest.approx([1.0, 0.2, 0.86], abs=0.003)


def test_lying_cylinder_half_visible():
    rng = np.random.default_rng(1)
    axis = np.array([np.cos(0.5), np.sin(0.5), 0.0])
    points = cylinder_points(rng, 0.033, 0.225, axis, visible_half=True)
    shape = analyze_shape(points)
    assert shape.pose == "lying"
    assert abs(shape.main_axis @ axis) > 0.999
    assert shape.length == pytest.approx(0.225, abs=0.006)
    assert shape.width == pytest.approx(0.225, abs=0.006)
    assert shape.height <= 0.066 + 1e-9


def test_standing_in_the_camera_frame_with_a_tilted_up():
    """The same can seen by a camera pitched down: 'up' in the optical frame is not (0, 0, 1)."""
    rng = np.random.default_rng(2)
    pitch = 0.8
    up_in_camera = np.array([0.0, -np.cos(pitch), np.sin(pitch)])  # y down, z forward
    points = cylinder_points(rng, 0.033, 0.12, up_in_camera) + [0.0, 0.1, 1.0]
    assert analyze_shape(points, up=up_in_camera).pose == "standing"
    assert analyze_shape(points, up=[0, 0, 1]).pose == "lying"  # wrong 'up', wrong answer: 'up' matters


def test_sphere_is_round():
    rng = np.random.default_rng(3)
    direction = rng.normal(size=(2000, 3))
    points = 0.04 * direction / np.linalg.norm(direction, axis=1, keepdims=True)
    shape = analyze_shape(points)
    assert shape.pose == "round" and shape.kind == "volume"
    assert shape.width == pytest.approx(0.08, abs=0.004)


def test_course_reading_of_eigenvalues():
    rng = np.random.default_rng(4)
    plane = np.column_stack([rng.uniform(0, 1, 500), rng.uniform(0, 1, 500), rng.normal(0, 0.005, 500)])
    line = np.column_stack([rng.uniform(0, 1, 500), rng.normal(0, 0.005, 500), rng.normal(0, 0.005, 500)])
    blob = rng.normal(size=(500, 3))
    assert dimensionality(principal_axes(plane).variances) == "plane"
    assert dimensionality(principal_axes(line).variances) == "line"
    assert dimensionality(principal_axes(blob).variances) == "volume"
    pca = principal_axes(plane)
    assert abs(pca.axes[:, 2] @ [0, 0, 1]) > 0.999  # the small eigenvalue's vector: the plane's normal
    assert np.all(np.diff(pca.variances) <= 0)
