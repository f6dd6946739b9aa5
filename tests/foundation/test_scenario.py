"""Scenario files change the house for one run, reproducibly."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from servicebot.errors import UserError
from servicebot.house import occupancy_map
from servicebot.scenario import load_scenario


def write(tmp_path, data) -> str:
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


SCENARIO = {
    "seed": 4,
    "robot": {"start": "home", "noise": [0.1, 0.1, 10]},
    "objects": {"drink": {"noise": [0.03, 0.03, 30]}, "apple": {"place": "desk", "position": [7.45, 12.55]}},
    "obstacles": [{"name": "box", "center": [5.0, 5.9], "size": [0.5, 0.5, 0.5]}],
    "sensor_noise": {"lidar_sigma": 0.02},
}


def test_scenario_applies_changes_reproducibly(tmp_path, house):
    path = write(tmp_path, SCENARIO)
    a, b, c = load_scenario(path), load_scenario(path), load_scenario(path, seed=5)
    assert a.seed == 4 and a.noise.lidar_sigma == 0.02
    home = np.array(house.locations["home"].pose)
    # The robot is told it starts at home; where it really stands is home plus the seeded noise.
    assert a.house.start == c.house.start == tuple(home)
    assert a.true_start == b.true_start and a.true_start != c.true_start
    assert 0 < np.max(np.abs(np.array(a.true_start[:2]) - home[:2])) <= 0.1
    drink = a.house.object("drink").position
    assert 0 < np.abs(np.array(drink[:2]) - house.object("drink").position[:2]).max() <= 0.03
    assert a.house.object("apple").place == "desk"


def test_extra_obstacle_is_in_the_world_but_not_on_the_map(tmp_path, house):
    scenario = load_scenario(write(tmp_path, SCENARIO))
    on_map = occupancy_map(scenario.house)
    with_box = occupancy_map(scenario.house, include_movable=True)
    box_cell = on_map.world_to_cell(np.array([5.0, 5.9]))
    assert on_map.data[tuple(box_cell)] == 0 and with_box.data[tuple(box_cell)] == 100
    assert np.array_equal(on_map.data, occupancy_map(house).data)


def test_bad_scenarios_fail_with_file_and_key(tmp_path):
    cases = [
        ({"robt": {}}, "unknown key 'robt'"),
        ({"objects": {"teapot": {}}}, "'teapot' is neither in the house nor in the catalog"),
        ({"robot": {"start": "garage"}}, "no location named 'garage'"),
        ({"obstacles": [{"center": [5.0, 7.0]}]}, "covers the robot's start pose"),
        ({"robot": {"start": [7.0, 12.6, 0]}}, "robot.start"),
        ({"sensor_noise": {"lidar_sigma": -1}}, "lidar_sigma"),
    ]
    for data, fragment in cases:
        path = write(tmp_path, data)
        with pytest.raises(UserError) as info:
            load_scenario(path)
        assert fragment in str(info.value) and str(path) in str(info.value), str(info.value)


@pytest.mark.sim
def test_odometry_starts_at_the_told_pose_not_the_true_one(tmp_path):
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.world import SimWorld

    scenario = load_scenario(write(tmp_path, SCENARIO))
    with SimWorld(scenario.house, seed=scenario.seed, start=scenario.true_start,
                  odometry_origin=scenario.house.start) as world:
        assert np.allclose(world.sensors.odometry.pose, scenario.house.start, atol=1e-3)
        assert np.allclose(GroundTruth(world).robot_pose(), scenario.true_start, atol=1e-3)
