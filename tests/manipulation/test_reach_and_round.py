"""Pure skills for the take_object pairs: the sideways shift before a far grasp, a ball's grasp, and a
place that keeps the hand's tilt (known answers, no simulator)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.robot_spec import PREPARE_POSE
from servicebot.skills import grasp_planning as gp
from servicebot.skills.inverse_kinematics import NewtonRaphsonIK
from servicebot.skills.kinematics import arm_chain, load_robot


@pytest.fixture(scope="module")
def left_ik():
    return NewtonRaphsonIK(arm_chain(load_robot(), "left"), seed=0)


def test_sidestep_is_zero_within_the_band_and_brings_a_far_object_to_the_arms_lane():
    assert gp.sidestep_for_reach([0.5, 0.15, 0.8]) == 0.0
    assert gp.sidestep_for_reach([0.5, -0.25, 0.8]) == 0.0
    # The apple from the kitchen location: 0.5 m to the left -> move 0.35 m left, it ends 0.15 m left.
    assert gp.sidestep_for_reach([0.6, 0.5, 0.94]) == pytest.approx(0.35)
    assert gp.sidestep_for_reach([0.6, -0.4, 0.94]) == pytest.approx(-0.25)


def test_tilted_frontal_frame_keeps_the_fingers_closing_horizontally():
    r = gp.frontal_rotation(0.3, pitch=0.4)
    assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
    d = -r[:, 2]
    assert d[2] == pytest.approx(-math.sin(0.4))               # pointing down by the pitch
    assert math.atan2(d[1], d[0]) == pytest.approx(0.3)         # along the yaw
    assert abs(r[2, 1]) < 1e-12                                 # closing line still horizontal


def test_a_ball_on_the_kitchen_counter_is_grasped_tilted_at_its_centre(left_ik):
    ball = gp.Cylinder((0.6, 0.15, 0.94), 0.04, 0.08, round=True)
    plan = gp.plan_grasp(left_ik, ball, "left", PREPARE_POSE["left"])
    assert plan.kind == "frontal" and plan.pitch == pytest.approx(0.4)
    assert np.allclose(plan.grasp[:3, 3], ball.centre, atol=1e-9)
    assert np.allclose(left_ik.chain.fk(plan.q_grasp)[:3, 3], ball.centre, atol=2e-3)
    # The same object as a can: a level grasp, its grip centre above the middle, within the height band.
    can = gp.Cylinder((0.6, 0.15, 0.94), 0.04, 0.08)
    assert gp.frontal_grasp_height(can, gp.GraspSettings()) == pytest.approx(0.9 + 0.065)


def test_place_keeps_the_grasps_tilt_so_the_object_keeps_its_orientation(left_ik):
    q = np.asarray(PREPARE_POSE["left"], dtype=float)
    plan = gp.plan_place(left_ik, "left", [0.5, 0.25], 0.9, 0.04, "frontal", q, pitch=0.4)
    d = -plan.release[:3, 2]
    assert d[2] == pytest.approx(-math.sin(0.4))
    assert plan.release[2, 3] == pytest.approx(0.9 + 0.04 + gp.GraspSettings().place_clearance)
    assert np.allclose(plan.release[:2, 3], [0.5, 0.25])        # no depth offset along a tilted approach
