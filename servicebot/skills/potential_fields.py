"""Obstacle avoidance with potential fields on the laser scan, with a local-minimum detector.

The robot at q descends a potential: the goal attracts, every close laser return repels. As in the
course the forces are the potential's gradient, so the next point is ``q - eps * F``:

* attraction ``F_att = zeta (q - q_g) / |q - q_g|`` (unit length: the pull does not grow with distance);
* for every beam with range d < d0 the gradient ``eta sqrt(1/d - 1/d0)`` along the beam, i.e. pointing
  from the robot to the obstacle, so descending it moves away;
* ``F = F_att + mean(F_rep)`` over the beams that see an obstacle closer than d0.

Potential fields stop where the forces cancel (in front of a wall between robot and goal, in a U-shaped
trap). :class:`PotentialFieldNavigator` watches the progress: if the robot has not come
``stuck_distance`` closer to the goal within the last ``stuck_steps`` steps, it reports ``stuck`` so the
caller can re-plan with the obstacle marked on the map.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from servicebot.skills.pose import Pose2D


@dataclass
class PotentialFieldConfig:
    zeta: float = 1.5
    eta: float = 5.0
    d0: float = 1.0
    eps: float = 0.5
    sensor_offset: float = 0.17
    goal_tolerance: float = 0.1
    stuck_steps: int = 30
    stuck_distance: float = 0.1


def obstacle_points(pose, ranges: np.ndarray, angles: np.ndarray, sensor_offset: float = 0.17,
                    max_range: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """Laser returns as world points (K, 2) and their distances from the base centre (K,)."""
    pose = Pose2D.of(pose)
    ranges, angles = np.asarray(ranges, dtype=float), np.asarray(angles, dtype=float)
    valid = np.isfinite(ranges) & (ranges < max_range)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    sx, sy = pose.x + sensor_offset * c, pose.y + sensor_offset * s
    world = np.column_stack([sx + ranges[valid] * np.cos(pose.theta + angles[valid]),
                             sy + ranges[valid] * np.sin(pose.theta + angles[valid])])
    return world, np.hypot(world[:, 0] - pose.x, world[:, 1] - pose.y)


def forces(pose, goal, ranges: np.ndarray, angles: np.ndarray,
           config: PotentialFieldConfig | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(F_att, mean F_rep) as 2-vectors in the world frame."""
    cfg = config or PotentialFieldConfig()
    pose = Pose2D.of(pose)
    q = np.array([pose.x, pose.y])
    to_goal = q - np.asarray(goal, dtype=float)[:2]
    norm = np.linalg.norm(to_goal)
    attractive = cfg.zeta * to_goal / norm if norm > 1e-9 else np.zeros(2)
    points, distance = obstacle_points(pose, ranges, angles, cfg.sensor_offset)
    close = (distance < cfg.d0) & (distance > 1e-6)
    if not close.any():
        return attractive, np.zeros(2)
    d = distance[close]
    towards_obstacle = (points[close] - q) / d[:, None]
    magnitude = cfg.eta * np.sqrt(1.0 / d - 1.0 / cfg.d0)
    return attractive, (magnitude[:, None] * towards_obstacle).mean(axis=0)


def next_point(pose, goal, ranges, angles, config: PotentialFieldConfig | None = None) -> np.ndarray:
    """One gradient step: q - eps (F_att + mean F_rep)."""
    cfg = config or PotentialFieldConfig()
    attractive, repulsive = forces(pose, goal, ranges, angles, cfg)
    pose = Pose2D.of(pose)
    return np.array([pose.x, pose.y]) - cfg.eps * (attractive + repulsive)


@dataclass
class FieldStep:
    target: np.ndarray  # the next point to drive to (feed it to the position control law)
    force: np.ndarray
    stuck: bool
    arrived: bool


class PotentialFieldNavigator:
    """Potential-field steps towards one goal, with the local-minimum (stuck) detector."""

    def __init__(self, goal, config: PotentialFieldConfig | None = None):
        self.goal = np.asarray(goal, dtype=float)[:2]
        self.config = config or PotentialFieldConfig()
        self._progress: deque[float] = deque(maxlen=self.config.stuck_steps)

    def step(self, pose, ranges: np.ndarray, angles: np.ndarray) -> FieldStep:
        cfg = self.config
        pose = Pose2D.of(pose)
        distance = math.hypot(self.goal[0] - pose.x, self.goal[1] - pose.y)
        attractive, repulsive = forces(pose, self.goal, ranges, angles, cfg)
        force = attractive + repulsive
        target = np.array([pose.x, pose.y]) - cfg.eps * force
        arrived = distance < cfg.goal_tolerance
        self._progress.append(distance)
        stuck = (not arrived and len(self._progress) == cfg.stuck_steps
                 and self._progress[0] - min(self._progress) < cfg.stuck_distance)
        return FieldStep(target, force, bool(stuck), arrived)

    def reset(self) -> None:
        self._progress.clear()
