import numpy as np

from servicebot.skills.potential_fields import (PotentialFieldConfig, PotentialFieldNavigator, forces,
                                                next_point)

ANGLES = np.linspace(-2.0944, 2.0944, 241)
CONFIG = PotentialFieldConfig(zeta=1.5, eta=5.0, d0=1.0, eps=0.1, sensor_offset=0.0)


def wall_scan(pose, wall_x: float) -> np.ndarray:
    """Ranges of a laser at ``pose`` to an infinite wall x = wall_x (10 m where it does not hit)."""
    heading = pose[2] + ANGLES
    with np.errstate(divide="ignore"):
        r = (wall_x - pose[0]) / np.cos(heading)
    return np.where((r > 0) & (r < 10), r, 10.0)


def test_without_obstacles_the_step_goes_straight_to_the_goal():
    empty = np.full(ANGLES.shape, 10.0)
    attractive, repulsive = forces((0, 0, 0), (3, 4), empty, ANGLES, CONFIG)
    assert np.allclose(attractive, [-0.9, -1.2])  # zeta * unit vector away from the goal
    assert np.allclose(repulsive, 0)
    assert np.allclose(next_point((0, 0, 0), (3, 4), empty, ANGLES, CONFIG), [0.09, 0.12])


def test_a_close_obstacle_repels():
    scan = wall_scan((0, 0, 0), 0.5)
    _, repulsive = forces((0, 0, 0), (0, 3), scan, ANGLES, CONFIG)
    assert repulsive[0] > 0 and abs(repulsive[1]) < 1e-6  # gradient towards the wall
    step = next_point((0, 0, 0), (0, 3), scan, ANGLES, CONFIG)
    assert step[0] < 0  # ... so the step moves away from it
    far = wall_scan((0, 0, 0), 1.5)
    assert np.allclose(forces((0, 0, 0), (0, 3), far, ANGLES, CONFIG)[1], 0)  # beyond d0: no force


def test_stuck_in_front_of_a_wall_is_detected():
    navigator = PotentialFieldNavigator((3.0, 0.0), PotentialFieldConfig(**{**CONFIG.__dict__, "stuck_steps": 20}))
    pose = np.array([0.0, 0.0, 0.0])
    stuck_at = None
    for k in range(200):
        step = navigator.step(pose, wall_scan(pose, 1.0), ANGLES)
        if step.stuck:
            stuck_at = k
            break
        move = step.target - pose[:2]
        pose[:2] += move * min(1.0, 0.05 / max(np.linalg.norm(move), 1e-9))
    assert stuck_at is not None
    assert 0.0 < pose[0] < 0.9  # it stopped short of the wall, where the forces balance


def test_free_progress_is_not_stuck():
    navigator = PotentialFieldNavigator((3.0, 0.0), CONFIG)
    pose = np.array([0.0, 0.0, 0.0])
    empty = np.full(ANGLES.shape, 10.0)
    for _ in range(100):
        step = navigator.step(pose, empty, ANGLES)
        assert not step.stuck
        if step.arrived:
            break
        pose[:2] = step.target
    assert step.arrived
