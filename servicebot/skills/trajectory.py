"""Joint-space trajectories with velocity and acceleration limits, and Cartesian straight-line motions.

Joint space. Moving from q0 to q1 along the straight line q(t) = q0 + s(t) (q1 - q0) keeps all joints
synchronized: they start and stop together. The path parameter s goes from 0 to 1 with one of two profiles:

- trapezoidal: accelerate at a, cruise at v, decelerate at a. For joint i the line asks |dq_i| v_s <= v_i
  and |dq_i| a_s <= a_i, so the path limits are v_s = min v_i / |dq_i| and a_s = min a_i / |dq_i|. If the
  cruise speed is never reached (1 < v_s^2 / a_s) the profile is a triangle with peak sqrt(a_s).
- quintic: s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero velocity and acceleration at both ends), whose peak
  speed is 15/8 / T and peak acceleration 10 / sqrt(3) / T^2; T is the shortest time meeting both limits.

Cartesian. An approach (or retreat) moves the gripper along a straight line, e.g. its own axis towards the
object: poses are interpolated along the line and each one is solved by IK seeded with the previous answer,
so consecutive joint vectors stay close. A waypoint that IK cannot reach, or a jump between consecutive
solutions larger than ``max_joint_jump``, stops the path with a reason.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

QUINTIC_PEAK_VELOCITY = 15.0 / 8.0            # max of ds/dtau
QUINTIC_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)  # max of |d2s/dtau2|


@dataclass
class JointTrajectory:
    """A synchronized point-to-point motion; ``sample(t)`` gives (q, qd, qdd) at any time t."""

    start: np.ndarray
    goal: np.ndarray
    duration: float
    profile: str                 # "trapezoidal" or "quintic"
    path_velocity: float = 0.0   # trapezoidal: cruise ds/dt
    path_acceleration: float = 0.0
    accel_time: float = 0.0      # trapezoidal: length of the acceleration phase

    def _s(self, t: float) -> tuple[float, float, float]:
        """Path parameter s, ds/dt, d2s/dt2 at time t (clamped to [0, duration])."""
        if self.duration <= 0.0 or t >= self.duration:
            return 1.0, 0.0, 0.0
        t = max(t, 0.0)
        if self.profile == "quintic":
            tau = t / self.duration
            s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
            ds = 30 * tau ** 2 * (1 - tau) ** 2 / self.duration
            dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / self.duration ** 2
            return s, ds, dds
        a, v, ta, total = self.path_acceleration, self.path_velocity, self.accel_time, self.duration
        if t < ta:
            return 0.5 * a * t * t, a * t, a
        if t <= total - ta:
            return 0.5 * a * ta * ta + v * (t - ta), v, 0.0
        remaining = total - t
        return 1.0 - 0.5 * a * remaining * remaining, a * remaining, -a

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, ds, dds = self._s(t)
        delta = self.goal - self.start
        return self.start + s * delta, ds * delta, dds * delta

    def sample_many(self, times: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T, n) positions, velocities, accelerations."""
        out = [self.sample(t) for t in times]
        return tuple(np.array([o[k] for o in out]) for k in range(3))  # type: ignore[return-value]


def plan_joint_trajectory(start: Sequence[float], goal: Sequence[float], max_velocity: Sequence[float] | float,
                          max_acceleration: Sequence[float] | float, profile: str = "trapezoidal",
                          min_duration: float = 0.0) -> JointTrajectory:
    """The fastest synchronized straight-line motion start -> goal within per-joint limits."""
    q0 = np.asarray(start, dtype=float)
    q1 = np.asarray(goal, dtype=float)
    delta = np.abs(q1 - q0)
    v = np.broadcast_to(np.asarray(max_velocity, dtype=float), q0.shape)
    a = np.broadcast_to(np.asarray(max_acceleration, dtype=float), q0.shape)
    if np.any(v <= 0) or np.any(a <= 0):
        raise ValueError("velocity and acceleration limits must be positive")
    if profile not in ("trapezoidal", "quintic"):
        raise ValueError(f"unknown profile '{profile}'; use 'trapezoidal' or 'quintic'")
    moving = delta > 1e-12
    if not moving.any():
        return JointTrajectory(q0, q1, max(min_duration, 0.0), profile)
    v_s = float(np.min(v[moving] / delta[moving]))
    a_s = float(np.min(a[moving] / delta[moving]))
    if profile == "quintic":
        duration = max(QUINTIC_PEAK_VELOCITY / v_s, math.sqrt(QUINTIC_PEAK_ACCELERATION / a_s), min_duration)
        return JointTrajectory(q0, q1, duration, profile)
    if v_s * v_s / a_s >= 1.0:          # triangle: the cruise speed is never reached
        peak = math.sqrt(a_s)
        ta = peak / a_s
        duration = 2 * ta
        v_s = peak
    else:
        ta = v_s / a_s
        duration = ta + 1.0 / v_s       # 2 * (ta/2 of accel + decel) + cruise = 1 / v + v / a
    if duration < min_duration:
        # Slow down to the requested duration with the same acceleration: v solves v (T - v / a) = 1.
        disc = (a_s * min_duration) ** 2 - 4 * a_s
        v_s = (a_s * min_duration - math.sqrt(max(disc, 0.0))) / 2
        ta = v_s / a_s
        duration = min_duration
    return JointTrajectory(q0, q1, duration, profile, v_s, a_s, ta)


