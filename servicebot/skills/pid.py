"""PID torque control per joint with gravity feed-forward, anti-windup and output saturation.

The course's law on the error e = q_d - q of every joint, at a fixed control period dt:

    tau = G(q) + Kp e + Ki sum(e) dt + Kd de/dt

- G(q) is the gravity feed-forward supplied by the caller (the simulator's inverse dynamics at zero
  velocity and acceleration, or servicebot.skills.joint_load.gravity_torques from the URDF's masses).
  With it the PID only has to handle the remaining errors, so its integral stays small.
- de/dt is the course's difference (e_k - e_{k-1}) / dt, or, when the measured joint velocity is given,
  qd_d - qd, which does not kick when the set-point jumps.
- Anti-windup, three mechanisms: the integral term Ki sum(e) dt is clamped to +-i_limit (N m); while the
  output is saturated in the direction the error pushes, the integral is not advanced (conditional
  integration), so it does not wind up while the motor is at its limit; and it only integrates within
  ``integral_zone`` rad of the set point or while the error is not already shrinking fast (integral
  separation), so a move does not charge it. Without feed-forward this makes the integral remove a large
  gravity offset in a few seconds rather than one: the feed-forward is meant to carry the load.
- The output is saturated at the joint's effort limit from the URDF.

``TrackingError`` accumulates RMS and maximum error per joint. ``PendulumJoint`` is a one-joint plant
(inertia, viscous damping, gravity on a point mass) integrated with semi-implicit Euler, the scheme PyBullet
uses, to test the controller without a simulator. ``step_response`` runs a controller on a plant and
measures overshoot, settling time and steady-state error.

Gain design (``design_gains``): for a joint of inertia I, placing both closed-loop poles of the PD at
-omega (critical damping) gives Kp = I omega^2 and Kd = 2 zeta I omega; the integral acts slower, Ki =
Kp omega / 10. The gains file is designed this way for a heavy load of every joint.

Sampled-loop stability. With the torque held over dt (semi-implicit Euler, as PyBullet) the loop is only
stable for Kd dt / I < 2 and Kp dt^2 / I < 4, and the inertia a joint sees changes with the pose of the arm
beyond it (la_3: 0.0012 kg m^2 with the arm hanging, 0.064 with the elbow bent). So ``update`` takes the
inertia each joint sees now (the mass-matrix diagonal M_ii(q)) and caps Kd and Kp below those limits with a
margin: heavy loads get the designed response, light ones stay stable (a light load is fast anyway).
Without it the gains fall back to values stable at the file's ``min_inertia``, and slow.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np
import yaml

# Sampled-loop stability with the torque held over dt (semi-implicit Euler, as PyBullet): the derivative
# alone is stable for Kd dt / I < 2 and the proportional for Kp dt^2 / I < 4; keep a margin of 2 and more.
MAX_KD_RATIO = 1.0
MAX_KP_RATIO = 0.5
DEFAULT_GAINS = Path(__file__).resolve().parents[2] / "assets" / "robot" / "pid_gains.yaml"


@dataclass(frozen=True)
class PIDGains:
    kp: float
    ki: float
    kd: float
    i_limit: float      # N m: bound on |Ki sum(e) dt|
    min_inertia: float = 0.0     # kg m^2, the lightest load of the joint ...
    design_inertia: float = 0.0  # ... and the heavy one the gains were designed for (see JointPID.update)


def load_gains(path: str | Path = DEFAULT_GAINS) -> dict[str, PIDGains]:
    """Per-joint gains from the YAML ``joints: {name: {kp, ki, kd, i_limit[, min_inertia, design_inertia]}}``."""
    path = Path(path)
    data = yaml.safe_load(path.read_text()) or {}
    joints = data.get("joints")
    if not isinstance(joints, dict):
        raise ValueError(f"{path}: expected a 'joints' mapping of joint name -> {{kp, ki, kd, i_limit}}")
    gains = {}
    for name, values in joints.items():
        try:
            gains[name] = PIDGains(float(values["kp"]), float(values["ki"]), float(values["kd"]),
                                   float(values["i_limit"]), float(values.get("min_inertia", 0.0)),
                                   float(values.get("design_inertia", 0.0)))
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"{path}: joints.{name}: expected numbers kp, ki, kd, i_limit ({error})") from None
    return gains


def design_gains(inertia: float, dt: float, bandwidth: float, inertia_min: float | None = None,
                 damping_ratio: float = 1.0, damping: float = 0.0, i_limit: float = 1.0,
                 max_kd_ratio: float = 1.0, integral_ratio: float = 10.0) -> PIDGains:
    """Gains placing the PD poles at -bandwidth for ``inertia``, kept stable down to ``inertia_min``.

    ``damping`` is the joint's own viscous damping b: the derivative term only adds what is missing,
    Kd = 2 zeta I omega - b. When b alone over-damps the joint (light wrist links), Kd = 0 and Kp puts the
    slow pole of I s^2 + b s + Kp at -omega: Kp = omega (b - I omega).
    """
    lightest = inertia if inertia_min is None else min(inertia_min, inertia)
    omega = bandwidth
    while True:
        kd = 2 * damping_ratio * inertia * omega - damping
        if kd < 0:
            kd = 0.0
            kp = omega * (damping - inertia * omega)
        else:
            kp = inertia * omega ** 2
        stable = (kd + damping) * dt / lightest <= max_kd_ratio and kp * dt * dt / lightest <= 0.25
        if stable or omega < 0.5:
            break
        omega *= 0.95
    return PIDGains(kp, kp * omega / integral_ratio, kd, i_limit)


class JointPID:
    """One PID per named joint, updated every ``dt`` seconds; all arrays follow ``joint_names``."""

    def __init__(self, joint_names: Sequence[str], gains: Mapping[str, PIDGains], effort_limits: Sequence[float],
                 dt: float, integral_zone: float | None = 0.02, settle_rate: float = 1.0):
        missing = [n for n in joint_names if n not in gains]
        if missing:
            raise KeyError(f"no PID gains for joints {missing}; add them to {DEFAULT_GAINS.name}")
        self.joint_names = list(joint_names)
        self.kp = np.array([gains[n].kp for n in joint_names])
        self.ki = np.array([gains[n].ki for n in joint_names])
        self.kd = np.array([gains[n].kd for n in joint_names])
        self.i_limit = np.array([gains[n].i_limit for n in joint_names])
        self.min_inertia = np.array([gains[n].min_inertia for n in joint_names])
        self.design_inertia = np.array([gains[n].design_inertia for n in joint_names])
        self.effort = np.asarray(effort_limits, dtype=float)
        self.dt = float(dt)
        self.integral_zone = integral_zone
        self.settle_rate = settle_rate
        self.reset()

    def reset(self) -> None:
        n = len(self.joint_names)
        self.integral = np.zeros(n)          # sum(e) dt
        self.previous_error: np.ndarray | None = None
        self.saturated = np.zeros(n, dtype=bool)

    @property
    def integral_term(self) -> np.ndarray:
        """Ki sum(e) dt, N m (bounded by i_limit)."""
        return self.ki * self.integral

    def _effective_gains(self, inertia: Sequence[float] | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Kp, Ki, Kd) after the sampled-loop stability caps (see ``update``)."""
        kp, ki, kd = self.kp, self.ki, self.kd
        if inertia is not None:
            now = np.asarray(inertia, dtype=float)
            kd = np.minimum(kd, MAX_KD_RATIO * now / self.dt)
            capped = np.minimum(kp, MAX_KP_RATIO * now / self.dt ** 2)
            # The integral slows down with the PD it sits on (Ki = Kp omega / 10, omega ~ sqrt(Kp / I)):
            # an integral left at full strength over a capped Kp dominates the loop and oscillates.
            ratio = np.where(kp > 0, capped / np.where(kp > 0, kp, 1.0), 1.0)
            return capped, ki * ratio ** 1.5, kd
        known = self.min_inertia > 0
        if not np.any(known):
            return kp, ki, kd
        # No inertia given: gains stable for the lightest load and still critically damped for the heavy
        # design load (Kp <= Kd^2 / 4 I_design), so no pose oscillates; heavy poses answer more slowly.
        kd_safe = np.minimum(kd, MAX_KD_RATIO * self.min_inertia / self.dt)
        kp_safe = np.minimum(kp, MAX_KP_RATIO * self.min_inertia / self.dt ** 2)
        heavy = self.design_inertia > 0
        kp_safe = np.where(heavy & (kd_safe < kd), np.minimum(kp_safe, kd_safe ** 2 / (4 * np.where(heavy, self.design_inertia, 1.0))), kp_safe)
        ratio = np.where(kp > 0, kp_safe / np.where(kp > 0, kp, 1.0), 1.0)
        # Ki = Kp omega / 10 with omega ~ sqrt(Kp / I): the integral slows down with the PD (ratio^1.5).
        return (np.where(known, kp_safe, kp), np.where(known, ki * ratio ** 1.5, ki), np.where(known, kd_safe, kd))

    def update(self, q_desired: Sequence[float], q: Sequence[float], qd: Sequence[float] | None = None,
               qd_desired: Sequence[float] | None = None, feedforward: Sequence[float] | None = None,
               inertia: Sequence[float] | None = None) -> np.ndarray:
        """Torques for this control period (saturated at the effort limits).

        ``inertia`` (optional, kg m^2 per joint) is the inertia each joint sees now: the diagonal M_ii(q) of
        the joint-space mass matrix (PyBullet calculateMassMatrix, or joint_load.rigid_joint_load). With it
        Kd and Kp are capped at ``MAX_KD_RATIO`` I / dt and ``MAX_KP_RATIO`` I / dt^2, the sampled-loop
        stability limits, so a joint whose load becomes light (la_3 with the elbow straight: 50 times less
        inertia than with it bent) stays stable with gains designed for a heavier pose. Without it the
        gains fall back to ones stable for the joint's ``min_inertia`` and critically damped for its
        ``design_inertia`` (gains file): no pose oscillates, but heavy poses of la_1 / la_3 answer in seconds.
        """
        e = np.asarray(q_desired, dtype=float) - np.asarray(q, dtype=float)
        if qd is not None:
            de = (np.zeros_like(e) if qd_desired is None else np.asarray(qd_desired, dtype=float)) - np.asarray(qd, dtype=float)
        elif self.previous_error is None:
            de = np.zeros_like(e)
        else:
            de = (e - self.previous_error) / self.dt
        self.previous_error = e
        ff = np.zeros_like(e) if feedforward is None else np.asarray(feedforward, dtype=float)

        # Integral separation: integrate only close to the set point or while the error is not already
        # shrinking quickly (d|e|/dt > -settle_rate |e|). A move towards the set point then does not charge
        # the integral (which would overshoot and creep back slowly), while a steady offset of any size (a
        # feed-forward that got the load wrong) is still integrated away.
        if self.integral_zone is None:
            near = np.ones_like(e, dtype=bool)
        else:
            near = (np.abs(e) < self.integral_zone) | (e * de >= -self.settle_rate * e * e)
        integral = np.where(near, self.integral + e * self.dt, self.integral)
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where(self.ki > 0, self.i_limit / self.ki, 0.0)
        integral = np.clip(integral, -bound, bound)
        kp, ki, kd = self._effective_gains(inertia)
        raw = ff + kp * e + ki * integral + kd * de
        tau = np.clip(raw, -self.effort, self.effort)
        # Conditional integration: where the output is saturated and the error pushes further into the
        # saturation, keep the old integral.
        self.saturated = raw != tau
        winding = self.saturated & (np.sign(e) == np.sign(raw - ff))
        self.integral = np.where(winding, np.clip(self.integral, -bound, bound), integral)
        return tau


