"""PID torque control: convergence on a simulated joint, anti-windup, saturation, gains file, tracking error."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.skills.joint_load import gravity_torques, rigid_joint_load
from servicebot.skills.kinematics import GROUPS, load_robot
from servicebot.skills.pid import (
    DEFAULT_GAINS, JointPID, PendulumJoint, PIDGains, TrackingError, design_gains, load_gains, step_response)

DT = 1.0 / 240.0


def _pendulum(q=0.0):
    # 1 kg at 0.3 m, inertia m l^2 = 0.09, damping 0.05: hanging at q = 0, horizontal at pi/2.
    return PendulumJoint(inertia=0.09, damping=0.05, mass=1.0, com_distance=0.3, q=q)


def test_pid_converges_on_pendulum_with_gravity_feedforward():
    plant = _pendulum()
    gains = design_gains(0.09, DT, 20.0, damping=0.05, i_limit=5.0)
    pid = JointPID(["j"], {"j": gains}, [10.0], DT)
    response = step_response(pid, plant, math.pi / 2, duration=3.0, feedforward=plant.gravity_torque)
    assert response.steady_state_error < 1e-3
    assert response.overshoot < 0.10
    assert response.settling_time < 1.0
    assert plant.q == pytest.approx(math.pi / 2, abs=1e-3)


def test_integral_removes_gravity_offset_without_feedforward():
    # Without feed-forward the pendulum held horizontal needs m g l = 2.94 N m from the integral.
    plant = _pendulum(q=math.pi / 2)
    gains = PIDGains(kp=10.0, ki=20.0, kd=0.8, i_limit=5.0)
    pd_only = JointPID(["j"], {"j": PIDGains(10.0, 0.0, 0.8, 5.0)}, [10.0], DT)
    with_i = JointPID(["j"], {"j": gains}, [10.0], DT)
    pd_response = step_response(pd_only, _pendulum(q=math.pi / 2), math.pi / 2, duration=4.0)
    pid_response = step_response(with_i, plant, math.pi / 2, duration=6.0)
    # PD sags by about m g l / Kp = 0.294 rad (a little less: sin(q) shrinks as it sags)
    assert 0.2 < pd_response.steady_state_error < 0.3
    assert pid_response.steady_state_error < 2e-3
    assert with_i.integral_term[0] == pytest.approx(9.81 * 0.3, rel=0.01)


def test_anti_windup_bounds_the_integral():
    # A joint blocked far from its set point: the integral term never exceeds i_limit and the output
    # never exceeds the effort limit.
    pid = JointPID(["j"], {"j": PIDGains(kp=5.0, ki=50.0, kd=0.0, i_limit=1.5)}, [4.0], DT, integral_zone=None)
    for _ in range(2000):
        tau = pid.update([1.0], [0.0])
        assert abs(tau[0]) <= 4.0
        assert abs(pid.integral_term[0]) <= 1.5 + 1e-12
    assert pid.saturated[0]
    # Without clamping the integral would have reached Ki * e * t = 50 * 1 * 8.3 s; it did not wind up, so
    # once the joint reaches the set point the integral pushes at most i_limit.
    tau = pid.update([1.0], [1.0])
    assert abs(tau[0]) <= 1.5 + 1e-12


def test_integral_separation_keeps_steps_from_charging_the_integral():
    plant = _pendulum()
    gains = design_gains(0.09, DT, 20.0, damping=0.05, i_limit=5.0)
    zoned = step_response(JointPID(["j"], {"j": gains}, [10.0], DT), _pendulum(), 1.0, 3.0,
                          feedforward=plant.gravity_torque)
    plain = step_response(JointPID(["j"], {"j": gains}, [10.0], DT, integral_zone=None), _pendulum(), 1.0, 3.0,
                          feedforward=plant.gravity_torque)
    assert zoned.overshoot < plain.overshoot
    assert zoned.settling_time <= plain.settling_time


def test_course_derivative_on_error_differences():
    pid = JointPID(["j"], {"j": PIDGains(kp=2.0, ki=0.0, kd=0.5, i_limit=1.0)}, [100.0], 0.1)
    assert pid.update([1.0], [0.0])[0] == pytest.approx(2.0)               # first step: no derivative
    assert pid.update([1.0], [0.5])[0] == pytest.approx(2.0 * 0.5 + 0.5 * (0.5 - 1.0) / 0.1)
    # with a measured velocity the derivative is -Kd qd (no kick on set-point changes)
    assert pid.update([3.0], [0.5], qd=[1.0])[0] == pytest.approx(2.0 * 2.5 - 0.5)
    with pytest.raises(KeyError, match="no PID gains"):
        JointPID(["x"], {}, [1.0], 0.1)


def test_tracking_error_rms_and_max():
    track = TrackingError(["a", "b"])
    track.add([1.0, 0.0], [0.0, 0.0])
    track.add([1.0, 0.0], [1.0, 0.5])
    np.testing.assert_allclose(track.rms, [math.sqrt(0.5), math.sqrt(0.125)])
    np.testing.assert_allclose(track.max_abs, [1.0, 0.5])
    assert track.summary()["a"]["max"] == 1.0


def test_gains_file_covers_arms_and_head():
    gains = load_gains(DEFAULT_GAINS)
    for group in ("left_arm", "right_arm", "head"):
        for name in GROUPS[group]:
            g = gains[name]
            assert g.kp > 0 and g.ki >= 0 and g.kd >= 0 and g.i_limit > 0


@pytest.mark.parametrize("pose", [[-0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 0.0], [0.0] * 7, [0.5, 1.2, -1.0, 0.3, 1.5, -1.0, 2.0]])
def test_gains_from_file_settle_every_arm_joint_under_gravity(pose):
    # prepare pose, hanging straight down (la_3 then carries 1/50 of its prepare-pose inertia), and another
    tree = load_robot()
    gains = load_gains()
    pose = dict(zip(GROUPS["left_arm"], pose))
    for name in GROUPS["left_arm"]:
        load = rigid_joint_load(tree, name, pose)
        plant = PendulumJoint(load.inertia, load.damping, q=pose[name], gravity_function=load.gravity_torque)
        pid = JointPID([name], gains, [load.effort], DT)
        response = step_response(pid, plant, pose[name] + 0.2, 2.0, feedforward=load.gravity_torque,
                                 inertia=[load.inertia])
        assert response.overshoot <= 0.10, name
        assert response.settling_time <= 1.0, name
        assert response.steady_state_error <= 0.005, name


def test_inertia_caps_keep_a_light_joint_stable():
    # la_3 with the arm hanging: inertia 0.00116 kg m^2, while its gains were designed for 0.064. Uncapped,
    # Kd dt / I = 3.145 / 240 / 0.00116 > 2: the sampled loop diverges into a limit cycle at the effort limit.
    tree = load_robot()
    gains = load_gains()["la_3"]
    load = rigid_joint_load(tree, "la_3", {})
    assert load.inertia < 0.002 and gains.kd * DT / load.inertia > 2
    uncapped = PIDGains(gains.kp, gains.ki, gains.kd, gains.i_limit)
    wild = step_response(JointPID(["la_3"], {"la_3": uncapped}, [6.0], DT),
                         PendulumJoint(load.inertia, load.damping), 0.2, 2.0)
    assert wild.settling_time == math.inf and wild.steady_state_error > 0.02 and wild.overshoot > 0.2
    # With the inertia from the caller: capped gains, fast and exact.
    calm = step_response(JointPID(["la_3"], {"la_3": gains}, [6.0], DT),
                         PendulumJoint(load.inertia, load.damping), 0.2, 2.0, inertia=[load.inertia])
    assert calm.overshoot < 0.10 and calm.steady_state_error < 0.005 and calm.settling_time < 1.0
    # Without it: the file's min_inertia fallback is stable and never oscillates, but slow.
    slow = step_response(JointPID(["la_3"], {"la_3": gains}, [6.0], DT),
                         PendulumJoint(load.inertia, load.damping), 0.2, 2.0)
    assert slow.overshoot < 0.10
    assert np.all(np.diff(slow.positions) >= -1e-12)       # monotone: no limit cycle
    assert slow.positions[-1] > 0.1


def test_gravity_torques_are_the_gradient_of_potential_energy():
    tree = load_robot()
    names = list(GROUPS["left_arm"])
    q = dict(zip(names, [-0.6, 0.3, 0.2, 1.8, -0.4, 0.6, 0.1]))

    def potential(values):
        poses = tree.all_link_poses(values)
        return sum(9.81 * i.mass * (poses[k][:3, :3] @ i.com + poses[k][:3, 3])[2] for k, i in tree.inertials.items())

    h = 1e-6
    numeric = [(potential({**q, n: q[n] + h}) - potential({**q, n: q[n] - h})) / (2 * h) for n in names]
    np.testing.assert_allclose(gravity_torques(tree, q, names), numeric, atol=1e-6)
    # arm hanging straight down: no joint needs torque
    np.testing.assert_allclose(gravity_torques(tree, {}, names), 0.0, atol=1e-12)
    # the rigid 1-DoF model agrees with the full computation when its own joint moves
    load = rigid_joint_load(tree, "la_4", q)
    for angle in (0.5, 1.8, 2.4):
        assert load.gravity_torque(angle) == pytest.approx(gravity_torques(tree, {**q, "la_4": angle}, ["la_4"])[0],
                                                           abs=1e-9)
