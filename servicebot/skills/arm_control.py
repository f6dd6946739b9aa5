"""A 240 Hz arm controller: follow a joint trajectory with PID, gravity feed-forward and the arm's inertia.

Every control period the caller (the simulator's physics step, or a real robot's driver loop) hands over
the arm's measured joint positions and velocities and two terms of the arm's own dynamic model:

- G(q), the gravity torques that hold the arm still (inverse dynamics at zero velocity and acceleration);
- M(q), the arm's joint-space mass matrix (7 x 7), or only its diagonal M_ii(q).

With the full matrix the control law is the textbook computed-torque PID:

    a   = qdd_d + Kp e + Ki sum(e) dt + Kd (qd_d - qd)        (per joint, e = q_d - q: a JointPID)
    tau = G(q) + M(q) a + B qd

B qd cancels the joints' viscous damping (the URDF's ``damping``). PyBullet applies that damping
explicitly, from the last step's velocity; on the light wrist links (apparent inertia ~2e-4 kg m^2 against
B = 0.05 N m s) B dt / I is near the explicit-Euler limit of 2, and in the coupled roll mode of la_5 / la_7
beyond it: without the cancellation the wrist jittered in bursts of 0.2 rad during slow Cartesian approaches.
A saturated motor keeps its joint's integral (anti-windup at the torque limit).

The PID acts in acceleration units, so the same gains (Kp = w^2, Kd = 2 w, Ki = w^3 / 10: both poles at -w,
critically damped) suit a heavy shoulder and a light wrist alike, and M(q) turns the wanted accelerations
into torques with the coupling between the joints. Why not a torque PID per joint: the arm's roll joints
(la_3, la_5, la_7) are nearly parallel when the elbow is straight, so a torque on one accelerates the others;
their apparent inertias are far below the diagonal M_ii, and independent per-joint gains tuned on M_ii make
the sampled loop at 240 Hz oscillate (we saw it in PyBullet: the wrist roll flipping sign every step).
Multiplying by M(q) decouples the joints, and w = 20 rad/s keeps w dt = 0.08, far inside the sampled-loop
limits. The integral (with JointPID's anti-windup) removes what the model lacks: a held object's weight,
contact forces, joint friction.

With only the diagonal, ``ArmController`` falls back to JointPID in torque units with the gains of
assets/robot/pid_gains.yaml and M_ii as the stability caps (servicebot.skills.pid), plus M_ii qdd_d.

The controller holds the last set-point when a trajectory ends, and keeps a TrackingError.

Trajectories are anything with ``duration`` and ``sample(t) -> (q, qd, qdd)``: a JointTrajectory or
MultiSegmentTrajectory from servicebot.skills.trajectory, or a ``WaypointPath`` below, which times a
dense list of joint vectors (a Cartesian straight line solved by IK) with one smooth speed profile.

Nothing here touches a simulator: the arm's state and model come in as numpy arrays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Protocol, Sequence

import numpy as np
import yaml

from servicebot.skills.pid import JointPID, PIDGains, TrackingError

DEFAULT_ARM_GAINS = Path(__file__).resolve().parents[2] / "assets" / "robot" / "arm_control.yaml"


class Trajectory(Protocol):
    duration: float

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


@dataclass
class WaypointPath:
    """Joint vectors ``waypoints`` visited in order, timed by one quintic profile over the path's length.

    The path parameter is the cumulative joint-space distance along the piecewise-linear path; it runs
    from 0 to the total length L with s(t) = L (10 u^3 - 15 u^4 + 6 u^5), u = t / duration, so the arm
    starts and stops at rest. For a Cartesian line solved every centimetre, equal joint distances are
    close to equal Cartesian distances, so the gripper moves at a near-constant speed in the middle.
    """

    waypoints: np.ndarray          # (k, n)
    duration: float
    _cumulative: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.waypoints = np.atleast_2d(np.asarray(self.waypoints, dtype=float))
        steps = np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)
        self._cumulative = np.concatenate([[0.0], np.cumsum(steps)])

    @classmethod
    def at_speed(cls, waypoints: Sequence[Sequence[float]], max_joint_speed: float,
                 min_duration: float = 0.2) -> "WaypointPath":
        """The shortest timing whose peak joint-space speed (15/8 L / T) stays below ``max_joint_speed``."""
        path = cls(np.asarray(waypoints, dtype=float), 1.0)
        length = float(path._cumulative[-1])
        path.duration = max(min_duration, 15.0 / 8.0 * length / max_joint_speed)
        return path

    @property
    def length(self) -> float:
        return float(self._cumulative[-1])

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = self.waypoints.shape[1]
        if self.length <= 1e-12 or t >= self.duration:
            return self.waypoints[-1].copy(), np.zeros(n), np.zeros(n)
        u = max(t, 0.0) / self.duration
        s = self.length * u ** 3 * (10 - 15 * u + 6 * u * u)
        ds = self.length * 30 * u * u * (1 - u) ** 2 / self.duration
        dds = self.length * 60 * u * (1 - u) * (1 - 2 * u) / self.duration ** 2
        k = int(np.clip(np.searchsorted(self._cumulative, s, side="right") - 1, 0, len(self._cumulative) - 2))
        seg = self.waypoints[k + 1] - self.waypoints[k]
        seg_len = self._cumulative[k + 1] - self._cumulative[k]
        direction = seg / seg_len if seg_len > 1e-12 else np.zeros(n)
        q = self.waypoints[k] + direction * (s - self._cumulative[k])
        # Velocity along the current segment; the acceleration ignores the kinks between segments (small
        # for a dense, smooth path) and keeps only the along-path term.
        return q, direction * ds, direction * dds


@dataclass(frozen=True)
class ComputedTorqueGains:
    """Acceleration-domain PID of the computed-torque law: poles at -bandwidth (rad/s)."""

    bandwidth: float = 20.0
    integral_ratio: float = 10.0        # Ki = Kp w / ratio
    integral_limit: float = 2000.0      # rad/s^2: bound on the integral (light wrist joints need large ones)
    max_acceleration: float = 5000.0    # rad/s^2: bound on the commanded acceleration per joint

    def pid_gains(self) -> PIDGains:
        w = self.bandwidth
        return PIDGains(kp=w * w, ki=w ** 3 / self.integral_ratio, kd=2 * w, i_limit=self.integral_limit)

    @classmethod
    def from_yaml(cls, path: str | Path = DEFAULT_ARM_GAINS) -> "ComputedTorqueGains":
        """The gains file ``{bandwidth, integral_ratio, integral_limit, max_acceleration}``."""
        data = yaml.safe_load(Path(path).read_text()) or {}
        try:
            return cls(**{k: float(v) for k, v in data.items() if k in cls.__dataclass_fields__})
        except (TypeError, ValueError) as error:
            raise ValueError(f"{path}: expected numbers bandwidth, integral_ratio, integral_limit, "
                             f"max_acceleration ({error})") from None


class ArmController:
    """Trajectory following for one arm; call ``update`` once per control period ``dt``.

    ``update(now, q, qd, gravity, inertia)`` takes ``inertia`` as the full mass matrix M(q) (n x n:
    computed-torque PID) or its diagonal M_ii(q) (n: per-joint torque PID with the gains of ``gains``).
    """

    def __init__(self, joint_names: Sequence[str], effort_limits: Sequence[float], dt: float,
                 gains: Mapping[str, PIDGains] | None = None, computed: ComputedTorqueGains | None = None,
                 damping: Sequence[float] | None = None):
        self.joint_names = list(joint_names)
        self.damping = np.zeros(len(self.joint_names)) if damping is None else np.asarray(damping, dtype=float)
        self.dt = float(dt)
        n = len(self.joint_names)
        self.effort = np.asarray(effort_limits, dtype=float)
        self.computed = computed or ComputedTorqueGains()
        acceleration_gains = {name: self.computed.pid_gains() for name in self.joint_names}
        self.acceleration_pid = JointPID(self.joint_names, acceleration_gains, [self.computed.max_acceleration] * n,
                                         dt)
        self.torque_pid = JointPID(self.joint_names, gains, self.effort, dt) if gains is not None else None
        self.trajectory: Trajectory | None = None
        self.started = 0.0
        self.hold_q: np.ndarray | None = None
        self.tracking = TrackingError(self.joint_names)
        self.last_reference = np.zeros(n)
        self.last_torque = np.zeros(n)

    # --- commands -----------------------------------------------------------------------------------
    def follow(self, trajectory: Trajectory, now: float) -> None:
        """Start following ``trajectory`` at time ``now`` (its t = 0)."""
        self.trajectory = trajectory
        self.started = float(now)
        self.hold_q = None
        self.tracking = TrackingError(self.joint_names)

    def hold(self, q: Sequence[float]) -> None:
        """Stay at ``q`` (no trajectory)."""
        self.trajectory = None
        self.hold_q = np.asarray(q, dtype=float).copy()

    def done(self, now: float) -> bool:
        """Whether the reference has reached its end (the arm itself may still be settling)."""
        return self.trajectory is None or now - self.started >= self.trajectory.duration

    def reference(self, now: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = len(self.joint_names)
        if self.trajectory is not None:
            return self.trajectory.sample(now - self.started)
        if self.hold_q is None:
            raise RuntimeError("ArmController has no set-point: call hold(q) or follow(trajectory) first")
        return self.hold_q, np.zeros(n), np.zeros(n)

    @property
    def goal(self) -> np.ndarray:
        """The final set-point (end of the trajectory, or the held pose)."""
        if self.trajectory is not None:
            return self.trajectory.sample(self.trajectory.duration)[0]
        return self.hold_q if self.hold_q is not None else self.last_reference

    # --- the loop -----------------------------------------------------------------------------------
    def update(self, now: float, q: Sequence[float], qd: Sequence[float], gravity: Sequence[float],
               inertia: Sequence[float] | np.ndarray) -> np.ndarray:
        """Torques for this period from the measured state and the model terms G(q), M(q) (or M_ii(q))."""
        q_d, qd_d, qdd_d = self.reference(now)
        gravity = np.asarray(gravity, dtype=float)
        inertia = np.asarray(inertia, dtype=float)
        if inertia.ndim == 2:
            integral = self.acceleration_pid.integral.copy()
            wanted = self.acceleration_pid.update(q_d, q, qd, qd_d, qdd_d)
            raw = gravity + inertia @ wanted + self.damping * np.asarray(qd, dtype=float)
            tau = np.clip(raw, -self.effort, self.effort)
            # Anti-windup at the motors: a joint whose torque is saturated keeps its old integral.
            saturated = raw != tau
            self.acceleration_pid.integral = np.where(saturated, integral, self.acceleration_pid.integral)
        else:
            if self.torque_pid is None:
                raise ValueError("a diagonal inertia needs per-joint torque gains: pass gains=load_gains()")
            tau = self.torque_pid.update(q_d, q, qd, qd_d, gravity + inertia * qdd_d, inertia)
        self.tracking.add(q_d, q)
        self.last_reference = np.asarray(q_d, dtype=float)
        self.last_torque = tau
        return tau

    def error(self, q: Sequence[float]) -> float:
        """Largest |goal - q| over the joints (rad): how far the arm is from where it is going."""
        return float(np.max(np.abs(self.goal - np.asarray(q, dtype=float))))


def joint_distance(a: Sequence[float], b: Sequence[float]) -> float:
    """Largest joint difference (rad), wrapped to (-pi, pi]."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return float(np.max(np.abs((d + math.pi) % (2 * math.pi) - math.pi)))