@dataclass
class TrackingError:
    """Running RMS and maximum of the tracking error per joint."""

    joint_names: list[str]
    sum_squares: np.ndarray = field(init=False)
    max_abs: np.ndarray = field(init=False)
    samples: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        self.sum_squares = np.zeros(len(self.joint_names))
        self.max_abs = np.zeros(len(self.joint_names))

    def add(self, q_desired: Sequence[float], q: Sequence[float]) -> None:
        e = np.asarray(q_desired, dtype=float) - np.asarray(q, dtype=float)
        self.sum_squares += e * e
        self.max_abs = np.maximum(self.max_abs, np.abs(e))
        self.samples += 1

    @property
    def rms(self) -> np.ndarray:
        return np.sqrt(self.sum_squares / max(self.samples, 1))

    def summary(self) -> dict[str, dict[str, float]]:
        return {n: {"rms": float(r), "max": float(m)} for n, r, m in zip(self.joint_names, self.rms, self.max_abs)}


# ------------------------------------------------------------------------------------------ test plant
@dataclass
class PendulumJoint:
    """One revolute joint: I q'' = tau - b q' - G(q), G(q) = m g l sin(q) (q = 0 hanging down).

    ``gravity_torque`` may be replaced by any function of q (e.g. RigidJointLoad.gravity_torque).
    Integrated with semi-implicit Euler (velocity first, then position) in ``substeps`` per call.
    """

    inertia: float
    damping: float = 0.0
    mass: float = 0.0
    com_distance: float = 0.0
    g: float = 9.81
    q: float = 0.0
    qd: float = 0.0
    gravity_function: Callable[[float], float] | None = None

    def gravity_torque(self, q: float | None = None) -> float:
        angle = self.q if q is None else q
        if self.gravity_function is not None:
            return float(self.gravity_function(angle))
        return self.mass * self.g * self.com_distance * math.sin(angle)

    def step(self, tau: float, dt: float, substeps: int = 1) -> None:
        h = dt / substeps
        for _ in range(substeps):
            qdd = (tau - self.damping * self.qd - self.gravity_torque()) / self.inertia
            self.qd += h * qdd
            self.q += h * self.qd


