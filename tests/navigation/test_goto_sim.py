"""Navigation in the simulator: goto through the mission runner, a blocked door, a kidnapped robot.

Success is judged by the simulator's ground truth; the navigation loop itself only sees the estimate.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.commands.navigation import noisy_scenario, run_goto
from servicebot.house import Box, occupancy_map
from servicebot.scenario import load_scenario
from servicebot.skills.astar import AStarPlanner
from servicebot.skills.costmap import cost_map, inflate
from servicebot.skills.navigator import NavigatorConfig
from tests.conftest import ROOT
from tests.navigation.harness import pose_error, run_tree, sequence

pytestmark = pytest.mark.sim
SCENARIOS = ROOT / "scenarios" / "navigation"


def test_goto_kitchen_from_home_through_the_runner(house, tmp_path):
    result = run_goto("kitchen", noisy_scenario(house, seed=3), run_dir=tmp_path / "run")
    assert result["success"], result["failure"]
    assert result["final_error_m"] <= 0.10
    assert result["final_heading_error_deg"] <= 5.0
    assert result["collisions"] == 0
    assert result["localization_rms_m"] < 0.05
    assert 10 < result["sim_time_s"] < 60  # about 7 m of driving


def test_box_on_the_route_is_seen_and_replanned_around(house):
    from servicebot.behaviors.navigation import Localize, NavigateTo

    # Out of laser range at the start: the first plan runs through it, the laser finds it on the way.
    scenario = load_scenario(SCENARIOS / "box_before_shelf_room.yaml")
    (box,) = [f.box for f in scenario.house.furniture if f.movable]
    # On the robot's own map the shortest way to the kitchen runs through the box's footprint.
    grid = occupancy_map(house)
    cfg = NavigatorConfig()
    planned = AStarPlanner(inflate(grid, 0.25), cost_map(grid, cfg.cost_radius_m)).plan(
        house.locations["living room"].pose[:2], house.locations["shelf"].pose[:2])
    assert box.contains(planned.path, 0.2).any()
    seen = {}

    def build(context):
        seen["context"] = context
        return sequence(Localize(context, near="living room"), NavigateTo(context, location="shelf"))

    result = run_tree(scenario, build, time_limit=120)
    assert result.status.name == "SUCCESS", result.failure
    distance, heading = pose_error(result.final_pose, house.locations["shelf"].pose)
    assert distance <= 0.10 and heading <= 5.0
    assert result.collisions == []
    replans = [e for e in result.events if e["kind"] == "nav_replan" and "blocked" in e["detail"]]
    assert replans, [e["kind"] for e in result.events]
    navigator = seen["context"].services["navigator"]
    marked_xy = navigator.grid.cell_to_world(np.argwhere(navigator.marked))
    assert Box(box.center, box.size).contains(marked_xy, 0.1).sum() >= 10  # the box is in the obstacle layer
    # The final path keeps clear of the box (its footprint plus the base's half width).
    assert not box.contains(navigator.path, 0.21).any()


def test_kidnapped_robot_is_detected_and_recovers(house):
    from servicebot.behaviors.navigation import Localize, NavigateTo

    scenario = noisy_scenario(house, seed=11)
    seen = {"kidnapped_at": None}
    target = (1.6, 6.2, math.radians(-30))  # the west end of the dining hall, facing open floor

    def build(context):
        seen["context"] = context
        return sequence(Localize(context), NavigateTo(context, location="kitchen"))

    def on_tick(world, t):
        if seen["kidnapped_at"] is None and t >= 8.0:
            from servicebot.sim.ground_truth import GroundTruth

            GroundTruth(world).set_robot_pose(*target)
            seen["kidnapped_at"] = t

    result = run_tree(scenario, build, time_limit=150, on_tick=on_tick)
    assert seen["kidnapped_at"] is not None
    localizer = seen["context"].services["localizer"]
    assert localizer.localizer.kidnaps >= 1
    kinds = [e["kind"] for e in result.events]
    assert "relocalized" in kinds, kinds
    assert result.status.name == "SUCCESS", result.failure
    distance, heading = pose_error(result.final_pose, house.locations["kitchen"].pose)
    assert distance <= 0.10 and heading <= 5.0
    assert result.errors[-1] < 0.05  # tracking again at the end


def test_global_localization_then_go_home(house):
    from servicebot.behaviors.navigation import GoHome, Localize

    seen = {}

    def build(context):
        seen["context"] = context
        return sequence(Localize(context, mode="global"), GoHome(context))

    result = run_tree(noisy_scenario(house, seed=23, start="entrance"), build, time_limit=120)
    assert result.status.name == "SUCCESS", result.failure
    localized = next(e for e in result.events if e["kind"] == "localized")
    assert localized["updates"] >= 10  # a uniform start takes more than the tracking start's few updates
    assert "relocalized" not in [e["kind"] for e in result.events]  # the first global fix was the right one
    distance, heading = pose_error(result.final_pose, house.home_pose)
    assert distance <= 0.10 and heading <= 5.0 and result.collisions == []
