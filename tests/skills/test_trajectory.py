"""Joint trajectories respect their limits and are synchronized; Cartesian lines stay on the line."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.skills.inverse_kinematics import NewtonRaphsonIK
from servicebot.skills.kinematics import arm_chain, load_robot
from servicebot.skills.trajectory import approach, gripper_axis, plan_joint_trajectory, plan_through, retreat


@pytest.mark.parametrize("profile", ["trapezoidal", "quintic"])
def test_limits_endpoints_and_synchronization(profile):
    start, goal = np.array([0.0, 1.0, -0.5]), np.array([1.5, 0.2, -0.5])
    v_max, a_max = np.array([3.0, 1.0, 3.0]), np.array([4.0, 2.0, 4.0])
    traj = plan_joint_trajectory(start, goal, v_max, a_max, profile)
    times = np.linspace(0, traj.duration, 4001)
    q, qd, qdd = traj.sample_many(times)
    np.testing.assert_allclose(q[0], start)
    np.testing.assert_allclose(q[-1], goal)
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-9)
    assert np.all(np.abs(qd) <= v_max + 1e-9)
    assert np.all(np.abs(qdd) <= a_max + 1e-9)
    # numerical derivative of the positions agrees with the reported velocities
    np.testing.assert_allclose(np.gradient(q, times, axis=0)[5:-5], qd[5:-5], atol=2e-2)
    # synchronized: every joint is the same fraction of the way at every instant (a straight line)
    frac = (q - start)[:, :2] / (goal - start)[:2]
    np.testing.assert_allclose(frac[:, 0], frac[:, 1], atol=1e-12)
    # the limiting joint actually reaches one of its limits (the profile is the fastest allowed)
    assert max(np.max(np.abs(qd[:, 0])) / 3.0, np.max(np.abs(qd[:, 1])) / 1.0,
               np.max(np.abs(qdd[:, 0])) / 4.0, np.max(np.abs(qdd[:, 1])) / 2.0) == pytest.approx(1.0, abs=1e-3)


def test_trapezoid_known_durations():
    # 1 rad, v 1, a 2: accelerate 0.5 s (0.25 rad), cruise 0.5 s (0.5 rad), decelerate 0.5 s: 1.5 s.
    assert plan_joint_trajectory([0.0], [1.0], 1.0, 2.0).duration == pytest.approx(1.5)
    # 0.1 rad, v 1, a 2: triangle, peak sqrt(0.2) m/s, duration 2 sqrt(0.05)
    tri = plan_joint_trajectory([0.0], [0.1], 1.0, 2.0)
    assert tri.duration == pytest.approx(2 * math.sqrt(0.05))
    q, qd, _ = tri.sample(tri.duration / 2)
    assert q[0] == pytest.approx(0.05) and qd[0] == pytest.approx(math.sqrt(0.2))
    # quintic: T = max(15/8 D / v, sqrt(10/sqrt(3) D / a))
    assert plan_joint_trajectory([0.0], [2.0], 1.0, 100.0, "quintic").duration == pytest.approx(15 / 8 * 2)
    slow = plan_joint_trajectory([0.0], [1.0], 1.0, 2.0, min_duration=3.0)
    assert slow.duration == pytest.approx(3.0)
    assert slow.sample(3.0)[0][0] == pytest.approx(1.0)
    assert plan_joint_trajectory([0.5], [0.5], 1.0, 1.0).duration == 0.0
    with pytest.raises(ValueError):
        plan_joint_trajectory([0.0], [1.0], 0.0, 1.0)


def test_waypoints_stop_at_each():
    traj = plan_through([[0.0], [1.0], [0.0]], 1.0, 2.0)
    assert traj.duration == pytest.approx(3.0)
    q, qd, _ = traj.sample(1.5)
    assert q[0] == pytest.approx(1.0) and qd[0] == pytest.approx(0.0)
    assert traj.sample(10.0)[0][0] == pytest.approx(0.0)


def test_cartesian_approach_and_retreat_follow_the_line():
    chain = arm_chain(load_robot(), "left")
    solver = NewtonRaphsonIK(chain)
    q_grasp = np.array([-0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 0.0])   # course prepare pose, gripper facing forward
    grasp = chain.fk(q_grasp)
    path = approach(solver, grasp, 0.10, seed=q_grasp, step=0.01)
    assert path.success, path.reason
    assert len(path.joint_path) == 11
    axis = gripper_axis(grasp)
    start = grasp[:3, 3] - 0.10 * axis
    for q, pose in zip(path.joint_path, path.poses):
        reached = chain.fk(q)
        np.testing.assert_allclose(reached[:3, 3], pose[:3, 3], atol=1e-4)
        offset = reached[:3, 3] - start
        assert np.linalg.norm(offset - (offset @ axis) * axis) < 1e-4          # on the line
        np.testing.assert_allclose(gripper_axis(reached), axis, atol=2e-3)      # orientation kept
    steps = np.max(np.abs(np.diff(np.array(path.joint_path), axis=0)), axis=1)
    assert np.all(steps < 0.3)
    up = retreat(solver, grasp, 0.05, seed=q_grasp, direction=[0, 0, 1])
    assert up.success
    np.testing.assert_allclose(chain.fk(up.joint_path[-1])[:3, 3], grasp[:3, 3] + [0, 0, 0.05], atol=1e-4)


def test_cartesian_line_reports_unreachable_waypoint():
    chain = arm_chain(load_robot(), "left")
    solver = NewtonRaphsonIK(chain)
    q = np.array([-0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 0.0])
    path = retreat(solver, chain.fk(q), 1.0, seed=q, direction=[1, 0, 0])
    assert not path.success
    assert "waypoint" in path.reason and ("unreachable" in path.reason or "not reached" in path.reason)
    assert 0 < len(path.joint_path) < 101