@dataclass
class StepResponse:
    overshoot: float          # fraction of the step (0.05 = 5 %)
    settling_time: float      # s until the error stays inside the band
    steady_state_error: float  # rad, mean |e| over the final ``steady_window`` seconds
    rise_time: float          # s from 10 % to 90 % of the step
    max_torque: float         # N m
    times: np.ndarray
    positions: np.ndarray


def step_response(controller: JointPID, plant: PendulumJoint, target: float, duration: float = 3.0,
                  feedforward: Callable[[float], float] | None = None, use_velocity: bool = True,
                  band: float | None = None, steady_window: float = 0.5, substeps: int = 1,
                  inertia: Sequence[float] | None = None) -> StepResponse:
    """Run one joint from plant.q to ``target`` and measure the response.

    ``band`` (rad) is the settling band, by default 2 % of the step but at least 0.002 rad. ``plant`` is
    anything with ``q``, ``qd`` and ``step(tau, dt, substeps)`` (a simulator joint can be wrapped so);
    ``inertia`` is passed on to JointPID.update.
    """
    dt = controller.dt
    start = plant.q
    step = target - start
    band = band if band is not None else max(0.02 * abs(step), 0.002)
    steps = int(round(duration / dt))
    times = np.arange(steps + 1) * dt
    positions = np.empty(steps + 1)
    positions[0] = plant.q
    max_torque = 0.0
    for k in range(steps):
        ff = [feedforward(plant.q)] if feedforward is not None else None
        tau = controller.update([target], [plant.q], [plant.qd] if use_velocity else None, None, ff, inertia)[0]
        max_torque = max(max_torque, abs(tau))
        plant.step(tau, dt, substeps)
        positions[k + 1] = plant.q
    error = target - positions
    direction = 1.0 if step >= 0 else -1.0
    overshoot = max(0.0, float(np.max(-direction * error))) / abs(step) if step != 0 else 0.0
    outside = np.nonzero(np.abs(error) > band)[0]
    settling = 0.0 if len(outside) == 0 else float(times[min(outside[-1] + 1, steps)])
    if len(outside) and outside[-1] == steps:
        settling = math.inf
    window = times >= times[-1] - steady_window
    progress = direction * (positions - start) / abs(step) if step != 0 else np.ones_like(positions)
    t10 = times[np.argmax(progress >= 0.1)] if np.any(progress >= 0.1) else math.inf
    t90 = times[np.argmax(progress >= 0.9)] if np.any(progress >= 0.9) else math.inf
    return StepResponse(overshoot, settling, float(np.mean(np.abs(error[window]))), float(t90 - t10),
                        max_torque, times, positions)
