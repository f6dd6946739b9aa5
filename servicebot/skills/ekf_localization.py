"""Extended Kalman filter localization with point landmarks (range and bearing).

State ``mu = (x, y, theta)`` with covariance ``Sigma``. Motion from the commanded (v, w) over dt:

    x' = x + v dt cos(theta),  y' = y + v dt sin(theta),  theta' = theta + w dt

linearised with ``F = d f / d state`` and process noise ``Q = V M V^T`` (M the variance of v and w,
V = d f / d(v, w)). A landmark at (lx, ly) is seen at

    r = sqrt(dx^2 + dy^2),  phi = atan2(dy, dx) - theta,   (dx, dy) = (lx - x, ly - y)

with ``H = [[-dx/r, -dy/r, 0], [dy/r^2, -dx/r^2, -1]]`` and measurement noise ``R = diag(sr^2, sphi^2)``.
Each observation is fused in turn (innovation with the bearing wrapped to (-pi, pi]). Landmarks are
identified by index; :func:`associate` finds the index of unlabelled observations by the nearest
predicted observation. :func:`house_landmarks` takes furniture corners from the house file.
"""
from __future__ import annotations

import math

import numpy as np

from servicebot.skills.pose import PoseEstimate, wrap_angle


class EKFLocalizer:
    def __init__(self, initial: PoseEstimate, landmarks: np.ndarray, v_std: float = 0.05, w_std: float = 0.05,
                 range_std: float = 0.05, bearing_std: float = math.radians(2.0)):
        self.mu = np.asarray(initial.mean, dtype=float).copy()
        self.sigma = np.asarray(initial.covariance, dtype=float).copy()
        self.landmarks = np.asarray(landmarks, dtype=float).reshape(-1, 2)
        self.motion_var = np.diag([v_std ** 2, w_std ** 2])
        self.R = np.diag([range_std ** 2, bearing_std ** 2])

    def predict(self, v: float, w: float, dt: float) -> PoseEstimate:
        theta = self.mu[2]
        c, s = math.cos(theta), math.sin(theta)
        F = np.array([[1.0, 0.0, -v * dt * s], [0.0, 1.0, v * dt * c], [0.0, 0.0, 1.0]])
        V = np.array([[dt * c, 0.0], [dt * s, 0.0], [0.0, dt]])
        self.mu = self.mu + np.array([v * dt * c, v * dt * s, w * dt])
        self.mu[2] = wrap_angle(self.mu[2])
        self.sigma = F @ self.sigma @ F.T + V @ self.motion_var @ V.T + np.eye(3) * 1e-9
        return self.estimate()

    def expected(self, mu: np.ndarray, landmark: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Predicted (range, bearing) of a landmark and the Jacobian H at state ``mu``."""
        dx, dy = landmark[0] - mu[0], landmark[1] - mu[1]
        q = dx * dx + dy * dy
        r = math.sqrt(q)
        z = np.array([r, wrap_angle(math.atan2(dy, dx) - mu[2])])
        H = np.array([[-dx / r, -dy / r, 0.0], [dy / q, -dx / q, -1.0]])
        return z, H

    def update(self, observations) -> PoseEstimate:
        """Fuse observations: rows (landmark_index, range, bearing)."""
        for index, r, phi in np.atleast_2d(np.asarray(observations, dtype=float)):
            z_hat, H = self.expected(self.mu, self.landmarks[int(index)])
            innovation = np.array([r - z_hat[0], wrap_angle(phi - z_hat[1])])
            S = H @ self.sigma @ H.T + self.R
            K = self.sigma @ H.T @ np.linalg.inv(S)
            self.mu = self.mu + K @ innovation
            self.mu[2] = wrap_angle(self.mu[2])
            self.sigma = (np.eye(3) - K @ H) @ self.sigma
            self.sigma = (self.sigma + self.sigma.T) / 2
        return self.estimate()

    def estimate(self) -> PoseEstimate:
        return PoseEstimate(self.mu.copy(), self.sigma.copy())


def observe(pose, landmarks: np.ndarray, max_range: float = 6.0, fov: float = math.pi,
            range_std: float = 0.0, bearing_std: float = 0.0,
            rng: np.random.Generator | int | None = None) -> np.ndarray:
    """Simulated observations (index, range, bearing) of the landmarks within range and field of view."""
    rng = np.random.default_rng(rng)
    landmarks = np.asarray(landmarks, dtype=float).reshape(-1, 2)
    d = landmarks - np.asarray(pose[:2], dtype=float)
    r = np.hypot(d[:, 0], d[:, 1])
    phi = wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - pose[2])
    seen = np.flatnonzero((r < max_range) & (np.abs(phi) <= fov / 2))
    noisy_r = r[seen] + rng.normal(0, range_std, len(seen)) if range_std else r[seen]
    noisy_phi = wrap_angle(phi[seen] + rng.normal(0, bearing_std, len(seen))) if bearing_std else phi[seen]
    return np.column_stack([seen, noisy_r, noisy_phi]) if len(seen) else np.zeros((0, 3))


def associate(estimate: PoseEstimate, landmarks: np.ndarray, ranges: np.ndarray, bearings: np.ndarray,
              gate: float = 0.5) -> np.ndarray:
    """Label unlabelled (range, bearing) pairs with the landmark whose predicted point is nearest.

    Returns rows (index, range, bearing) for the observations within ``gate`` metres of a landmark.
    """
    mu = estimate.mean
    points = np.column_stack([mu[0] + ranges * np.cos(mu[2] + bearings), mu[1] + ranges * np.sin(mu[2] + bearings)])
    d = np.linalg.norm(points[:, None, :] - np.asarray(landmarks)[None, :, :], axis=2)
    nearest = d.argmin(axis=1)
    ok = d[np.arange(len(points)), nearest] < gate
    return np.column_stack([nearest[ok], ranges[ok], bearings[ok]])


def house_landmarks(house) -> np.ndarray:
    """Corners of the house's static furniture as landmarks (K, 2)."""
    boxes = [f.box for f in house.furniture if not f.movable]
    return np.concatenate([b.corners() for b in boxes]) if boxes else np.zeros((0, 2))
