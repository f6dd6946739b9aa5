"""The recognizer trained on sim renders: committed weights, clutter rejected, training views reproducible."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from servicebot.perception import (CLUTTER, NONE_LABEL, RECOGNIZER_INFO, detect, load_recognizer, pose_matrix,
                                   sample_views, target_names)
from servicebot.scenario import load_scenario

pytestmark = pytest.mark.sim

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios" / "perception"


def test_committed_weights_load_with_their_record(house):
    recognizer = load_recognizer()
    assert recognizer is not None
    info = json.loads(RECOGNIZER_INFO.read_text())
    assert list(recognizer.classes) == info["classes"]
    assert NONE_LABEL in recognizer.classes and not set(CLUTTER) & set(recognizer.classes)
    assert info["command"].startswith("servicebot train-recognizer") and info["test_accuracy"] >= 0.98
    assert target_names(house.catalog, recognizer) == ["apple", "drink", "pringles"]


def test_clutter_on_the_desk_is_rejected_only_with_the_recognizer():
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.world import SimWorld

    scenario = load_scenario(SCENARIOS / "desk_clutter.yaml")
    house = scenario.house
    with SimWorld(house, seed=scenario.seed, start=house.locations["desk"].pose) as world:
        world.robot.set_head(0.0, -0.75)
        world.step(seconds=1.0)
        image = world.capture()
        pose = world.robot.base_pose()
        with_net = detect(image, house.catalog, load_recognizer(), map_pose=pose)
        colour_only = detect(image, house.catalog, None, map_pose=pose)
        truth = GroundTruth(world)
        assert sorted(d.label for d in with_net) == ["drink", "pringles"]
        for d in with_net:
            assert np.linalg.norm(d.position_map - truth.object_pose(d.label)[0]) < 0.02
        # Colour and size alone take some clutter for an object (the orange ball, the yellow box...).
        wrong = [d for d in colour_only if np.linalg.norm(d.position_map - truth.object_pose(d.label)[0]) > 0.03]
        assert wrong


def test_training_views_are_reproducible_and_label_clutter_none(house):
    a_x, a_y = sample_views(house, seed=11, views=3)
    b_x, b_y = sample_views(house, seed=11, views=3)
    assert a_y == b_y and np.array_equal(a_x, b_x)
    assert NONE_LABEL in a_y and set(a_y) <= {"apple", "drink", "pringles", NONE_LABEL}


def test_pose_matrix_places_base_points_in_the_map():
    T = pose_matrix(1.0, 2.0, np.pi / 2)
    assert np.allclose(T @ [1.0, 0.0, 0.5, 1.0], [1.0, 3.0, 0.5, 1.0])
