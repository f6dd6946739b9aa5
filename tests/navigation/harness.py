"""A mission loop for navigation tests: the runner's 20 Hz tick, with the test holding the world.

Tests need what the mission runner keeps to itself: the world (to kidnap the robot through the ground
truth) and the true pose every tick (to measure the localization error). This loop ticks a behaviour
tree exactly like :class:`servicebot.behaviors.runner.MissionRunner` (step the world by one tick period,
tick the tree) and calls ``on_tick(world, time)`` between ticks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import py_trees
from py_trees.common import Status

from servicebot.behaviors.context import MissionContext
from servicebot.scenario import Scenario


@dataclass
class LoopResult:
    status: Status
    sim_time: float
    final_pose: np.ndarray
    collisions: list
    errors: list = field(default_factory=list)  # localization error (m) per tick once localized
    events: list = field(default_factory=list)
    failure: str | None = None


def run_tree(scenario: Scenario, build, time_limit: float = 120.0, on_tick=None) -> LoopResult:
    """``build(context) -> root``; ticks until the root finishes or ``time_limit`` sim seconds."""
    import servicebot.behaviors.navigation  # noqa: F401 - registers the behaviours
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.interface import RobotInterface
    from servicebot.sim.world import SimWorld

    world = SimWorld(scenario.house, seed=scenario.seed, noise=scenario.noise, start=scenario.true_start,
                     odometry_origin=scenario.house.start)
    try:
        truth = GroundTruth(world)
        context = MissionContext(scenario.house, clock=lambda: world.time, robot=RobotInterface(world))
        root = build(context)
        tree = py_trees.trees.BehaviourTree(root)
        tree.setup(timeout=15)
        errors = []
        while world.time < time_limit:
            tree.tick()
            localizer = context.services.get("localizer")
            if localizer is not None and localizer.estimate is not None and localizer.converged:
                est, pose = localizer.estimate, truth.robot_pose()
                errors.append(math.hypot(est[0] - pose[0], est[1] - pose[1]))
            if root.status in (Status.SUCCESS, Status.FAILURE):
                break
            world.step(seconds=0.05)
            if on_tick is not None:
                on_tick(world, world.time)
        if root.status == Status.RUNNING:
            root.stop(Status.INVALID)
        collisions = [c for c in world.collision_log if c.other == "wall" or c.other.startswith("furniture:")]
        return LoopResult(root.status, world.time, truth.robot_pose(), collisions, errors,
                          [e.as_dict() for e in context.events], context.last_failure)
    finally:
        world.close()


def sequence(*children) -> py_trees.composites.Sequence:
    return py_trees.composites.Sequence("mission", memory=True, children=list(children))


def pose_error(pose, goal) -> tuple[float, float]:
    """(position error m, heading error deg)."""
    d = math.hypot(pose[0] - goal[0], pose[1] - goal[1])
    h = abs(math.degrees(math.atan2(math.sin(pose[2] - goal[2]), math.cos(pose[2] - goal[2]))))
    return d, h
