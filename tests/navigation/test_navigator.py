"""The navigation loop on hand-made grids, with a kinematic robot and a ray-cast laser (no simulator).

The world grid holds a box the robot's map does not know; the laser is simulated on the world, the
navigator only gets the map, the pose estimate (here: the true pose) and the scans.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from servicebot.skills.localizer import Localizer, LocalizerConfig, compose, relative
from servicebot.skills.navigator import ARRIVED, FAILED, Navigator
from servicebot.skills.particle_filter import ParticleFilterConfig
from servicebot.skills.raycast import RayCaster, laser_angles
from tests.skills.nav_maps import add_box, box_room

ANGLES = laser_angles(480)
BOX = (2.8, 1.3, 3.2, 1.7)  # x0, y0, x1, y1: on the straight line from (1, 1.5) to (5, 1.5)


def drive(navigator: Navigator, world, pose, goal, steps: int = 1200, scans: bool = True, dt: float = 0.05):
    """Unicycle robot under the navigator; returns the true poses and the last NavStep."""
    caster = RayCaster(world)
    pose = np.array(pose, dtype=float)
    navigator.set_goal(goal)
    trail, step = [pose.copy()], None
    for k in range(steps):
        scan = None
        if scans and k % 2 == 0:  # the laser at 10 Hz, the loop at 20 Hz
            scan = SimpleNamespace(ranges=caster.cast(pose, ANGLES, 0.17)[0], angles=ANGLES, stamp=k * dt)
        step = navigator.step(pose, scan, dt, k * dt)
        if step.status in (ARRIVED, FAILED):
            break
        pose = pose + np.array([step.v * math.cos(pose[2]) * dt, step.v * math.sin(pose[2]) * dt, step.w * dt])
        trail.append(pose.copy())
    return np.array(trail), step


def room_with_box():
    grid = box_room(6.0, 3.0)
    world = add_box(box_room(6.0, 3.0), *BOX)
    return grid, world


def inside_box(points, margin):
    x0, y0, x1, y1 = BOX
    p = np.asarray(points)
    return (p[:, 0] > x0 - margin) & (p[:, 0] < x1 + margin) & (p[:, 1] > y0 - margin) & (p[:, 1] < y1 + margin)


def test_reaches_the_goal_pose_in_an_empty_room():
    grid = box_room(6.0, 3.0)
    trail, step = drive(Navigator(grid), grid, (1.0, 1.5, math.pi / 2), (5.0, 1.0, math.pi))
    assert step.status == ARRIVED
    end = trail[-1]
    assert math.hypot(end[0] - 5.0, end[1] - 1.0) < 0.05
    assert abs(math.atan2(math.sin(end[2] - math.pi), math.cos(end[2] - math.pi))) < math.radians(2)


def test_unknown_box_is_marked_and_the_path_goes_around_it():
    grid, world = room_with_box()
    navigator = Navigator(grid)
    trail, step = drive(navigator, world, (1.0, 1.5, 0.0), (5.0, 1.5, 0.0))
    assert step.status == ARRIVED
    assert not inside_box(trail, 0.21).any()  # the base never touched the box
    marked = navigator.grid.cell_to_world(np.argwhere(navigator.marked))
    assert inside_box(marked, 0.1).sum() >= 8 and inside_box(marked, 0.1).all()  # only the box is marked


def test_a_path_blocked_by_a_new_obstacle_is_replanned():
    grid, world = room_with_box()
    navigator = Navigator(grid)
    navigator.set_goal((5.0, 1.5, 0.0))
    first = navigator.step((1.0, 1.5, 0.0), None, 0.05, 0.0)  # no scan yet: plans on the map alone
    assert first.status == "follow" and inside_box(navigator.path, 0.0).any()
    trail, step = drive(navigator, world, (1.0, 1.5, 0.0), (5.0, 1.5, 0.0))
    assert step.status == ARRIVED
    assert not inside_box(navigator.path, 0.25).any()


def test_marks_clear_when_the_obstacle_is_gone():
    grid, world = room_with_box()
    navigator = Navigator(grid)
    pose = np.array([1.0, 1.5, 0.0])
    caster_box, caster_empty = RayCaster(world), RayCaster(grid)
    navigator.observe(pose, SimpleNamespace(ranges=caster_box.cast(pose, ANGLES, 0.17)[0], angles=ANGLES), 0.0)
    assert navigator.marked.sum() > 0
    navigator.observe(pose, SimpleNamespace(ranges=caster_empty.cast(pose, ANGLES, 0.17)[0], angles=ANGLES), 1.0)
    assert navigator.marked.sum() == 0


def test_goal_inside_an_obstacle_fails_with_a_reason():
    grid = add_box(box_room(6.0, 3.0), 4.0, 1.0, 5.0, 2.0)
    trail, step = drive(Navigator(grid), grid, (1.0, 1.5, 0.0), (4.5, 1.5, 0.0), steps=50)
    assert step.status == FAILED
    assert "blocked" in step.reason and "4.5" in step.reason


def test_compose_and_relative_are_inverse():
    a, b = np.array([1.0, 2.0, 0.7]), np.array([-0.5, 3.0, -2.9])
    np.testing.assert_allclose(compose(a, relative(a, b)), b, atol=1e-12)
    np.testing.assert_allclose(relative(a, compose(a, [0.3, -0.1, 0.2])), [0.3, -0.1, 0.2], atol=1e-12)


def test_localizer_uses_the_odometry_at_the_scan_stamp():
    """Scans arrive 0.1 s late; the estimate still matches the truth within centimetres while moving."""
    grid = add_box(add_box(box_room(8.0, 2.0), 2.0, 0.0, 2.4, 0.5), 5.0, 1.4, 5.5, 2.0)
    caster = RayCaster(grid)
    config = LocalizerConfig(filter=ParticleFilterConfig(n_particles=500, beams=90, sigma=0.05))
    localizer = Localizer(grid, ANGLES, config, rng=3)
    rng = np.random.default_rng(4)
    truth = lambda t: np.array([1.0 + 0.5 * t, 1.0, 0.0])  # noqa: E731 - 0.5 m/s along the room
    odom_offset = np.array([10.0, -3.0, 0.5])  # the odometry frame is not the map frame
    odom = lambda t: compose(odom_offset, truth(t))  # noqa: E731
    localizer.feed(0.0, odom(0.0))
    localizer.start_tracking(truth(0.0) + [0.08, -0.05, 0.03], std=(0.1, 0.1, 0.05))
    errors = []
    for k in range(1, 160):
        t = k * 0.05
        scan = None
        stamp = round(t - 0.1, 6)
        if k % 2 == 0 and stamp >= 0:
            ranges = caster.cast(truth(stamp), ANGLES, 0.17)[0]
            scan = SimpleNamespace(ranges=ranges + rng.normal(0, 0.01, ranges.shape), stamp=stamp)
        localizer.feed(t, odom(t), scan)
        errors.append(math.hypot(*(localizer.estimate[:2] - truth(t)[:2])))
    assert localizer.updates >= 10
    assert max(errors[-40:]) < 0.04
