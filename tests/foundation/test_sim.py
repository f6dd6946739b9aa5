"""The simulated robot against ground truth: laser, depth, driving, odometry, arms, collisions, seeds."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.messages import SensorNoise
from servicebot.robot_spec import ARM_JOINTS, PREPARE_POSE

pytestmark = pytest.mark.sim


@pytest.fixture
def make_world(house):
    from servicebot.sim.world import SimWorld

    worlds = []

    def make(**kwargs):
        kwargs.setdefault("seed", 0)
        world = SimWorld(kwargs.pop("house", house), **kwargs)
        worlds.append(world)
        return world

    yield make
    for world in worlds:
        world.close()


def beam(scan, angle):
    return scan.ranges[np.argmin(np.abs(scan.angles - angle))]


def test_laser_matches_known_walls_within_noise(make_world):
    world = make_world()  # at home (5, 7) facing +x: east wall's face at x 9.95, hall walls' faces at y 5.05 / 8.95
    scan = world.step(seconds=0.2).scan
    laser_x = 5.0 + 0.17
    sigma = world.noise.lidar_sigma
    assert abs(beam(scan, 0.0) - (9.95 - laser_x)) < 4 * sigma
    assert abs(beam(scan, math.pi / 2) - (8.95 - 7.0)) < 4 * sigma
    assert abs(beam(scan, -math.pi / 2) - (7.0 - 5.05)) < 4 * sigma
    assert len(scan.ranges) >= 360 and scan.angles[0] <= -math.pi / 2 and scan.angles[-1] >= math.pi / 2


def test_laser_does_not_see_the_robot_itself(make_world):
    world = make_world()
    world.robot.set_arm_positions("left", [1.2, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0])  # arm swung forward, low
    scan = world.step(seconds=1.5).scan
    assert scan.ranges.min() > 0.5


def test_depth_at_image_centre_matches_a_known_surface(make_world):
    world = make_world()
    world.step(seconds=0.5)
    image = world.capture()
    eye, _ = world.robot.link_pose("camera_link")
    expected = 9.95 - eye[0]
    h, w = image.depth.shape
    assert (w, h) == (640, 480)
    assert abs(image.depth[h // 2, w // 2] - expected) < 0.01
    cloud = image.point_cloud("base")
    centre = cloud[h // 2, w // 2]
    assert abs(centre[0] - (9.95 - 5.0)) < 0.01 and abs(centre[1]) < 0.01


def drive_straight(world, distance: float) -> None:
    world.robot.set_base_velocity(0.3, 0.0)
    while world.sensors.odometry.distance < distance:
        world.step(steps=4)
    world.robot.set_base_velocity(0.0, 0.0)
    world.step(seconds=1.0)


def test_driving_one_metre_ends_within_5_cm(make_world):
    from servicebot.sim.ground_truth import GroundTruth

    world = make_world()
    truth = GroundTruth(world)
    start = truth.robot_pose()
    drive_straight(world, 1.0)
    end = truth.robot_pose()
    assert abs(np.hypot(*(end[:2] - start[:2])) - 1.0) < 0.05
    assert abs(end[1] - start[1]) < 0.05  # non-holonomic: no sideways slide
    assert not world.collision_log


def test_odometry_drift_stays_inside_its_configured_bounds(make_world):
    from servicebot.sim.ground_truth import GroundTruth

    noise = SensorNoise(odom_translation=0.02, odom_rotation=0.02)
    errors = []
    for seed in range(4):
        world = make_world(seed=seed, noise=noise)
        truth = GroundTruth(world)
        origin = truth.robot_pose()
        drive_straight(world, 2.0)
        odom = world.sensors.odometry
        moved_true = truth.robot_pose()[:2] - origin[:2]
        moved_odom = odom.pose[:2] - origin[:2]
        errors.append(np.hypot(*(moved_true - moved_odom)))
        bound = 4 * world.odometry.expected_drift(odom.distance)
        assert errors[-1] < bound, (seed, errors[-1], bound)
        world.close()
    assert max(errors) > 1e-4  # the noise is really applied


def test_same_seed_same_readings(make_world):
    noise = SensorNoise(odom_translation=0.02)
    a, b, c = (make_world(seed=s, noise=noise) for s in (3, 3, 4))
    for world in (a, b, c):
        world.robot.set_base_velocity(0.3, 0.2)
        world.step(seconds=1.0)
    assert np.array_equal(a.sensors.scan.ranges, b.sensors.scan.ranges)
    assert np.array_equal(a.sensors.odometry.pose, b.sensors.odometry.pose)
    assert not np.array_equal(a.sensors.scan.ranges, c.sensors.scan.ranges)


def test_arm_commanded_by_position_holds_its_pose_under_gravity(make_world):
    world = make_world()
    world.robot.set_arm_positions("left", PREPARE_POSE["left"])
    world.robot.set_arm_positions("right", PREPARE_POSE["right"])
    world.step(seconds=3.0)
    for side in ("left", "right"):
        q = world.robot.joint_state(world.time, ARM_JOINTS[side]).position
        assert np.max(np.abs(q - np.array(PREPARE_POSE[side]))) < 0.01, (side, q)


def test_torque_commands_move_the_joints_as_applied(make_world):
    world = make_world()
    robot = world.robot
    joints = ARM_JOINTS["left"]
    start = robot.joint_state(world.time, joints).position
    # Gravity compensation alone: the arm stays (nearly) where it is.
    for _ in range(60):
        robot.set_arm_torques("left", robot.gravity_torques("left"))
        world.step(steps=2)
    still = robot.joint_state(world.time, joints).position
    assert np.max(np.abs(still - start)) < 0.05
    # An extra +1 N m on the elbow (la_4) accelerates it the positive way; the others barely move.
    extra = np.zeros(7)
    extra[3] = 1.0
    for _ in range(60):
        robot.set_arm_torques("left", robot.gravity_torques("left") + extra)
        world.step(steps=2)
    moved = robot.joint_state(world.time, joints).position - still
    assert moved[3] > 0.1
    assert robot.arm_mode("left") == "torque"


def test_driving_into_a_wall_is_reported_as_a_collision(make_world):
    world = make_world(start=(9.3, 7.0, 0.0))  # 0.65 m from the east wall, facing it
    world.robot.set_base_velocity(0.4, 0.0)
    world.step(seconds=3.0)
    assert any(c.other == "wall" for c in world.collision_log)
    assert world.collision_log[0].robot_link in world.robot.link_index


def test_objects_rest_on_their_surfaces(make_world, house):
    from servicebot.sim.ground_truth import GroundTruth

    world = make_world()
    world.step(seconds=1.0)
    truth = GroundTruth(world)
    for obj in house.objects:
        position, _ = truth.object_pose(obj.name)
        assert np.allclose(position, obj.position, atol=0.005), obj.name
        assert truth.object_upright(obj.name)
        assert f"furniture:{obj.place}" in truth.object_contacts(obj.name) or obj.place == "desk"


def test_camera_sees_the_objects_and_the_persons_photo(make_world, house):
    import cv2

    world = make_world(start=house.locations["desk"].pose)
    world.robot.set_head(0.0, -0.8)
    world.step(seconds=1.0)
    hsv = cv2.cvtColor(world.capture().bgr, cv2.COLOR_BGR2HSV)
    for name in ("drink", "pringles"):
        (lo, hi), = house.catalog[name].hsv_ranges
        assert cv2.inRange(hsv, np.array(lo), np.array(hi)).sum() / 255 > 500, name
    world = make_world(start=house.locations["living room"].pose)
    world.robot.set_head(0.0, -0.3)
    world.step(seconds=1.0)
    image, seg = world.capture(segmentation=True)
    panel = world.person_ids[-1]
    mask = seg == panel
    assert mask.sum() > 20000
    assert image.rgb[mask].std(axis=0).mean() > 20  # a photo, not a flat colour


def test_tiny_renderer_fallback_renders_the_same_scene(make_world):
    egl = make_world()
    tiny = make_world(renderer="tiny")
    assert tiny.renderer == "tiny"
    a, b = egl.capture(), tiny.capture()
    assert abs(float(np.median(a.depth)) - float(np.median(b.depth))) < 0.05


def test_two_leg_ray_casting_gives_the_single_cast_ranges(make_world):
    world = make_world(noise=SensorNoise(lidar_sigma=0.0), start=(5.0, 6.0, 0.3))  # long beams down the hall
    two_legs = world.lidar.scan(world.time).ranges
    world.lidar.FIRST_LEG = world.lidar.range_max
    one_cast = world.lidar.scan(world.time).ranges
    assert (two_legs > 4.0).sum() > 20  # the second leg really ran
    assert np.allclose(two_legs, one_cast, atol=1e-9)
