"""Position control of the differential base along waypoints (the course's control law).

For a target point (xg, yg) and the estimated pose (x, y, theta) the heading error is
``e = wrap(atan2(yg - y, xg - x) - theta)`` and

    v = v_max exp(-e^2 / alpha)                 (slow down when not facing the target)
    w = w_max (2 / (1 + exp(-e / beta)) - 1)    (a sigmoid: turn towards the target, saturating at w_max)

:class:`PositionController` wraps the law in a velocity-profile state machine over the waypoints:

* ACCELERATE - the speed limit grows by ``acceleration * dt`` until ``v_max``;
* CRUISE - full speed; a waypoint counts as reached within ``waypoint_radius`` and the next one is taken;
* DECELERATE - within ``decel_radius`` (r_d) of the last waypoint the limit falls linearly with distance;
* TURN - within ``epsilon`` of the goal the base stops and turns in place to the goal heading;
* DONE - heading within ``heading_tolerance``: (0, 0) and ``done`` is True.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from servicebot.skills.pose import Pose2D, wrap_angle

ACCELERATE, CRUISE, DECELERATE, TURN, DONE = "accelerate", "cruise", "decelerate", "turn", "done"


def control_law(pose, target, v_max: float = 0.5, w_max: float = 0.8, alpha: float = 0.6,
                beta: float = 0.3) -> tuple[float, float]:
    """(v, w) towards ``target`` (x, y) from ``pose`` (x, y, theta)."""
    pose = Pose2D.of(pose)
    error = wrap_angle(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.theta)
    return turn_law(error, v_max, w_max, alpha, beta)


def turn_law(error: float, v_max: float, w_max: float, alpha: float, beta: float) -> tuple[float, float]:
    v = v_max * math.exp(-error * error / alpha)
    w = w_max * (2.0 / (1.0 + math.exp(-error / beta)) - 1.0)
    return v, w


@dataclass
class ControllerConfig:
    v_max: float = 0.5
    w_max: float = 0.8
    alpha: float = 0.6
    beta: float = 0.3
    acceleration: float = 0.5  # m/s^2 (dv per second while accelerating)
    v_min: float = 0.05  # floor of the decelerating speed so the goal is still reached
    waypoint_radius: float = 0.3
    decel_radius: float = 0.6  # r_d
    epsilon: float = 0.05  # stop distance from the goal
    heading_tolerance: float = math.radians(2.0)


class PositionController:
    """``step(pose_estimate, dt) -> (v, w)`` until ``done``; ``state`` names the profile phase."""

    def __init__(self, waypoints: np.ndarray, goal_heading: float | None = None,
                 config: ControllerConfig | None = None):
        self.waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))[:, :2]
        if len(self.waypoints) == 0:
            raise ValueError("the controller needs at least one waypoint")
        self.goal_heading = goal_heading
        self.config = config or ControllerConfig()
        self.index = 0
        self.state = ACCELERATE
        self.speed_limit = 0.0
        self.ramp = 0.0

    @property
    def done(self) -> bool:
        return self.state == DONE

    @property
    def goal(self) -> np.ndarray:
        return self.waypoints[-1]

    def step(self, pose, dt: float) -> tuple[float, float]:
        cfg = self.config
        pose = Pose2D.of(pose)
        if self.state == DONE:
            return 0.0, 0.0
        goal_distance = math.hypot(self.goal[0] - pose.x, self.goal[1] - pose.y)
        if self.state != TURN and goal_distance < cfg.epsilon:
            self.state = TURN
        if self.state == TURN:
            if self.goal_heading is None:
                self.state = DONE
                return 0.0, 0.0
            error = wrap_angle(self.goal_heading - pose.theta)
            if abs(error) < cfg.heading_tolerance:
                self.state = DONE
                return 0.0, 0.0
            return 0.0, turn_law(error, cfg.v_max, cfg.w_max, cfg.alpha, cfg.beta)[1]
        # Take the next waypoint once within the radius (never skip the last one).
        while self.index < len(self.waypoints) - 1 and math.hypot(
                self.waypoints[self.index, 0] - pose.x, self.waypoints[self.index, 1] - pose.y) < cfg.waypoint_radius:
            self.index += 1
        # Velocity profile: an acceleration ramp, capped near the goal by a linear deceleration.
        self.ramp = min(self.ramp + cfg.acceleration * dt, cfg.v_max)
        cap = cfg.v_max
        if self.index == len(self.waypoints) - 1 and goal_distance < cfg.decel_radius:
            cap = max(cfg.v_max * goal_distance / cfg.decel_radius, cfg.v_min)
        self.speed_limit = min(self.ramp, cap)
        self.state = DECELERATE if cap < self.ramp else ACCELERATE if self.ramp < cfg.v_max else CRUISE
        v, w = control_law(pose, self.waypoints[self.index], cfg.v_max, cfg.w_max, cfg.alpha, cfg.beta)
        return min(v, self.speed_limit), w
