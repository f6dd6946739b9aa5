"""Pure manipulation skills with known answers: grasp frames, arm choice, plans, place spots, the controller."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.behaviors.manipulation import map_to_base, to_current_base
from servicebot.skills import grasp_planning as gp
from servicebot.skills.arm_control import ArmController, WaypointPath
from servicebot.skills.inverse_kinematics import NewtonRaphsonIK
from servicebot.skills.kinematics import arm_chain, load_robot
from servicebot.skills.trajectory import plan_joint_trajectory
from servicebot.robot_spec import PREPARE_POSE


@pytest.fixture(scope="module")
def left_ik():
    return NewtonRaphsonIK(arm_chain(load_robot(), "left"), seed=0)


def test_frontal_frame_approaches_along_its_yaw_and_closes_horizontally():
    r = gp.frontal_rotation(math.radians(30))
    assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
    assert np.allclose(-r[:, 2], [math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0])
    assert abs(r[2, 1]) < 1e-12                 # fingers close along a horizontal line
    top = gp.top_down_rotation(0.4)
    assert np.allclose(-top[:, 2], [0, 0, -1]) and abs(top[2, 1]) < 1e-12


def test_arm_order_takes_the_side_of_the_object_and_the_course_choice_in_the_middle():
    assert gp.arm_order("drink", (0.5, 0.15, 0.8)) == ["left", "right"]
    assert gp.arm_order("drink", (0.5, -0.2, 0.8)) == ["right", "left"]
    assert gp.arm_order("pringles", (0.5, 0.01, 0.8)) == ["left", "right"]   # course: left for pringles
    assert gp.arm_order("drink", (0.5, 0.0, 0.8)) == ["right", "left"]
    assert gp.arm_order("drink", (0.5, 0.3, 0.8), "right") == ["right"]
    with pytest.raises(ValueError):
        gp.arm_order("drink", (0.5, 0.0, 0.8), "middle")


def test_grasp_plan_reaches_the_object_axis_at_a_safe_height_and_lifts_straight_up(left_ik):
    can = gp.Cylinder((0.5, 0.15, 0.81), 0.033, 0.12)
    plan = gp.plan_grasp(left_ik, can, "left", PREPARE_POSE["left"])
    chain = left_ik.chain
    grasp = chain.fk(plan.q_grasp)
    assert plan.kind == "frontal"
    assert np.linalg.norm(grasp[:3, 3] - plan.grasp[:3, 3]) < 1e-3
    assert np.linalg.norm(grasp[:2, 3] - np.array([0.5, 0.15])) < 0.012      # at the axis (+ 1 cm depth)
    assert grasp[2, 3] - can.bottom == pytest.approx(0.065, abs=1e-3)          # wrist clear of the desk
    pre = chain.fk(plan.q_pre_grasp)[:3, 3]
    assert np.allclose(grasp[:3, 3] - pre, 0.10 * plan.approach, atol=1e-3)   # along the gripper axis
    lift = chain.fk(plan.q_lift)[:3, 3]
    assert np.allclose(lift - grasp[:3, 3], [0, 0, 0.10], atol=1e-3)


def test_out_of_reach_object_raises_with_what_was_tried(left_ik):
    with pytest.raises(gp.GraspPlanningError, match="no feasible grasp with the left arm"):
        gp.plan_grasp(left_ik, gp.Cylinder((1.4, 0.15, 0.81), 0.033, 0.12), "left", PREPARE_POSE["left"])


def test_place_spot_is_on_the_surface_and_away_from_other_objects():
    desk = np.array([[0.4, 0.5], [0.4, -0.5], [0.9, -0.5], [0.9, 0.5]])
    spot = gp.choose_place_spot(desk, "left")
    assert spot == pytest.approx([0.45, 0.295])
    busy = gp.choose_place_spot(desk, "left", keep_away=[(0.45, 0.295)])
    assert np.linalg.norm(busy - [0.45, 0.295]) >= 0.12
    far = gp.choose_place_spot(np.array([[0.6, 0.1], [0.6, -0.1], [0.8, -0.1], [0.8, 0.1]]), "left")
    assert far[0] == pytest.approx(0.6, abs=2e-3) and far[1] == pytest.approx(0.1, abs=2e-3)   # nearest corner


def test_detection_is_carried_into_the_current_base_frame():
    # Seen 1 m ahead with the robot at the origin facing +x; the robot then drove 0.4 m and turned left 90 deg.
    now = to_current_base([1.0, 0.0, 0.8], (0.0, 0.0, 0.0), (0.4, 0.0, math.pi / 2))
    assert now == pytest.approx([0.0, -0.6, 0.8], abs=1e-9)
    assert map_to_base([[2.0, 3.0]], (1.0, 1.0, math.pi / 2))[0] == pytest.approx([2.0, -1.0])


def test_waypoint_path_starts_and_ends_at_rest_through_its_waypoints():
    path = WaypointPath.at_speed([[0.0, 0.0], [0.1, 0.0], [0.1, 0.2]], max_joint_speed=0.5)
    q0, v0, _ = path.sample(0.0)
    q1, v1, _ = path.sample(path.duration)
    assert np.allclose(q0, 0) and np.allclose(v0, 0) and np.allclose(q1, [0.1, 0.2]) and np.allclose(v1, 0)
    speeds = [np.linalg.norm(path.sample(t)[1]) for t in np.linspace(0, path.duration, 50)]
    assert max(speeds) <= 0.5 + 1e-9


def test_computed_torque_controller_converges_on_a_coupled_two_joint_arm():
    # A coupled plant M qdd = tau - G with the light joint strongly coupled to the heavy one: per-joint gains
    # on M_ii would oscillate at this step; M(q) a decouples it.
    mass = np.array([[0.5, 0.045], [0.045, 0.005]])
    gravity = np.array([2.0, 0.3])
    dt = 1 / 240
    ctrl = ArmController(["a", "b"], [16.0, 6.0], dt)
    ctrl.follow(plan_joint_trajectory([0.0, 0.0], [0.3, -0.2], 1.0, 2.0), 0.0)
    q, qd = np.zeros(2), np.zeros(2)
    for k in range(480):
        tau = ctrl.update(k * dt, q, qd, gravity, mass)
        qd = qd + dt * np.linalg.solve(mass, tau - gravity)
        q = q + dt * qd
    assert np.abs(q - [0.3, -0.2]).max() < 1e-3
    assert ctrl.tracking.max_abs.max() < 0.02
