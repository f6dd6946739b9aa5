"""Grasp, lift, place and hold in the simulator, judged by ground truth (the behaviours never see it)."""
from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from servicebot.behaviors.manipulation import Carry, Grasp, HandOver, PlaceOn, PrepareArms, arm_driver
from servicebot.robot_spec import PREPARE_POSE
from tests.manipulation.harness import inject_detection, run, start_at

pytestmark = pytest.mark.sim


def test_grasp_lifts_the_drink_with_both_fingers_then_places_it_elsewhere_on_the_desk(house):
    mission = start_at(house, "desk", seed=0)
    try:
        inject_detection(mission, "drink")
        start, _ = mission.truth.object_pose("drink")
        grasp = Grasp(mission.context, object="drink")
        assert run(mission, grasp, 40) == Status.SUCCESS, grasp.feedback_message
        lift, held = mission.scorer.lift("drink")
        assert lift >= 0.05 and held >= 2.0
        assert mission.scorer.held_by("drink") == "left"   # the drink stands left of the robot's middle
        assert mission.scorer.check({"object_lifted": {"object": "drink"}})[0]
        place = PlaceOn(mission.context, place="desk")
        assert run(mission, place, 40) == Status.SUCCESS, place.feedback_message
        mission.world.step(seconds=1.0)
        ok, detail = mission.scorer.check({"object_on": {"object": "drink", "place": "desk"}})
        assert ok, detail
        end, _ = mission.truth.object_pose("drink")
        assert np.linalg.norm(end[:2] - start[:2]) > 0.08   # another spot, away from where it stood
        assert not [c for c in mission.world.collision_log if c.other == "wall"]
    finally:
        mission.close()


def test_grasp_lifts_the_pringles_with_the_right_arm_carries_and_holds_them_out(house):
    mission = start_at(house, "desk", seed=1)
    try:
        inject_detection(mission, "pringles")
        grasp = Grasp(mission.context, object="pringles", arm="right")
        assert run(mission, grasp, 40) == Status.SUCCESS, grasp.feedback_message
        assert mission.scorer.check({"object_lifted": {"object": "pringles"}})[0]
        assert mission.scorer.held_by("pringles") == "right"
        carry = Carry(mission.context)
        assert run(mission, carry, 20) == Status.SUCCESS, carry.feedback_message
        pos, _ = mission.truth.object_pose("pringles")
        robot = mission.truth.robot_pose()
        ahead = (pos[0] - robot[0]) * np.cos(robot[2]) + (pos[1] - robot[1]) * np.sin(robot[2])
        assert ahead < 0.37 and mission.scorer.held_by("pringles") == "right"   # tucked in for driving
        assert mission.truth.object_upright("pringles")
        hand = HandOver(mission.context)
        assert run(mission, hand, 30) == Status.SUCCESS, hand.feedback_message
        ok, detail = mission.scorer.check({"object_held_out": {"object": "pringles"}})
        assert ok, detail
    finally:
        mission.close()


def test_grasp_fails_cleanly_without_a_detection_and_when_the_object_is_not_there(house):
    mission = start_at(house, "desk", seed=2)
    try:
        grasp = Grasp(mission.context, object="drink")
        assert run(mission, grasp, 5) == Status.FAILURE
        assert "find_object" in grasp.feedback_message
        # A detection 12 cm beside the drink (nothing there): the fingers close on nothing.
        record = inject_detection(mission, "drink")
        record["base"][1] -= 0.12
        record["base"][0] -= 0.05
        from py_trees.blackboard import Blackboard
        Blackboard.storage["/detections/drink"] = record
        grasp = Grasp(mission.context, object="drink", arm="left")
        assert run(mission, grasp, 40) == Status.FAILURE
        assert "closed on nothing" in grasp.feedback_message or "slipped" in grasp.feedback_message
        assert mission.scorer.held_by("drink") is None
    finally:
        mission.close()


def test_arm_controller_tracks_and_holds_the_prepare_pose_under_gravity(house):
    mission = start_at(house, "home", seed=0)
    try:
        prepare = PrepareArms(mission.context, arm="both")
        assert run(mission, prepare, 10) == Status.SUCCESS, prepare.feedback_message
        arms = arm_driver(mission.context)
        mission.world.step(seconds=1.0)
        for side in ("left", "right"):
            error = np.abs(arms.joint_positions(side) - np.array(PREPARE_POSE[side]))
            assert error.max() < 0.005, (side, error)   # steady-state error under gravity
            assert arms.controller(side).tracking.max_abs.max() < 0.05
    finally:
        mission.close()
