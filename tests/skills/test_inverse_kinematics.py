"""Newton-Raphson IK: the numerical Jacobian, round trips, wrap-around, unreachable targets, approach targets."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.skills.inverse_kinematics import IKSettings, NewtonRaphsonIK
from servicebot.skills.kinematics import arm_chain, load_robot, matrix_to_rpy, pose_to_matrix, rotation_error


@pytest.fixture(scope="module")
def tree():
    return load_robot()


@pytest.fixture(scope="module")
def left(tree):
    return arm_chain(tree, "left")


@pytest.fixture(scope="module")
def solver(left):
    return NewtonRaphsonIK(left, seed=7)


def _errors(chain, q, target):
    pose = chain.fk(q)
    return (np.linalg.norm(pose[:3, 3] - target[:3, 3]),
            np.linalg.norm(rotation_error(target[:3, :3], pose[:3, :3])))


def test_central_difference_jacobian_matches_independent_checks(tree, left, solver):
    rng = np.random.default_rng(11)
    h = 1e-5
    for _ in range(5):
        q = left.random_configuration(rng)
        pose, jac = solver.jacobian(q)
        np.testing.assert_allclose(pose, left.fk(q), atol=1e-12)
        # Independent check: forward differences through the dict-based tree FK (another code path).
        base = tree.fk("la_grip_centre", left.as_dict(q))
        for i in range(left.n):
            dq = q.copy()
            dq[i] += h
            moved = tree.fk("la_grip_centre", left.as_dict(dq))
            dp = (moved[:3, 3] - base[:3, 3]) / h
            dw = rotation_error(moved[:3, :3], base[:3, :3]) / h
            np.testing.assert_allclose(jac[:3, i], dp, atol=2e-5)
            np.testing.assert_allclose(jac[3:, i], dw, atol=2e-5)
        # And the analytic geometric Jacobian (axis x lever arm) agrees to the differencing precision.
        np.testing.assert_allclose(jac, left.geometric_jacobian(q), atol=1e-7)


def test_round_trips_random_poses(left, solver):
    rng = np.random.default_rng(2024)
    for _ in range(40):
        q_true = left.random_configuration(rng)
        target = left.fk(q_true)
        result = solver.solve(target)
        assert result.success, result.reason
        assert left.within_limits(result.q)
        pos, ori = _errors(left, result.q, target)
        assert pos <= 1e-4 and ori <= 1e-3
        assert result.position_error == pytest.approx(pos, abs=1e-12)


def test_xyz_rpy_target_and_right_arm(tree):
    right = arm_chain(tree, "right")
    solver = NewtonRaphsonIK(right)
    q_true = np.array([-1.0, -0.2, 0.0, 1.4, 1.1, 0.0, 0.0])      # course right prepare pose
    xyz, rpy = right.fk(q_true)[:3, 3], matrix_to_rpy(right.fk(q_true)[:3, :3])
    result = solver.solve_pose(xyz, rpy, seed=np.zeros(7))
    assert result.success, result.reason
    pos, ori = _errors(right, result.q, pose_to_matrix(xyz, rpy))
    assert pos <= 1e-4 and ori <= 1e-3


def test_same_seed_same_answer(left):
    target = left.fk(np.array([1.2, 1.5, -2.0, 2.2, 2.0, -1.2, 2.4]))
    a = NewtonRaphsonIK(left, seed=5).solve(target, seed=np.zeros(7))
    b = NewtonRaphsonIK(left, seed=5).solve(target, seed=np.zeros(7))
    np.testing.assert_array_equal(a.q, b.q)
    assert a.iterations == b.iterations


def test_wrap_around_targets_near_pi(left, solver):
    # The wrist roll (la_7, limits +-2.5) near its limits makes the tip yaw cross +-pi; a target given with
    # yaw +pi - 0.001 and reached at -pi + 0.001 is 0.002 rad away, not 2 pi.
    for q7 in (2.45, -2.45):
        q_true = np.array([0.0, 0.3, 0.0, 1.2, 0.0, 0.4, q7])
        target = left.fk(q_true)
        xyz, (roll, pitch, yaw) = target[:3, 3], matrix_to_rpy(target[:3, :3])
        for shift in (2 * math.pi, -2 * math.pi, 0.0):
            result = solver.solve_pose(xyz, (roll, pitch, yaw + shift), seed=np.zeros(7))
            assert result.success, result.reason
            assert np.all(np.abs(result.q) <= math.pi)
            assert _errors(left, result.q, target)[1] <= 1e-3
    # Seeds outside (-pi, pi] are wrapped before use: the exact answer plus 2 pi is recognised at once.
    q_true = np.array([0.2, 0.4, 1.0, 1.0, -1.0, 0.5, 0.3])
    shifted = q_true + np.array([0, 0, 2 * math.pi, 0, -2 * math.pi, 0, 2 * math.pi])
    result = solver.solve(left.fk(q_true), seed=shifted)
    assert result.success and result.iterations == 0 and result.restarts == 0
    np.testing.assert_allclose(result.q, q_true, atol=1e-12)


def test_unreachable_targets_fail_cleanly(left):
    solver = NewtonRaphsonIK(left, IKSettings(max_restarts=5))
    far = solver.solve(pose_to_matrix([1.5, 0.2, 1.0], [0, 0, 0]))
    assert not far.success
    assert "unreachable" in far.reason and "reach" in far.reason
    assert far.iterations == 0
    # Within the reach sphere but behind the joint limits (the shoulder cannot swing the arm to -y past the
    # torso): the solver tries, then reports the residual error instead of a wrong answer.
    behind = solver.solve_position([0.0, -0.45, 1.05])
    assert not behind.success
    assert "not reached" in behind.reason
    assert behind.position_error > 1e-3
    assert left.within_limits(behind.q)
    pos = np.linalg.norm(left.fk(behind.q)[:3, 3] - np.array([0.0, -0.45, 1.05]))
    assert pos == pytest.approx(behind.position_error, abs=1e-9)


@pytest.mark.parametrize("approach", [(0.0, 0.0, -1.0), (1.0, 0.0, 0.0)])
def test_position_with_approach_direction(left, solver, approach):
    target = np.array([0.45, 0.2, 0.85])     # over a desk in front of the left arm
    result = solver.solve_position(target, approach=approach)
    assert result.success, result.reason
    pose = left.fk(result.q)
    assert np.linalg.norm(pose[:3, 3] - target) <= 1e-4
    gripper_axis = pose[:3, :3] @ np.array([0.0, 0.0, -1.0])
    assert math.acos(np.clip(gripper_axis @ np.array(approach), -1, 1)) <= 1e-3
    assert result.orientation_error <= 1e-3


def test_position_only(left, solver):
    result = solver.solve_position([0.3, 0.4, 0.9])
    assert result.success
    assert np.linalg.norm(left.fk(result.q)[:3, 3] - [0.3, 0.4, 0.9]) <= 1e-4
    assert result.orientation_error == 0.0


def test_damping_keeps_steps_finite_at_a_singularity(left, solver):
    # Arm straight down (q = 0): la_3, la_5 and la_7 all turn about the same vertical line, and the arm
    # cannot move its tip vertically: J has (near) zero singular values.
    q0 = np.zeros(7)
    _, jac = solver.jacobian(q0)
    singular_values = np.linalg.svd(jac, compute_uv=False)
    assert singular_values[-1] < 1e-6
    # Ask for exactly the impossible direction: straight down 1 cm, plus a small twist.
    error = np.array([0.0, 0.0, -0.01, 0.0, 0.0, 0.01])
    step, null = solver.damped_pseudoinverse_step(jac, error)
    assert np.all(np.isfinite(step)) and np.linalg.norm(step) < 1.0
    # Near (not at) the singularity plain 1/s would blow up; the damped inverse stays bounded by 1/(2 lambda).
    _, near = solver.jacobian(np.array([0.0, 0.0, 0.0, 1e-4, 0.0, 1e-4, 0.0]))
    u, sv, vt = np.linalg.svd(near, full_matrices=False)
    weakest = u[:, -1] * 0.01
    damped, _ = solver.damped_pseudoinverse_step(near, weakest)
    assert np.linalg.norm(damped) <= 0.01 / (2 * solver.settings.max_damping) + 1e-9
    assert np.linalg.norm(damped) < 0.01 / sv[-1]
    np.testing.assert_allclose(jac @ null, 0.0, atol=1e-9)          # null-space motion leaves the tip alone
    # And a solve seeded at the singular pose still converges.
    target = left.fk(np.array([-0.6, 0.1, 0.3, 1.8, -0.2, 0.6, 0.1]))
    result = solver.solve(target, seed=q0)
    assert result.success, result.reason
