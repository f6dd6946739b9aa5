"""Inverse kinematics by Newton-Raphson on a serial chain, as the course teaches, made robust.

Given a desired tip pose (position p_d, rotation R_d) find joint values q with FK(q) = (p_d, R_d).
Newton-Raphson linearises FK around the current guess and solves the linear system for the step:

    e  = [p_d - p(q) ;  w(R_d R(q)^T)]       task error: position, and orientation as a rotation vector
    J  = de/dq by central differences:        J[:, i] = (FK(q + h e_i) - FK(q - h e_i)) / 2h,  h = 1e-6
    dq = J^+ e,  J^+ = V diag(1 / s) U^T       pseudoinverse from the SVD J = U diag(s) V^T
    q <- q + dq                               then wrap angles to (-pi, pi] and respect the joint limits

Position rows (m) and orientation rows (rad) are balanced by ``orientation_weight`` (m per rad).
The rotation vector w (axis * angle) is the orientation error wrapped by construction: its norm is the
geodesic angle in [0, pi], so a target yaw of +179 deg reached at -179 deg is a 2 deg error, not 358 deg.
The orientation column of J is the same quantity for R(q + h e_i) R(q - h e_i)^T, divided by 2h.

What makes it robust beyond the textbook loop:
- Damped least squares near singularities: 1/s becomes s / (s^2 + lambda^2), with lambda growing only when
  the smallest singular value falls below ``singular_threshold`` (Maciejewski & Klein), so steps stay finite
  when the arm is stretched out or two axes line up, and the solver is plain Newton elsewhere.
- Joint limits, by joint clamping: a joint whose step would cross its limit stops at the limit and the step
  is solved again for the other joints (up to ``clamping_passes`` times), so they still head for the target.
  The 7th (redundant) degree of freedom is used in the null space of J, (I - J^+ J) z, to pull the joints
  gently towards the middle of their range.
- Steps are capped (``max_step`` rad) so a far target does not throw the arm through a wild configuration.
- Restarts: when the error stops decreasing the solver starts again from a random joint vector drawn from a
  seeded numpy Generator (same seed, same answer), up to ``max_restarts`` times.
- An unreachable target is reported: a position beyond the arm's reach is refused at once, and a target
  that no restart could reach returns success=False with the best errors found and the reason.

Three kinds of target: a full 6-DoF pose (4x4, or xyz + roll-pitch-yaw), a position with a preferred
approach direction (the gripper axis, e.g. top-down (0, 0, -1) or frontal (1, 0, 0); the rotation about
that axis is left free, 5 constraints), or a position alone (3 constraints).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from servicebot.skills.kinematics import Chain, pose_to_matrix, rotation_error
from servicebot.skills.steps import Steps, run_steps

# The grip centre frame's -z points from the wrist through the fingers: the direction the gripper moves
# when it approaches an object.
GRIPPER_APPROACH_AXIS = np.array([0.0, 0.0, -1.0])


@dataclass
class IKResult:
    """The answer of one IK query. ``q`` is the best joint vector found even when success is False."""

    success: bool
    q: np.ndarray
    position_error: float          # metres, |p_d - p(q)|
    orientation_error: float       # radians: geodesic angle (6-DoF) or approach-axis angle (5-DoF); 0 if free
    iterations: int                # Newton steps over all attempts
    restarts: int                  # attempts after the first
    reason: str = ""               # why it failed ("" on success)
    joint_names: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, float]:
        return {name: float(v) for name, v in zip(self.joint_names, self.q)}


@dataclass
class IKSettings:
    position_tolerance: float = 1e-4        # m: converged below this ...
    orientation_tolerance: float = 1e-3     # rad: ... and this
    max_iterations: int = 40                # Newton steps per attempt
    max_restarts: int = 60                  # random restarts after the first attempt
    attempts_per_step: int = 8              # solve_steps yields after this many attempts (~40 ms)
    stall_iterations: int = 8               # restart when the error has not dropped ...
    stall_ratio: float = 0.8                # ... below this fraction over that many steps
    jacobian_step: float = 1e-6             # h of the central differences (the course's dq)
    singular_threshold: float = 0.01        # damping starts when the smallest singular value is below this
    max_damping: float = 0.01               # lambda at a singularity
    max_step: float = 0.6                   # rad, cap on the largest joint change per step
    null_space_gain: float = 0.1            # pull towards mid-range in the null space of the task
    clamping_passes: int = 3                # re-solves with joints stopped at their limits per step
    orientation_weight: float = 0.4         # m per rad: scales the orientation rows against position rows


class NewtonRaphsonIK:
    """Newton-Raphson IK for one chain (e.g. base_link -> la_grip_centre).

    ``solve(target_4x4)``, ``solve_pose(xyz, rpy)`` and ``solve_position(xyz, approach=...)`` all take an
    optional ``seed`` joint vector (default: the middle of the limits, or pass the current pose as the
    course does) and return an IKResult.
    """

    def __init__(self, chain: Chain, settings: IKSettings | None = None, seed: int = 0,
                 approach_axis: Sequence[float] = GRIPPER_APPROACH_AXIS):
        self.chain = chain
        self.settings = settings or IKSettings()
        self.seed = seed
        self.approach_axis = np.asarray(approach_axis, dtype=float) / np.linalg.norm(approach_axis)
        lo = np.where(np.isfinite(chain.lower), chain.lower, -math.pi)
        hi = np.where(np.isfinite(chain.upper), chain.upper, math.pi)
        self._mid = (lo + hi) / 2
        self._range = hi - lo
        self._limited = np.isfinite(chain.lower) & np.isfinite(chain.upper)
        # Reach: the first moving joint's position, and an upper bound on the distance the tip can be from it
        # (the sum of the lengths of all the offsets after it).
        self.shoulder = chain.fixed[0][:3, 3].copy()
        self.reach = float(sum(np.linalg.norm(a[:3, 3]) for a in chain.fixed[1:]))

    # ------------------------------------------------------------------------------------------- API
    def solve(self, target: np.ndarray, seed: np.ndarray | None = None,
              rng: np.random.Generator | int | None = None) -> IKResult:
        """6-DoF target: a 4x4 pose of the tip in the chain's base frame."""
        return run_steps(self.solve_steps(target, seed, rng))

    def solve_steps(self, target: np.ndarray, seed: np.ndarray | None = None,
                    rng: np.random.Generator | int | None = None) -> Steps[IKResult]:
        """:meth:`solve` as an incremental computation (:mod:`servicebot.skills.steps`): it yields after
        every ``attempts_per_step`` attempts, so a behaviour can spread a hard target's restarts (a failing
        target runs all of them: ~0.3 s) over ticks. Same answer as :meth:`solve`."""
        target = np.asarray(target, dtype=float)
        return self._solve_steps(target[:3, 3], target[:3, :3], None, seed, rng)

    def solve_pose(self, xyz: Sequence[float], rpy: Sequence[float], seed: np.ndarray | None = None,
                   rng: np.random.Generator | int | None = None) -> IKResult:
        """6-DoF target as position + roll-pitch-yaw (URDF convention)."""
        return self.solve(pose_to_matrix(xyz, rpy), seed, rng)

    def solve_position(self, xyz: Sequence[float], approach: Sequence[float] | None = None,
                       seed: np.ndarray | None = None, rng: np.random.Generator | int | None = None) -> IKResult:
        """Position target; with ``approach`` the gripper axis must point along that direction."""
        direction = None
        if approach is not None:
            direction = np.asarray(approach, dtype=float)
            norm = np.linalg.norm(direction)
            if norm < 1e-9:
                raise ValueError("approach direction must be a non-zero vector")
            direction = direction / norm
        return run_steps(self._solve_steps(np.asarray(xyz, dtype=float), None, direction, seed, rng))

    # ------------------------------------------------------------------------------------------- parts
    def task_error(self, pose: np.ndarray, p_d: np.ndarray, r_d: np.ndarray | None,
                   d_d: np.ndarray | None) -> tuple[np.ndarray, float, float]:
        """(error vector, position error m, orientation error rad) of a tip pose against the target."""
        e_p = p_d - pose[:3, 3]
        pos_err = math.sqrt(e_p @ e_p)
        if r_d is not None:
            e_r = rotation_error(r_d, pose[:3, :3])
        elif d_d is not None:
            e_r = _align(pose[:3, :3] @ self.approach_axis, d_d)
        else:
            return e_p, pos_err, 0.0
        return np.concatenate([e_p, e_r]), pos_err, math.sqrt(e_r @ e_r)

    def jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(tip pose, 6 x n Jacobian [dp/dq; dw/dq]) by central differences of the chain's FK."""
        h = self.settings.jacobian_step
        pose, plus, minus = self.chain.fk_perturbed(q, h)
        jac = np.empty((6, self.chain.n))
        jac[:3] = (plus[:, :3, 3] - minus[:, :3, 3]).T
        # Rotation from the minus to the plus configuration, R+ R-^T, is tiny: its rotation vector is the
        # skew part (R - R^T) / 2 to second order.
        dr = plus[:, :3, :3] @ minus[:, :3, :3].transpose(0, 2, 1)
        jac[3:] = (dr[:, _ROW, _COL] - dr[:, _COL, _ROW]).T / 2
        jac /= 2 * h
        return pose, jac

    def damped_pseudoinverse_step(self, jac: np.ndarray, error: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J^+ e with damping near singularities, null-space projector I - J^+ J)."""
        s = self.settings
        u, sv, vt = np.linalg.svd(jac, full_matrices=False)
        smallest = sv[-1]
        damping2 = 0.0
        if smallest < s.singular_threshold:
            damping2 = (1.0 - (smallest / s.singular_threshold) ** 2) * s.max_damping ** 2
        inv = sv / (sv ** 2 + damping2)
        step = vt.T @ (inv * (u.T @ error))
        null = _EYE[jac.shape[1]] - vt.T @ vt
        return step, null

    # ------------------------------------------------------------------------------------------- solver
    def _solve_steps(self, p_d: np.ndarray, r_d: np.ndarray | None, d_d: np.ndarray | None,
                     seed: np.ndarray | None, rng: np.random.Generator | int | None) -> Steps[IKResult]:
        s = self.settings
        chain = self.chain
        distance = float(np.linalg.norm(p_d - self.shoulder))
        if distance > self.reach:
            q0 = chain.clamp(self._mid if seed is None else np.asarray(seed, dtype=float))
            pose = chain.fk(q0)
            _, pos_err, ori_err = self.task_error(pose, p_d, r_d, d_d)
            return IKResult(False, q0, pos_err, ori_err, 0, 0,
                            f"unreachable: target is {distance:.3f} m from the first joint at "
                            f"{np.round(self.shoulder, 3).tolist()}, beyond the chain's reach of {self.reach:.3f} m",
                            list(chain.joint_names))
        if not isinstance(rng, np.random.Generator):
            rng = np.random.default_rng(self.seed if rng is None else rng)
        q = chain.clamp(self._mid if seed is None else np.asarray(seed, dtype=float))
        ori_tol = s.orientation_tolerance if (r_d is not None or d_d is not None) else math.inf
        best = None  # (score, q, pos_err, ori_err)
        iterations = 0
        for attempt in range(s.max_restarts + 1):
            if attempt > 0:
                if attempt % s.attempts_per_step == 0:
                    yield
                q = chain.random_configuration(rng)
            q, pos_err, ori_err, used = self._newton(q, p_d, r_d, d_d, ori_tol)
            iterations += used
            if pos_err <= s.position_tolerance and ori_err <= ori_tol:
                return IKResult(True, q, pos_err, ori_err if d_d is not None or r_d is not None else 0.0,
                                iterations, attempt, "", list(chain.joint_names))
            score = pos_err / s.position_tolerance + (ori_err / ori_tol if math.isfinite(ori_tol) else 0.0)
            if best is None or score < best[0]:
                best = (score, q, pos_err, ori_err)
        _, q, pos_err, ori_err = best
        what = "pose" if r_d is not None else ("position and approach direction" if d_d is not None else "position")
        reason = (f"not reached: best of {s.max_restarts + 1} attempts leaves {pos_err * 1000:.1f} mm and "
                  f"{ori_err:.3f} rad of error (tolerance {s.position_tolerance * 1000:.2f} mm, "
                  f"{ori_tol:.3f} rad); the {what} is likely outside the joint-limited workspace")
        return IKResult(False, q, pos_err, ori_err if math.isfinite(ori_tol) else 0.0, iterations,
                        s.max_restarts, reason, list(chain.joint_names))

    def _newton(self, q: np.ndarray, p_d: np.ndarray, r_d: np.ndarray | None, d_d: np.ndarray | None,
                ori_tol: float) -> tuple[np.ndarray, float, float, int]:
        """One attempt from q: Newton steps until converged, stalled or out of iterations."""
        s = self.settings
        chain = self.chain
        w = s.orientation_weight
        history: list[float] = []
        best = (math.inf, q, math.inf, math.inf)
        row_weights = np.array([1.0, 1.0, 1.0, w, w, w])
        for it in range(s.max_iterations + 1):
            pose, jac = self.jacobian(q)
            error, pos_err, ori_err = self.task_error(pose, p_d, r_d, d_d)
            score = pos_err + w * ori_err
            if pos_err <= s.position_tolerance and ori_err <= ori_tol:
                return q, pos_err, ori_err, it
            if score < best[0]:
                best = (score, q, pos_err, ori_err)
            history.append(score)
            if len(history) > s.stall_iterations and score > s.stall_ratio * history[-1 - s.stall_iterations]:
                return best[1], best[2], best[3], it
            if it == s.max_iterations:
                break
            if r_d is not None:
                task_jac = jac * row_weights[:, None]
                error = error * row_weights
            elif d_d is not None:
                # Only rotations perpendicular to the current gripper axis change its direction: keep the two
                # rows of the angular Jacobian along a basis of that plane.
                a = pose[:3, :3] @ self.approach_axis
                b1, b2 = _perpendicular_basis(a)
                task_jac = np.vstack([jac[:3], w * (b1 @ jac[3:]), w * (b2 @ jac[3:])])
                error = np.concatenate([error[:3], w * np.array([b1 @ error[3:], b2 @ error[3:]])])
            else:
                task_jac = jac[:3]
            q = self._limited_step(q, task_jac, error)
        return best[1], best[2], best[3], s.max_iterations

    def _limited_step(self, q: np.ndarray, task_jac: np.ndarray, error: np.ndarray) -> np.ndarray:
        """q + dq respecting the limits by joint clamping (an active set).

        A joint whose step would cross its limit is stopped at the limit, its motion is taken out of the
        error, and the step is recomputed for the other joints, so the remaining joints still head for the
        target instead of the whole step being cut off by clipping.
        """
        s = self.settings
        chain = self.chain
        n = chain.n
        free = None                     # None: every joint free (the common case, no copies)
        fixed_step = np.zeros(n)
        residual = error
        gradient = self._limit_gradient(q)
        for _ in range(self.settings.clamping_passes):
            if free is None:
                step, null = self.damped_pseudoinverse_step(task_jac, residual)
                step = step + null @ gradient
            else:
                step_free, null = self.damped_pseudoinverse_step(task_jac[:, free], residual)
                step = fixed_step.copy()
                step[free] = step_free + null @ gradient[free]
            largest = np.abs(step).max()
            if largest > s.max_step:
                step *= s.max_step / largest
            target = q + step
            over = (target < chain.lower) | (target > chain.upper)
            if free is not None:
                over &= free
            count = int(over.sum())
            if count == 0 or count >= (n if free is None else int(free.sum())) - 1:
                break
            limit = np.where(target < chain.lower, chain.lower, chain.upper)
            fixed_step[over] = (limit - q)[over]
            residual = error - task_jac[:, over] @ fixed_step[over]
            free = ~over if free is None else free & ~over
        return chain.clamp(q + step)

    def _limit_gradient(self, q: np.ndarray) -> np.ndarray:
        """Null-space motion z = -k dH/dq for H = sum(((q - mid) / half range)^2) / 2 (Liegeois):

        a gentle pull of the limited joints towards the middle of their range, which the null-space
        projection keeps from disturbing the tip.
        """
        half = self._range / 2
        return np.where(self._limited, -self.settings.null_space_gain * (q - self._mid) / half, 0.0)


_EYE = {n: np.eye(n) for n in range(1, 33)}
_ROW = np.array([2, 0, 1])   # (R - R^T)[_ROW, _COL] is 2 * (wx, wy, wz)
_COL = np.array([1, 2, 0])


def _align(current: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """Rotation vector turning unit vector ``current`` onto ``desired`` (perpendicular to both)."""
    cross = np.array([current[1] * desired[2] - current[2] * desired[1],
                      current[2] * desired[0] - current[0] * desired[2],
                      current[0] * desired[1] - current[1] * desired[0]])
    sin_angle = math.sqrt(cross @ cross)
    cos_angle = float(current @ desired)
    angle = math.atan2(sin_angle, cos_angle)
    if sin_angle > 1e-9:
        return cross * (angle / sin_angle)
    if cos_angle > 0:
        return np.zeros(3)
    b1, _ = _perpendicular_basis(current)  # opposite: any perpendicular axis, by pi
    return b1 * math.pi


def _perpendicular_basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing ``axis`` to an orthonormal basis."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = np.cross(axis, helper)
    b1 /= np.linalg.norm(b1)
    return b1, np.cross(axis, b1)
