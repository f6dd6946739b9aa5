import math

import numpy as np
import pytest

from servicebot.skills.position_control import (ACCELERATE, CRUISE, DECELERATE, DONE, TURN, ControllerConfig,
                                                PositionController, control_law)


def test_control_law_signs_and_limits():
    v, w = control_law((0, 0, 0), (2, 0), v_max=0.5, w_max=0.8)
    assert v == pytest.approx(0.5) and w == pytest.approx(0.0)
    assert control_law((0, 0, 0), (1, 1))[1] > 0  # target on the left: turn counter-clockwise
    assert control_law((0, 0, 0), (1, -1))[1] < 0
    v_behind, w_behind = control_law((0, 0, 0), (-1, 0.01), v_max=0.5, w_max=0.8)
    assert v_behind < 1e-3 and w_behind == pytest.approx(0.8, abs=1e-3)
    rng = np.random.default_rng(0)
    for target in rng.uniform(-5, 5, (200, 2)):
        v, w = control_law((0.3, -0.2, 1.0), target, v_max=0.6, w_max=0.9)
        assert 0 <= v <= 0.6 and abs(w) <= 0.9


def test_heading_error_is_wrapped():
    # Facing about -171 deg, target at -169 deg: a small left turn (unwrapped, -354 deg, it would spin right).
    _, w = control_law((0, 0, -math.pi + 0.1), (-1, -0.2), v_max=0.5, w_max=0.8, alpha=0.6, beta=0.3)
    error = math.atan(0.2) - 0.1
    assert w == pytest.approx(0.8 * (2 / (1 + math.exp(-error / 0.3)) - 1))
    assert 0 < w < 0.2
    # Facing 175 deg, the same target is 16 deg to the left, not 344 deg to the right.
    _, w = control_law((0, 0, math.pi - 0.05), (-1, -0.2), v_max=0.5, w_max=0.8, alpha=0.6, beta=0.3)
    assert w == pytest.approx(0.8 * (2 / (1 + math.exp(-(math.atan(0.2) + 0.05) / 0.3)) - 1))


def simulate(controller: PositionController, pose, dt: float = 0.05, steps: int = 3000):
    pose = np.array(pose, dtype=float)
    states, speeds = [], []
    for _ in range(steps):
        v, w = controller.step(pose, dt)
        states.append(controller.state)
        speeds.append(v)
        pose += [v * dt * math.cos(pose[2]), v * dt * math.sin(pose[2]), w * dt]
        if controller.done:
            break
    return pose, states, speeds


def test_controller_follows_waypoints_and_ends_with_the_goal_heading():
    config = ControllerConfig(v_max=0.5, w_max=0.8, epsilon=0.05, heading_tolerance=math.radians(2))
    waypoints = np.array([[1.0, 0.0], [2.0, 1.0], [3.0, 1.0], [4.0, 0.0]])
    controller = PositionController(waypoints, goal_heading=math.pi / 2, config=config)
    pose, states, speeds = simulate(controller, (0.0, 0.0, 0.0))
    assert controller.done
    assert math.hypot(pose[0] - 4.0, pose[1]) < 0.06
    assert abs((pose[2] - math.pi / 2 + math.pi) % (2 * math.pi) - math.pi) < math.radians(2.5)
    order = [s for i, s in enumerate(states) if i == 0 or states[i - 1] != s]
    assert order[0] == ACCELERATE and CRUISE in order and DECELERATE in order
    assert order[-2:] == [TURN, DONE]
    assert max(speeds) <= 0.5 + 1e-12
    assert speeds[0] <= config.acceleration * 0.05 + 1e-12  # starts from rest
    assert controller.step(pose, 0.05) == (0.0, 0.0)


def test_goal_closer_than_the_deceleration_radius_is_still_reached():
    controller = PositionController(np.array([[0.3, 0.0]]), None)
    pose, _, _ = simulate(controller, (0.0, 0.0, 0.0))
    assert controller.done and abs(pose[0] - 0.3) < 0.06
