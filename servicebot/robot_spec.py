"""What the robot is, as data: its joint groups, named poses, drive limits and sensor specifications.

The simulator builds its actuators and sensors from these; the skills read them too (the laser's beams
for localization, the camera's intrinsics for perception), so each number lives in one place. Joint
geometry (origins, axes, limits) lives in the URDF, ``assets/robot/servicebot.urdf``.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

URDF = Path(__file__).resolve().parent.parent / "assets" / "robot" / "servicebot.urdf"

ARM_JOINTS = {side: [f"{side[0]}a_{i}" for i in range(1, 8)] for side in ("left", "right")}
#: The 21 degrees of freedom by group (the mimic finger joints follow their gripper and do not count).
GROUPS: dict[str, list[str]] = {
    "base": ["base_x", "base_y", "base_yaw"],
    "head": ["head_pan", "head_tilt"],
    "left_arm": ARM_JOINTS["left"],
    "right_arm": ARM_JOINTS["right"],
    "left_gripper": ["la_grip"],
    "right_gripper": ["ra_grip"],
}
MIMIC = {"la_grip": "la_grip_mimic", "ra_grip": "ra_grip_mimic"}
GRIPPER_JOINT = {"left": "la_grip", "right": "ra_grip"}

#: Course "prepare" pose (robot.md) and the arms hanging at rest, per arm.
PREPARE_POSE = {"left": [-0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 0.0], "right": [-0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 0.0]}
REST_POSE = {"left": [0.0, 0.1, 0.0, 0.3, 0.0, 0.3, 0.0], "right": [0.0, -0.1, 0.0, 0.3, 0.0, 0.3, 0.0]}
GRIPPER_OPEN = 0.7
GRIPPER_CLOSED = -0.3


@dataclass(frozen=True)
class DriveLimits:
    v_max: float = 0.6  # m/s
    w_max: float = 1.5  # rad/s
    a_max: float = 1.0  # m/s^2
    alpha_max: float = 3.0  # rad/s^2
    wheel_separation: float = 0.48  # m, from the wheel origins at y = +-0.24
    wheel_radius: float = 0.06


@dataclass(frozen=True)
class LidarSpec:
    beams: int = 480
    fov: float = 2 * 2.0944  # rad, centred on the laser's x axis
    range_min: float = 0.1
    range_max: float = 10.0
    rate_hz: float = 10.0
    mount: tuple[float, float, float] = (0.17, 0.0, 0.44)  # x, y, z on base_link (the URDF's laser_joint)


@dataclass(frozen=True)
class CameraSpec:
    width: int = 640
    height: int = 480
    horizontal_fov: float = math.radians(60.0)
    near: float = 0.1
    far: float = 10.0
    depth_range: tuple[float, float] = (0.5, 3.5)  # what depth is trusted for (robot.md)
    rate_hz: float = 30.0


@dataclass(frozen=True)
class OdometrySpec:
    rate_hz: float = 50.0


DRIVE = DriveLimits()
LIDAR = LidarSpec()
CAMERA = CameraSpec()
ODOMETRY = OdometrySpec()


def sensors_summary() -> dict:
    """The sensor specifications as plain data (for `servicebot info`)."""
    lidar = asdict(LIDAR)
    lidar["fov_deg"] = round(math.degrees(LIDAR.fov), 1)
    camera = asdict(CAMERA)
    camera["horizontal_fov_deg"] = round(math.degrees(CAMERA.horizontal_fov), 1)
    f = (CAMERA.width / 2) / math.tan(CAMERA.horizontal_fov / 2)
    camera["intrinsics"] = {"fx": round(f, 3), "fy": round(f, 3), "cx": CAMERA.width / 2, "cy": CAMERA.height / 2}
    return {
        "lidar": {"type": "2d laser", "frame": "laser_link", **lidar},
        "rgbd_camera": {"type": "rgb-d", "frame": "camera_optical_frame", **camera},
        "odometry": {"type": "wheel encoders", **asdict(ODOMETRY),
                     "wheel_separation": DRIVE.wheel_separation, "wheel_radius": DRIVE.wheel_radius},
        "joint_states": {"type": "joint positions, velocities, efforts", "rate_hz": LIDAR.rate_hz},
    }
