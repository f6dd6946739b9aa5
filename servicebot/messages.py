"""What flows between the simulator and the skills: sensor readings in, commands out.

These small dataclasses are the only thing the skills see of the simulator (the role ROS messages play
on a real robot). Every reading carries the sim time it was taken at, in seconds.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from servicebot.skills.camera import CameraIntrinsics


@dataclass
class LaserScan:
    """A planar laser scan in the laser's frame (x forward, angles counter-clockwise)."""

    stamp: float
    angles: np.ndarray  # (N,) radians
    ranges: np.ndarray  # (N,) metres; range_max where nothing was hit
    range_min: float
    range_max: float
    mount: tuple[float, float, float]  # laser pose (x, y, yaw) in base_link

    def points(self) -> np.ndarray:
        """(M, 2) hit points in base_link, beams at range_max dropped."""
        hit = self.ranges < self.range_max
        r, a = self.ranges[hit], self.angles[hit] + self.mount[2]
        return np.stack([self.mount[0] + r * np.cos(a), self.mount[1] + r * np.sin(a)], axis=1)


@dataclass
class RGBDImage:
    """One frame of the head camera: colour, metric depth along the optical axis, and where the camera was."""

    stamp: float
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres; 0 where nothing is within range
    intrinsics: CameraIntrinsics
    base_from_camera: np.ndarray  # 4x4, optical frame -> base_link, from the robot's own joint states

    @property
    def bgr(self) -> np.ndarray:
        return np.ascontiguousarray(self.rgb[..., ::-1])

    def point_cloud(self, frame: str = "camera") -> np.ndarray:
        """(H, W, 3) points in the optical ('camera') or 'base' frame; NaN where depth is invalid."""
        points = self.intrinsics.backproject(self.depth)
        if frame == "camera":
            return points
        if frame != "base":
            raise ValueError(f"unknown frame '{frame}'; use 'camera' or 'base'")
        rot, trans = self.base_from_camera[:3, :3], self.base_from_camera[:3, 3]
        return points @ rot.T.astype(np.float32) + trans.astype(np.float32)


@dataclass
class Odometry:
    """The base pose integrated from the wheel encoders, in the odometry frame.

    The odometry frame is laid on the map at the start pose the robot is told (the house file's start),
    so it equals the map frame until wheel errors and any start-pose error accumulate.
    """

    stamp: float
    pose: np.ndarray  # (3,) x, y, yaw
    velocity: np.ndarray  # (2,) v, w measured
    distance: float  # total path length travelled (for drift bounds)


@dataclass
class JointState:
    stamp: float
    names: list[str]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray  # applied motor torque / force

    def as_dict(self) -> dict[str, float]:
        return dict(zip(self.names, self.position.tolist()))


@dataclass
class Collision:
    """The robot touched something it should not (a wall or furniture)."""

    stamp: float
    robot_link: str
    other: str  # e.g. 'wall', 'furniture:desk'
    position: tuple[float, float, float]
    normal_force: float


@dataclass
class SensorNoise:
    """Noise of the simulated sensors; a scenario may change it."""

    lidar_sigma: float = 0.01  # m, Gaussian per beam
    depth_sigma: float = 0.0  # m, Gaussian per pixel
    odom_translation: float = 0.01  # m: 1-sigma error of a wheel's travel after 1 m (grows with sqrt(distance))
    odom_rotation: float = 0.01  # rad: 1-sigma extra heading error after turning 1 rad
    extras: dict = field(default_factory=dict)
