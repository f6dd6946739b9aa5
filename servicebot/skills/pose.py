"""Planar poses and pose estimates shared by the localizers, planners and controllers.

A pose is ``(x, y, theta)`` in the map frame (metres, radians, counter-clockwise from +x). Estimators
(the particle filter, the EKF) return a :class:`PoseEstimate`: the mean pose and its 3 x 3 covariance, so
the navigation loop can use either one without knowing which produced it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def wrap_angle(angle):
    """Wrap angles (scalar or array) to (-pi, pi]."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


@dataclass(frozen=True)
class Pose2D:
    x: float
    y: float
    theta: float

    @classmethod
    def of(cls, pose) -> "Pose2D":
        """Accept a Pose2D, a PoseEstimate or any (x, y, theta) sequence."""
        if isinstance(pose, Pose2D):
            return pose
        if isinstance(pose, PoseEstimate):
            return pose.pose
        x, y, theta = (float(v) for v in pose)
        return cls(x, y, theta)

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])

    def distance_to(self, other) -> float:
        other = Pose2D.of(other)
        return math.hypot(other.x - self.x, other.y - self.y)


@dataclass
class PoseEstimate:
    """Mean pose and covariance (order x, y, theta); ``theta`` of the mean is wrapped to (-pi, pi]."""

    mean: np.ndarray
    covariance: np.ndarray = field(default_factory=lambda: np.eye(3) * 1e-6)

    @property
    def pose(self) -> Pose2D:
        return Pose2D(float(self.mean[0]), float(self.mean[1]), float(self.mean[2]))

    @property
    def position_std(self) -> float:
        """Root of the trace of the position covariance: one number for 'how sure in metres'."""
        return float(math.sqrt(max(self.covariance[0, 0] + self.covariance[1, 1], 0.0)))

    @property
    def heading_std(self) -> float:
        return float(math.sqrt(max(self.covariance[2, 2], 0.0)))

    def error_to(self, truth) -> tuple[float, float]:
        """(position error in m, absolute heading error in rad) against a true pose."""
        truth = Pose2D.of(truth)
        return (math.hypot(self.mean[0] - truth.x, self.mean[1] - truth.y),
                abs(wrap_angle(self.mean[2] - truth.theta)))
