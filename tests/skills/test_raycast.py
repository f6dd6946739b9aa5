import math

import numpy as np
import pytest

from servicebot.skills.raycast import RayCaster, laser_angles

from nav_maps import add_box, box_room


def test_ranges_to_the_walls_of_a_box_room():
    room = box_room(4.0, 3.0, 0.05)
    caster = RayCaster(room, 10.0)
    ranges = caster.cast(np.array([1.0, 1.0, 0.0]), np.array([0.0, math.pi / 2, math.pi, -math.pi / 2]))[0]
    assert ranges == pytest.approx([3.0, 2.0, 1.0, 1.0], abs=0.02)
    offset = caster.cast(np.array([1.0, 1.0, 0.0]), np.array([0.0]), sensor_offset=0.17)[0, 0]
    assert offset == pytest.approx(2.83, abs=0.02)
    diagonal = caster.cast(np.array([1.0, 1.0, 0.0]), np.array([-3 * math.pi / 4]))[0, 0]
    assert diagonal == pytest.approx(math.sqrt(2), abs=0.04)


def test_matches_fine_ray_marching_for_many_poses_and_beams():
    grid = add_box(box_room(4.0, 3.0, 0.05), 1.5, 1.0, 2.2, 1.4)
    caster = RayCaster(grid, 6.0)
    rng = np.random.default_rng(2)
    poses = np.column_stack([rng.uniform(0.2, 1.3, 20), rng.uniform(0.2, 2.8, 20), rng.uniform(-3, 3, 20)])
    angles = laser_angles(30)
    ranges = caster.cast(poses, angles)
    assert ranges.shape == (20, 30)
    t = np.arange(0.0, 6.0, 0.002)
    for p, row in zip(poses, ranges):
        for a, r in zip(angles, row):
            xy = p[:2] + t[:, None] * [math.cos(p[2] + a), math.sin(p[2] + a)]
            rc = grid.world_to_cell(xy)
            hit = grid.data[rc[:, 0].clip(0, grid.shape[0] - 1), rc[:, 1].clip(0, grid.shape[1] - 1)] == 100
            expected = t[np.argmax(hit)] if hit.any() else 6.0
            assert abs(r - expected) <= 0.0021  # the reference marches in 2 mm steps


def test_beams_leaving_the_map_return_max_range():
    room = box_room(2.0, 2.0, 0.05)
    room.data[:, -2:] = 0  # open the east wall
    ranges = RayCaster(room, 10.0).cast(np.array([1.0, 1.0, 0.0]), np.array([0.0]))
    assert ranges[0, 0] == 10.0


def test_laser_off_the_map_or_inside_a_wall():
    room = box_room(2.0, 2.0, 0.05)
    caster = RayCaster(room, 10.0, min_range=0.5)  # the min_range jump must not leave the padded grid
    off_map = caster.cast(np.array([[-3.0, 1.0, 0.0], [1.0, 9.0, 1.0]]), laser_angles(9))
    assert (off_map == 10.0).all()
    in_wall = RayCaster(room, 10.0).cast(np.array([-0.07, 1.0, 0.0]), np.array([0.0, math.pi]))[0]
    assert in_wall == pytest.approx([0.0, 0.0], abs=1e-9)
    # With a minimum range the beam starts 0.5 m out, inside the room, and finds the far wall.
    from_wall = caster.cast(np.array([-0.07, 1.0, 0.0]), np.array([0.0]))[0, 0]
    assert from_wall == pytest.approx(2.07, abs=0.02)


def test_max_range_cuts_long_beams():
    room = box_room(4.0, 1.0, 0.05)
    ranges = RayCaster(room, 2.5).cast(np.array([0.5, 0.5, 0.0]), np.array([0.0, math.pi]))[0]
    assert ranges[0] == 2.5 and ranges[1] == pytest.approx(0.5, abs=0.01)


def test_a_broken_pose_sees_nothing():
    room = box_room(2.0, 2.0, 0.05)
    ranges = RayCaster(room, 10.0).cast(np.array([[np.nan, 1.0, 0.0], [1.0, 1.0, np.inf], [1.0, 1.0, 0.0]]),
                                        np.array([0.0]))
    assert ranges[:2, 0].tolist() == [10.0, 10.0] and ranges[2, 0] == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ValueError):
        RayCaster(room, 10.0).cast(np.array([1.0, 1.0, 0.0]), np.array([np.nan]))
