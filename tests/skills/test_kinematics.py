"""Forward kinematics from the URDF: zero-pose offsets, DoF and groups, chains, transforms, frame tree."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.skills.frames import FrameLookupError, FrameTree, planar_pose
from servicebot.skills.kinematics import (
    GROUPS, KinematicTree, arm_chain, axis_angle_matrix, invert_transform, load_robot, matrix_to_pose,
    matrix_to_rpy, pose_to_matrix, rotation_error, rpy_to_matrix, wrap_angle)

ARM_DROP = 0.08 + 0.06381 + 0.215 + 0.065 + 0.18 + 0.03 + 0.055 + 0.13


@pytest.fixture(scope="module")
def tree() -> KinematicTree:
    return load_robot()


def test_zero_pose_grip_centres_match_urdf_offsets(tree):
    left = tree.fk("la_grip_centre")
    right = tree.fk("ra_grip_centre")
    np.testing.assert_allclose(left[:3, 3], [0.0, 0.195, 1.2 - ARM_DROP], atol=1e-12)
    np.testing.assert_allclose(right[:3, 3], [0.0, -0.195, 1.2 - ARM_DROP], atol=1e-12)
    np.testing.assert_allclose(left[:3, :3], np.eye(3), atol=1e-12)


def test_zero_pose_camera_optical_frame(tree):
    cam = tree.fk("camera_optical_frame")
    # spine 1.2 + pan 0.10 + tilt 0.06 + camera 0.065 up, 0.045 forward; optical z forward, x right, y down.
    np.testing.assert_allclose(cam[:3, 3], [0.045, 0.0, 1.425], atol=1e-12)
    np.testing.assert_allclose(cam[:3, 2], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(cam[:3, 0], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(cam[:3, 1], [0, 0, -1], atol=1e-12)


def test_21_dof_and_groups(tree):
    assert tree.dof == 21
    assert "la_grip_mimic" not in tree.actuated_joints
    grouped = [name for names in GROUPS.values() for name in names]
    assert sorted(grouped) == sorted(tree.actuated_joints)
    assert [len(GROUPS[g]) for g in ("base", "head", "left_arm", "right_arm", "left_gripper", "right_gripper")] \
        == [3, 2, 7, 7, 1, 1]
    lower, upper = tree.limits(GROUPS["left_arm"])
    np.testing.assert_allclose(lower, [-1.7, -0.75, -2.5, -0.5, -2.5, -1.4, -2.5])
    np.testing.assert_allclose(upper, [1.7, 1.85, 2.5, 2.5, 2.5, 2.0, 2.5])
    assert tree.joints["ra_2"].lower == -1.85 and tree.joints["la_1"].effort == 16.0
    with pytest.raises(KeyError, match="known groups"):
        tree.group("legs")


def test_elbow_bend_moves_forearm_forward(tree):
    # la_4 about -y by +pi/2: the forearm (0.18 + 0.03 + 0.055 + 0.13 below the elbow) swings to +x.
    pose = tree.fk("la_grip_centre", {"la_4": math.pi / 2})
    elbow_z = 1.2 - 0.08 - 0.06381 - 0.215 - 0.065
    np.testing.assert_allclose(pose[:3, 3], [0.18 + 0.03 + 0.055 + 0.13, 0.195, elbow_z], atol=1e-12)


def test_chain_matches_tree_and_mimic_follows(tree):
    chain = arm_chain(tree, "left")
    assert chain.joint_names == list(GROUPS["left_arm"])
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = chain.random_configuration(rng)
        np.testing.assert_allclose(chain.fk(q), tree.fk("la_grip_centre", chain.as_dict(q)), atol=1e-12)
        batch = chain.fk_batch(np.stack([q, -q]))
        np.testing.assert_allclose(batch[0], chain.fk(q), atol=1e-12)
    a = tree.fk("la_finger_a", {"la_grip": 0.5}, base="la_link7")
    b = tree.fk("la_finger_b", {"la_grip": 0.5}, base="la_link7")
    # mirrored fingers: rotations about +x and -x by the same angle
    np.testing.assert_allclose(a[:3, :3], axis_angle_matrix([1, 0, 0], 0.5), atol=1e-12)
    np.testing.assert_allclose(b[:3, :3], axis_angle_matrix([-1, 0, 0], 0.5), atol=1e-12)


def test_base_chain_and_between_links(tree):
    base = tree.chain("world", "base_link")
    assert base.joint_names == ["base_x", "base_y", "base_yaw"]
    np.testing.assert_allclose(base.fk([1.0, 2.0, 0.5]), planar_pose(1.0, 2.0, 0.5), atol=1e-12)
    # camera seen from the left grip centre equals the composition through base_link
    q = {"la_1": 0.3, "head_tilt": -0.5}
    direct = tree.fk("camera_optical_frame", q, base="la_grip_centre")
    composed = invert_transform(tree.fk("la_grip_centre", q)) @ tree.fk("camera_optical_frame", q)
    np.testing.assert_allclose(direct, composed, atol=1e-12)
    with pytest.raises(ValueError, match="not an ancestor"):
        tree.chain("la_link7", "base_link")


def test_rpy_round_trip_and_wrap():
    rng = np.random.default_rng(0)
    for _ in range(50):
        rpy = rng.uniform([-math.pi, -1.5, -math.pi], [math.pi, 1.5, math.pi])
        np.testing.assert_allclose(matrix_to_rpy(rpy_to_matrix(*rpy)), rpy, atol=1e-9)
    xyz, rpy = matrix_to_pose(pose_to_matrix([1, 2, 3], [0.1, 0.2, 0.3]))
    np.testing.assert_allclose(xyz, [1, 2, 3])
    np.testing.assert_allclose(rpy, [0.1, 0.2, 0.3])
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    # rotation error is wrapped: +179 deg vs -179 deg about z is 2 deg
    err = rotation_error(rpy_to_matrix(0, 0, math.radians(179)), rpy_to_matrix(0, 0, math.radians(-179)))
    np.testing.assert_allclose(err, [0, 0, math.radians(-2)], atol=1e-9)
    # near pi the axis is still found
    err = rotation_error(axis_angle_matrix([0, 1, 0], math.pi - 1e-9), np.eye(3))
    assert np.linalg.norm(err) == pytest.approx(math.pi, abs=1e-6) and abs(abs(err[1]) - math.pi) < 1e-6


def test_frame_tree_lookups(tree):
    frames = FrameTree()
    frames.set_planar_pose("map", "base_link", 2.0, 1.0, math.pi / 2)
    frames.set_robot_state(tree, {"la_4": math.pi / 2})
    assert "la_grip_centre" in frames and "world" not in frames and "base_x_link" not in frames
    # The gripper is 0.395 m in front of the base (+x of base_link), which faces +y on the map.
    grip_map = frames.transform_points([0.0, 0.0, 0.0], "map", "la_grip_centre")
    np.testing.assert_allclose(grip_map[:2], [2.0 - 0.195, 1.0 + 0.395], atol=1e-12)
    # lookup(target, source) maps source points into target, and the reverse lookup is its inverse
    t = frames.lookup("camera_optical_frame", "map")
    np.testing.assert_allclose(t @ frames.lookup("map", "camera_optical_frame"), np.eye(4), atol=1e-12)
    pts = np.array([[1.0, 2.0, 0.5], [3.0, 1.0, 0.9]])
    back = frames.transform_points(frames.transform_points(pts, "camera_optical_frame", "map"), "map",
                                   "camera_optical_frame")
    np.testing.assert_allclose(back, pts, atol=1e-12)
    np.testing.assert_allclose(frames.transform_vectors([1.0, 0, 0], "map", "base_link"), [0, 1, 0], atol=1e-12)
    frames.set_transform("world_other", "thing", np.eye(4))
    with pytest.raises(FrameLookupError, match="not connected"):
        frames.lookup("map", "thing")
    with pytest.raises(FrameLookupError, match="unknown frame 'nowhere'"):
        frames.lookup("map", "nowhere")
    with pytest.raises(ValueError, match="cycle"):
        frames.set_transform("la_grip_centre", "map", np.eye(4))