@dataclass
class MultiSegmentTrajectory:
    """Several point-to-point segments one after the other (stopping at every waypoint)."""

    segments: list[JointTrajectory] = field(default_factory=list)

    @property
    def duration(self) -> float:
        return float(sum(s.duration for s in self.segments))

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        for segment in self.segments:
            if t <= segment.duration:
                return segment.sample(t)
            t -= segment.duration
        return self.segments[-1].sample(self.segments[-1].duration)


def plan_through(waypoints: Sequence[Sequence[float]], max_velocity, max_acceleration,
                 profile: str = "trapezoidal") -> MultiSegmentTrajectory:
    """Rest-to-rest segments through a list of joint vectors."""
    if len(waypoints) < 2:
        raise ValueError("need at least two waypoints")
    return MultiSegmentTrajectory([plan_joint_trajectory(a, b, max_velocity, max_acceleration, profile)
                                   for a, b in zip(waypoints[:-1], waypoints[1:])])


# ---------------------------------------------------------------------------------------- Cartesian lines
@dataclass
class CartesianPath:
    """Poses along a straight line and their IK solutions (``joint_path[i]`` reaches ``poses[i]``)."""

    success: bool
    poses: list[np.ndarray]
    joint_path: list[np.ndarray]
    reason: str = ""


def straight_line_poses(start: np.ndarray, end_position: Sequence[float], step: float = 0.01) -> list[np.ndarray]:
    """Poses from ``start`` (4x4) to ``end_position`` keeping start's orientation, spaced <= step metres."""
    start = np.asarray(start, dtype=float)
    end_position = np.asarray(end_position, dtype=float)
    length = float(np.linalg.norm(end_position - start[:3, 3]))
    count = max(1, int(math.ceil(length / step - 1e-9)))
    poses = []
    for k in range(count + 1):
        pose = start.copy()
        pose[:3, 3] = start[:3, 3] + (end_position - start[:3, 3]) * (k / count)
        poses.append(pose)
    return poses


def cartesian_line(solver, start: np.ndarray, end_position: Sequence[float], seed: Sequence[float],
                   step: float = 0.01, max_joint_jump: float = 0.3) -> CartesianPath:
    """IK along a straight line from pose ``start`` to ``end_position`` (orientation kept).

    ``solver`` is a NewtonRaphsonIK; ``seed`` the joint vector the motion starts from.
    """
    poses = straight_line_poses(start, end_position, step)
    previous = np.asarray(seed, dtype=float)
    path: list[np.ndarray] = []
    for k, pose in enumerate(poses):
        result = solver.solve(pose, seed=previous)
        if not result.success:
            return CartesianPath(False, poses[:k], path, f"waypoint {k} of {len(poses) - 1} "
                                 f"at {np.round(pose[:3, 3], 3).tolist()}: {result.reason}")
        jump = float(np.max(np.abs(result.q - previous)))
        if k > 0 and jump > max_joint_jump:
            return CartesianPath(False, poses[:k], path, f"waypoint {k}: IK jumped {jump:.2f} rad between "
                                 f"consecutive poses (limit {max_joint_jump}); the line crosses a singularity "
                                 "or a joint limit")
        path.append(result.q)
        previous = result.q
    return CartesianPath(True, poses, path)


def gripper_axis(pose: np.ndarray, approach_axis: Sequence[float] = (0.0, 0.0, -1.0)) -> np.ndarray:
    """The gripper's approach direction (unit) of a grip-centre pose, in the pose's parent frame."""
    axis = np.asarray(pose, dtype=float)[:3, :3] @ np.asarray(approach_axis, dtype=float)
    return axis / np.linalg.norm(axis)


def approach(solver, grasp_pose: np.ndarray, distance: float, seed: Sequence[float], step: float = 0.01,
             max_joint_jump: float = 0.3) -> CartesianPath:
    """Straight line to ``grasp_pose`` from ``distance`` back along the gripper axis (pre-grasp -> grasp).

    The first waypoint (the pre-grasp pose) is solved from ``seed``; its solution seeds the rest.
    """
    grasp_pose = np.asarray(grasp_pose, dtype=float)
    pre = grasp_pose.copy()
    pre[:3, 3] = grasp_pose[:3, 3] - distance * gripper_axis(grasp_pose, solver.approach_axis)
    return cartesian_line(solver, pre, grasp_pose[:3, 3], seed, step, max_joint_jump)


def retreat(solver, pose: np.ndarray, distance: float, seed: Sequence[float], step: float = 0.01,
            direction: Sequence[float] | None = None, max_joint_jump: float = 0.3) -> CartesianPath:
    """Straight line from ``pose`` back along the gripper axis (or along ``direction``, e.g. up to lift)."""
    pose = np.asarray(pose, dtype=float)
    if direction is None:
        move = -gripper_axis(pose, solver.approach_axis)
    else:
        move = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    return cartesian_line(solver, pose, pose[:3, 3] + distance * move, seed, step, max_joint_jump)
