"""A light mission loop for manipulation tests and the grasp benchmark: world, interface, tree, scorer.

MissionRunner also records and speaks; these runs only need the tree ticked at 20 Hz over the physics and
ground truth to judge them. The detection a perception behaviour would write is injected from ground truth
(``inject_detection``), which is the *test's* knowledge, never the grasp's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import py_trees
from py_trees.common import Access, Status

from servicebot.behaviors.context import MissionContext
from servicebot.sim.ground_truth import GroundTruth
from servicebot.sim.interface import RobotInterface
from servicebot.sim.scoring import Scorer
from servicebot.sim.world import SimWorld


@dataclass
class Mission:
    world: SimWorld
    robot: RobotInterface
    context: MissionContext
    truth: GroundTruth
    scorer: Scorer

    def close(self) -> None:
        self.world.close()


def start_at(house, location: str, seed: int = 0) -> Mission:
    """A world whose robot starts at a house location (e.g. the desk, facing it)."""
    house = replace(house, start=house.location(location).pose)
    py_trees.blackboard.Blackboard.clear()
    world = SimWorld(house, seed=seed)
    robot = RobotInterface(world)
    context = MissionContext(house, clock=lambda: world.time, robot=robot)
    return Mission(world, robot, context, GroundTruth(world), Scorer(world, house))


def inject_detection(mission: Mission, name: str) -> dict:
    """Write detections/<name> as find_object would, from ground truth (tests only)."""
    pos, _ = mission.truth.object_pose(name)
    x, y, yaw = mission.truth.robot_pose()
    c, s = math.cos(yaw), math.sin(yaw)
    d = pos[:2] - np.array([x, y])
    kind = mission.context.house.catalog[name]
    record = {"base": [float(c * d[0] + s * d[1]), float(-s * d[0] + c * d[1]), float(pos[2])],
              "odom_pose": np.asarray(mission.robot.odometry.pose, dtype=float).tolist(),
              "height": kind.height, "radius": kind.radius, "standing": True}
    client = py_trees.blackboard.Client(name="test_detection")
    client.register_key(key=f"detections/{name}", access=Access.WRITE)
    client.set(f"detections/{name}", record)
    return record


def run(mission: Mission, root: py_trees.behaviour.Behaviour, time_limit: float = 60.0,
        tick: float = 0.05) -> Status:
    """Tick ``root`` every ``tick`` s of sim time until it ends or ``time_limit`` passes."""
    root.setup_with_descendants()
    status = Status.RUNNING
    end = mission.world.time + time_limit
    while mission.world.time < end:
        root.tick_once()
        mission.scorer.observe()
        status = root.status
        if status in (Status.SUCCESS, Status.FAILURE):
            break
        mission.world.step(seconds=tick)
    return status
