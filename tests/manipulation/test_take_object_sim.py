"""take_object in the simulator: the apple off the kitchen counter (a sideways shift, a tilted grasp of a
ball, tucked in), and the whole mission with the pringles to the dining table, judged by ground truth."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from py_trees.common import Status

from servicebot.behaviors.manipulation import Carry, Grasp
from tests.manipulation.harness import inject_detection, run, start_at

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]


def test_apple_at_the_end_of_the_counter_is_reached_by_a_sidestep_grasped_and_tucked_in(house):
    mission = start_at(house, "kitchen", seed=3)
    try:
        inject_detection(mission, "apple")
        start_robot = mission.truth.robot_pose()
        grasp = Grasp(mission.context, object="apple")
        assert run(mission, grasp, 60) == Status.SUCCESS, grasp.feedback_message
        moved = mission.truth.robot_pose()
        # The base moved ~0.35 m to its left (map +y here) and faces the counter again.
        assert moved[1] - start_robot[1] == pytest.approx(0.35, abs=0.05)
        assert abs(np.degrees(moved[2] - start_robot[2])) < 3
        assert mission.scorer.check({"object_lifted": {"object": "apple"}})[0]
        carry = Carry(mission.context)
        assert run(mission, carry, 20) == Status.SUCCESS, carry.feedback_message
        pos, _ = mission.truth.object_pose("apple")
        # Tucked in but not lowered: the hand reaches only ~1.02 m close to the body, the apple stays clear of
        # the counter (its bottom above 0.9 m).
        assert pos[2] - 0.04 > 0.9 + 0.05 and mission.scorer.held_by("apple") is not None
    finally:
        mission.close()


def test_take_the_pringles_to_the_dining_table_puts_them_upright_on_it():
    from servicebot.behaviors.suite import run_one

    result = run_one(str(ROOT / "scenarios" / "take_object" / "pringles_to_table.yaml"))
    assert result.ok, result.failure


def test_a_drink_slipping_out_on_the_way_stops_the_mission_with_a_spoken_reason(tmp_path):
    # The fault makes the drink frictionless for a moment while it is carried: it slides out between the
    # fingers, which then close on nothing. The holding guard must notice within a few ticks, stop the
    # drive and end the mission with the reason said aloud, long before the kitchen.
    import json

    from servicebot.behaviors.suite import run_one

    result = run_one(str(ROOT / "scenarios" / "missions" / "object_dropped_in_transport.yaml"))
    assert result.ok and not result.success
    assert result.failure in ("Holding: the drink slipped out of the left gripper",
                              "Holding: the drink slipped out of the right gripper")
    events = json.loads(Path(result.report).read_text())["events"]
    fault = next(e["t"] for e in events if e["kind"] == "fault")
    dropped = next(e["t"] for e in events if e["kind"] == "dropped")
    assert 0 < dropped - fault < 1.0
    assert any(e["kind"] == "say" and "slipped out" in e["text"] for e in events if e["t"] >= dropped)
    assert not any(e["kind"] == "arrived" and e.get("goal") == "kitchen" for e in events)
