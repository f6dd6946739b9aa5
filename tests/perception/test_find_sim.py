"""find_object in the simulated house: known object positions (ground truth) must be found within 2 cm."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import py_trees
import pytest
from py_trees.common import Status

from servicebot.behaviors.context import MissionContext
from servicebot.behaviors.perception import FindObject, LookAt, head_controller, resolve_surface, surface_plan
from servicebot.cli import main
from servicebot.commands.perception import run_find
from servicebot.scenario import Scenario, load_scenario

pytestmark = pytest.mark.sim

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios" / "perception"


@pytest.mark.parametrize("name", ["drink", "pringles"])
def test_finds_objects_on_the_desk(house, name):
    result = run_find(Scenario(house, seed=1), name)
    assert result["found"], result
    assert result["frame"] == "map" and result["place"] == "desk"
    # With navigation in the library the robot drives to the desk and localizes on the way.
    assert result["map_source"] == "localizer"
    assert result["error_m"] < 0.02
    truth = np.array(house.object(name).position)  # where the house puts it (it stands still)
    assert np.linalg.norm(np.array(result["position"]) - truth) < 0.02


def test_absent_object_is_reported_not_found(house):
    scenario = load_scenario(SCENARIOS / "desk_without_drink.yaml")
    result = run_find(scenario, "drink", location="desk")
    assert not result["found"] and result["position"] is None and result["error_m"] is None
    assert "the drink is not on the desk" in result["reason"]
    # It searched the desk and then turned the base all the way round before giving up.
    assert "views" in result["reason"] and result["sim_time_s"] > 3


def test_drink_beside_red_apple_is_told_apart(house):
    scenario = load_scenario(SCENARIOS / "drink_beside_apple.yaml")
    apple = np.array(scenario.house.object("apple").position)
    drink = run_find(scenario, "drink")
    found_apple = run_find(scenario, "apple", location="desk")
    assert drink["found"] and found_apple["found"]
    assert drink["error_m"] < 0.02 and found_apple["error_m"] < 0.02
    assert np.linalg.norm(np.array(found_apple["position"]) - apple) < 0.02
    # 10 cm apart: neither was mistaken for the other.
    assert np.linalg.norm(np.array(drink["position"]) - np.array(found_apple["position"])) > 0.08


def test_clutter_in_catalog_colours_is_not_taken_for_the_objects(house):
    scenario = load_scenario(SCENARIOS / "desk_clutter.yaml")
    for name in ("drink", "pringles"):
        result = run_find(scenario, name)
        assert result["found"] and result["error_m"] < 0.02, result


def run_tree(world, context, children, limit=60.0):
    root = py_trees.composites.Sequence("test", memory=True, children=children)
    root.setup_with_descendants()
    while world.time < limit:
        root.tick_once()
        if root.status in (Status.SUCCESS, Status.FAILURE):
            break
        world.step(seconds=0.05)
    return root.status


class FakeLocalizer:
    def __init__(self, estimate):
        self.estimate = estimate


def test_turns_to_a_surface_behind_writes_the_detection_and_looks_at_it(house):
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.interface import RobotInterface
    from servicebot.sim.world import SimWorld

    x, y, yaw = house.locations["desk"].pose
    start = (x, y, yaw + math.pi)  # the desk is behind the robot
    with SimWorld(house, seed=2, start=start) as world:
        robot = RobotInterface(world)
        # A localizer that is 0.5 m off in x: the map position must follow it (and say so).
        localizer = FakeLocalizer(np.array([x + 0.5, y, yaw + math.pi]))
        context = MissionContext(house, clock=lambda: world.time, robot=robot, services={"localizer": localizer})
        find = FindObject(context, object="drink")
        status = run_tree(world, context, [find])
        assert status == Status.SUCCESS, context.last_failure
        record = find.blackboard.get("detections/drink")
        assert set(record) >= {"base", "odom_pose", "map", "height", "radius", "standing", "confidence", "stamp",
                               "map_source"}
        assert record["standing"] and record["height"] == pytest.approx(0.12) and record["radius"] == 0.033
        # It turned round toward the desk as the (0.5 m off) localizer places it: by more than 2 rad.
        assert abs(math.remainder(record["odom_pose"][2] - start[2], 2 * math.pi)) > 2.0
        truth, _ = GroundTruth(world).object_pose("drink")
        pose = world.robot.base_pose()  # no driving since: the detection's base frame is the current one
        c, s = math.cos(pose[2]), math.sin(pose[2])
        d = truth - np.array([pose[0], pose[1], 0.0])
        truth_base = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])
        assert np.linalg.norm(np.array(record["base"]) - truth_base) < 0.02
        assert record["map_source"] == "localizer"
        # The estimate was at the start pose, 0.5 m east of the truth, and it did not follow the turn: the map
        # position is the base position placed at that estimate.
        ex, ey, eyaw = localizer.estimate
        expected = np.array([ex + math.cos(eyaw) * record["base"][0] - math.sin(eyaw) * record["base"][1],
                             ey + math.sin(eyaw) * record["base"][0] + math.cos(eyaw) * record["base"][1],
                             record["base"][2]])
        assert np.allclose(record["map"], expected, atol=1e-9)

        head = head_controller()
        pan, tilt = robot.joints.as_dict()["head_pan"], robot.joints.as_dict()["head_tilt"]
        robot.head(pan + 0.6, 0.0)  # look away first
        world.step(seconds=1.0)
        look = LookAt(context, object="drink")
        assert run_tree(world, context, [look], limit=world.time + 10) == Status.SUCCESS, context.last_failure
        joints = robot.joints.as_dict()
        assert head.aim_error(joints["head_pan"], joints["head_tilt"], truth_base) < 0.03
    py_trees.blackboard.Blackboard.storage.pop("/detections/drink", None)


def test_surface_names_and_defaults_resolve_or_fail_clearly(house):
    desk_pose = house.locations["desk"].pose
    assert resolve_surface(house, "desk", desk_pose) == ("desk", "")
    assert resolve_surface(house, "table", desk_pose) == ("dining table", "")  # a location: its surface
    assert resolve_surface(house, "", desk_pose) == ("desk", "")  # where the robot is
    place, reason = resolve_surface(house, "home", desk_pose)
    assert place is None and "faces no surface" in reason
    place, reason = resolve_surface(house, "attic", desk_pose)
    assert place is None and "neither a place" in reason and "dining table" in reason
    place, reason = resolve_surface(house, "", (5.0, 5.0, 0.0))
    assert place is None and "give a place" in reason


def test_search_plan_covers_the_desk_and_turns_toward_it_when_behind(house):
    x, y, yaw = house.locations["desk"].pose
    turn, search = surface_plan(house.places["desk"], (x, y, yaw), 0.12, head_controller())
    assert turn == 0.0 and search.steps[0].pan == 0.0 and -1.0 < search.steps[0].tilt < -0.5
    turn, _ = surface_plan(house.places["desk"], (x, y, yaw + math.pi), 0.12, head_controller())
    assert abs(abs(turn) - math.pi) < 1e-6


def test_find_cli_prints_the_json_answer(capsys):
    assert main(["find", "pringles", "--json", "--seed", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["found"] is True and out["frame"] == "map" and len(out["position"]) == 3
    assert isinstance(out["error_m"], float) and out["error_m"] < 0.02


def test_find_cli_unknown_object_lists_the_catalog(capsys):
    assert main(["find", "bottle"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown object 'bottle'" in err[0] and "drink" in err[0] and "pringles" in err[0]
