import math

import numpy as np

from servicebot.house import load_house
from servicebot.skills.ekf_localization import EKFLocalizer, associate, house_landmarks, observe
from servicebot.skills.pose import PoseEstimate, wrap_angle

LANDMARKS = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0], [2.0, 1.5], [1.0, 2.5]])


def test_motion_model_known_answer():
    ekf = EKFLocalizer(PoseEstimate(np.zeros(3), np.eye(3) * 1e-4), LANDMARKS)
    estimate = ekf.predict(1.0, 0.0, 1.0)
    assert np.allclose(estimate.mean, [1.0, 0.0, 0.0])
    ekf.predict(0.0, math.pi / 2, 1.0)
    ekf.predict(1.0, 0.0, 1.0)
    assert np.allclose(ekf.mu, [1.0, 1.0, math.pi / 2])
    assert ekf.sigma[1, 1] > 1e-4  # uncertainty grows while driving blind


def test_observation_jacobian_matches_finite_differences():
    ekf = EKFLocalizer(PoseEstimate(np.zeros(3)), LANDMARKS)
    mu = np.array([1.2, 0.7, 0.4])
    _, H = ekf.expected(mu, LANDMARKS[2])
    numeric = np.zeros((2, 3))
    for i in range(3):
        d = np.zeros(3)
        d[i] = 1e-6
        plus, _ = ekf.expected(mu + d, LANDMARKS[2])
        minus, _ = ekf.expected(mu - d, LANDMARKS[2])
        numeric[:, i] = [(plus[0] - minus[0]) / 2e-6, wrap_angle(plus[1] - minus[1]) / 2e-6]
    assert np.allclose(H, numeric, atol=1e-6)


def test_ekf_tracks_a_circle_better_than_dead_reckoning():
    rng = np.random.default_rng(0)
    truth = np.array([2.0, 0.5, 0.0])
    ekf = EKFLocalizer(PoseEstimate(truth.copy(), np.diag([0.01, 0.01, 0.01])), LANDMARKS,
                       v_std=0.05, w_std=0.05, range_std=0.03, bearing_std=math.radians(2))
    dead = truth.copy()
    dt, v, w = 0.1, 0.4, 0.4
    errors = []
    for k in range(300):
        truth = truth + [v * dt * math.cos(truth[2]), v * dt * math.sin(truth[2]), w * dt]
        v_meas, w_meas = v + rng.normal(0, 0.05) + 0.03, w + rng.normal(0, 0.05) + 0.02  # biased odometry
        dead = dead + [v_meas * dt * math.cos(dead[2]), v_meas * dt * math.sin(dead[2]), w_meas * dt]
        ekf.predict(v_meas, w_meas, dt)
        estimate = ekf.update(observe(truth, LANDMARKS, 5.0, math.pi, 0.03, math.radians(2), rng))
        errors.append(estimate.error_to(truth)[0])
    dead_error = math.hypot(dead[0] - truth[0], dead[1] - truth[1])
    assert max(errors[-100:]) < 0.1
    assert dead_error > 3 * max(errors[-100:])


def test_update_shrinks_the_covariance():
    ekf = EKFLocalizer(PoseEstimate(np.array([1.0, 1.0, 0.0]), np.eye(3) * 0.1), LANDMARKS)
    before = np.trace(ekf.sigma)
    ekf.update(observe((1.0, 1.0, 0.0), LANDMARKS, 10.0, 2 * math.pi))
    assert np.trace(ekf.sigma) < 0.1 * before
    assert np.allclose(ekf.mu, [1.0, 1.0, 0.0], atol=1e-9)  # perfect observations of the true pose


def test_association_and_house_landmarks():
    pose = np.array([1.0, 1.0, 0.3])
    obs = observe(pose, LANDMARKS, 10.0, 2 * math.pi)
    labelled = associate(PoseEstimate(pose + [0.05, -0.05, 0.0]), LANDMARKS, obs[:, 1], obs[:, 2])
    assert np.array_equal(labelled[:, 0], obs[:, 0])
    corners = house_landmarks(load_house())
    assert corners.shape[1] == 2 and len(corners) % 4 == 0 and len(corners) >= 40
