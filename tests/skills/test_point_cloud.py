"""Depth -> points, robust region centroids and frame changes, on synthetic depth images."""
import math

import numpy as np
import pytest

from servicebot.skills.camera import CameraIntrinsics
from servicebot.skills.point_cloud import (erode_mask, masked_points, organized_cloud, region_centroid,
                                           region_points, to_base_and_map, transform_points, voxel_downsample)

from synthetic_scene import Block, Table, camera_frame_point, look_at, render

K = CameraIntrinsics.from_fov(640, 480, math.radians(60))


def plane_and_box_depth():
    """Looking straight at a wall 1.2 m away with a box face 0.9 m away on pixels [200:280, 300:360)."""
    depth = np.full((480, 640), 1.2, dtype=np.float32)
    depth[200:280, 300:360] = 0.9
    mask = np.zeros((480, 640), dtype=bool)
    mask[200:280, 300:360] = True
    return depth, mask


def test_backprojected_points_lie_where_expected():
    depth, _ = plane_and_box_depth()
    cloud = organized_cloud(depth, K)
    assert cloud.shape == (480, 640, 3)
    assert np.allclose(cloud[..., 2], depth)
    # Pixel (u, v) = (319, 239), on the box, has its centre half a pixel left of and above the optical axis.
    assert cloud[239, 319] == pytest.approx([-0.5 / K.fx * 0.9, -0.5 / K.fy * 0.9, 0.9], rel=1e-6)
    back = K.project(cloud[210:212, 305:307].reshape(-1, 3))
    assert back == pytest.approx(np.array([[305.5, 210.5], [306.5, 210.5], [305.5, 211.5], [306.5, 211.5]]),
                                 abs=1e-3)


def test_box_face_centroid_is_known():
    depth, mask = plane_and_box_depth()
    centroid = region_centroid(depth, mask, K)
    # The face spans pixel centres u 300.5..359.5, v 200.5..279.5: mean u 330, v 240.
    expected = np.array([(330.0 - K.cx) / K.fx * 0.9, (240.0 - K.cy) / K.fy * 0.9, 0.9])
    assert centroid == pytest.approx(expected, abs=1e-6)


def test_centroid_ignores_mixed_edge_pixels_and_holes():
    depth, mask = plane_and_box_depth()
    grown = erode_mask(~mask, 2) ^ True  # the mask grown by 2 pixels: the silhouette band
    band = grown & ~mask
    depth[band] = 1.2  # the segmentation mask bleeds onto the background behind the box
    depth[230:232, 320:330] = 0.0  # a hole with no depth
    depth[250, 340] = np.nan
    noisy_mask = grown
    expected = np.array([(330.0 - K.cx) / K.fx * 0.9, (240.0 - K.cy) / K.fy * 0.9, 0.9])
    naive = masked_points(organized_cloud(depth, K), noisy_mask).mean(axis=0)
    assert np.linalg.norm(naive - expected) > 0.02  # the naive mean is pulled toward the wall
    robust = region_centroid(depth, noisy_mask, K, erode_pixels=2)
    assert np.linalg.norm(robust - expected) < 0.002
    assert region_centroid(depth, noisy_mask, K, method="median")[2] == pytest.approx(0.9)


def test_rendered_box_on_table_top_face_centroid():
    """Camera straight above a box on a table: only the top face is seen, centred on the box's axis."""
    T = look_at((1.0, 0.0, 1.8), (1.0001, 0.0, 0.0))
    box = Block((1.0, 0.0, 0.80), (0.10, 0.06, 0.10), (0.2, 0.4, 0.9))
    _, depth, labels = render(K, T, [box], Table((0.5, 1.5), (-0.5, 0.5), 0.75))
    centroid = region_centroid(depth, labels == 0, K)
    top_centre = camera_frame_point(T, (1.0, 0.0, 0.85))
    assert np.linalg.norm(centroid - top_centre) < 0.002


def test_region_points_drop_depth_outliers():
    depth, mask = plane_and_box_depth()
    depth[260:262, 340:342] = 3.0  # a speck far behind
    points = region_points(organized_cloud(depth, K), mask, erode_pixels=0)
    assert points[:, 2].max() == pytest.approx(0.9)


def test_erosion_never_empties_a_small_mask():
    mask = np.zeros((20, 20), dtype=bool)
    mask[5:7, 5:7] = True
    assert (erode_mask(mask, 2) == mask).all()


def rotation_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def test_transforms_to_base_and_map():
    # Optical frame -> base: camera 1.3 m up looking along base x (optical z = base x, optical x = -base y).
    T_base_camera = np.eye(4)
    T_base_camera[:3, :3] = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0.0]])
    T_base_camera[:3, 3] = (0.1, 0.0, 1.3)
    T_map_base = np.eye(4)
    T_map_base[:3, :3] = rotation_z(math.pi / 2)
    T_map_base[:3, 3] = (2.0, 3.0, 0.0)
    point = np.array([0.2, 0.3, 1.0])  # right, down, ahead
    in_base, in_map = to_base_and_map(point, T_base_camera, T_map_base)
    assert in_base == pytest.approx([1.1, -0.2, 1.0])
    assert in_map == pytest.approx([2.2, 4.1, 1.0])
    many = np.array([point, point * 2])
    assert transform_points(np.linalg.inv(T_base_camera), transform_points(T_base_camera, many)) == pytest.approx(many)
    with pytest.raises(ValueError):
        transform_points(np.eye(3), point)


def test_voxel_downsample_means_per_cell():
    points = np.array([[0.01, 0.01, 0.01], [0.03, 0.03, 0.03], [0.51, 0.5, 0.5]])
    thinned = voxel_downsample(points, 0.1)
    assert sorted(map(tuple, np.round(thinned, 6))) == [(0.02, 0.02, 0.02), (0.51, 0.5, 0.5)]
