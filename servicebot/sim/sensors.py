"""Simulated sensors: 2D laser, RGB-D head camera, wheel odometry.

Each sensor turns simulator state into a reading from :mod:`servicebot.messages`, adding the noise of
:class:`~servicebot.messages.SensorNoise` from its own seeded generator, so the same seed gives the same
readings.
"""
from __future__ import annotations

import math
import pkgutil

import numpy as np
import pybullet as p

from servicebot.messages import LaserScan, Odometry, RGBDImage, SensorNoise
from servicebot.robot_spec import CAMERA, LIDAR, ODOMETRY, CameraSpec, LidarSpec, OdometrySpec
from servicebot.skills.camera import CameraIntrinsics

#: Collision group bits: the ray tests of the laser only see the world, never the robot itself.
WORLD_GROUP, ROBOT_GROUP = 1, 2


class Lidar:
    """Planar laser on ``laser_link``: rays cast with rayTestBatch against everything but the robot."""

    def __init__(self, client: int, robot, noise: SensorNoise, rng: np.random.Generator, spec: LidarSpec = LIDAR):
        self.client, self.robot, self.noise, self.rng = client, robot, noise, rng
        beams = spec.beams
        self.angles = np.linspace(-spec.fov / 2, spec.fov / 2, beams)
        self.range_min, self.range_max, self.rate_hz = spec.range_min, spec.range_max, spec.rate_hz
        mount = robot.base_from_link("laser_link")
        self.mount = (float(mount[0, 3]), float(mount[1, 3]), math.atan2(mount[1, 0], mount[0, 0]))
        self._dirs = np.stack([np.cos(self.angles), np.sin(self.angles), np.zeros(beams)], axis=1)

    #: Rays are cast in two legs: most beams indoors hit within a few metres, and a short ray costs Bullet
    #: far less broadphase traversal than a 10 m one, so only the beams that miss go on to full range.
    FIRST_LEG = 4.0

    #: Bullet casts a batch on this many threads (0: as many as it finds useful); 1.8x on 2 idle cores.
    THREADS = 0

    def _cast(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        hits = p.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=self.THREADS,
                              collisionFilterMask=WORLD_GROUP, physicsClientId=self.client)
        return np.fromiter((h[2] for h in hits), dtype=float, count=len(hits))

    def scan(self, stamp: float) -> LaserScan:
        origin, rot = self.robot.link_pose("laser_link")
        dirs = self._dirs @ rot.T
        near, split, far = self.range_min, min(self.FIRST_LEG, self.range_max), self.range_max
        ranges = np.full(len(dirs), far)
        first = self._cast(origin + dirs * near, origin + dirs * split)
        hit = first < 1.0
        ranges[hit] = near + first[hit] * (split - near)
        if split < far and not hit.all():
            rest = ~hit
            second = self._cast(origin + dirs[rest] * split, origin + dirs[rest] * far)
            ranges[np.flatnonzero(rest)[second < 1.0]] = split + second[second < 1.0] * (far - split)
            hit[np.flatnonzero(rest)[second < 1.0]] = True
        if self.noise.lidar_sigma > 0:
            ranges[hit] += self.rng.normal(0.0, self.noise.lidar_sigma, hit.sum())
        ranges = np.clip(ranges, self.range_min, self.range_max)
        ranges[~hit] = self.range_max
        return LaserScan(stamp, self.angles.copy(), ranges, self.range_min, self.range_max, self.mount)


class EglRenderer:
    """Loads PyBullet's EGL plugin (headless OpenGL) if it works here; must run before any body exists."""

    @staticmethod
    def load(client: int) -> int | None:
        loader = pkgutil.get_loader("eglRenderer")
        if loader is None:
            return None
        try:
            plugin = p.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=client)
        except p.error:
            return None
        return plugin if plugin >= 0 else None


class RGBDCamera:
    """The head camera on ``camera_link``: 640x480 colour + metric depth, 60 deg horizontal FOV."""

    def __init__(self, client: int, robot, noise: SensorNoise, rng: np.random.Generator, spec: CameraSpec = CAMERA,
                 renderer: str = "tiny", light_direction: tuple[float, float, float] = (0.4, -0.3, 1.0)):
        self.client, self.robot, self.noise, self.rng = client, robot, noise, rng
        self.spec = spec
        self.renderer_name = renderer
        self.renderer = p.ER_BULLET_HARDWARE_OPENGL if renderer == "egl" else p.ER_TINY_RENDERER
        self.light_direction = list(light_direction)
        self.set_resolution(spec.width, spec.height)

    def set_resolution(self, width: int, height: int) -> None:
        """Render at another size (same field of view); intrinsics follow."""
        near, far = self.spec.near, self.spec.far
        self.intrinsics = CameraIntrinsics.from_fov(width, height, self.spec.horizontal_fov, near, far)
        self._projection = p.computeProjectionMatrixFOV(math.degrees(self.intrinsics.vertical_fov), width / height,
                                                        near, far, physicsClientId=self.client)

    def capture(self, stamp: float, segmentation: bool = False) -> RGBDImage | tuple[RGBDImage, np.ndarray]:
        eye, rot = self.robot.link_pose("camera_link")
        # camera_link: x forward, z up (the optical frame is rotated from it).
        view = p.computeViewMatrix(eye.tolist(), (eye + rot[:, 0]).tolist(), rot[:, 2].tolist(),
                                   physicsClientId=self.client)
        k = self.intrinsics
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, rgba, zbuf, seg = p.getCameraImage(k.width, k.height, view, self._projection, renderer=self.renderer,
                                                 lightDirection=self.light_direction, shadow=0, flags=flags,
                                                 physicsClientId=self.client)
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(k.height, k.width, 4)
        zbuf = np.asarray(zbuf, dtype=np.float32).reshape(k.height, k.width)
        # OpenGL depth buffer -> metric depth along the optical axis.
        depth = (k.far * k.near / (k.far - (k.far - k.near) * zbuf)).astype(np.float32)
        if self.noise.depth_sigma > 0:
            depth += self.rng.normal(0.0, self.noise.depth_sigma, depth.shape).astype(np.float32)
        depth[zbuf >= 1.0] = 0.0
        image = RGBDImage(stamp, np.ascontiguousarray(rgba[..., :3]), depth, k,
                          self.robot.base_from_link("camera_optical_frame"))
        if segmentation:
            return image, np.asarray(seg, dtype=np.int32).reshape(k.height, k.width)
        return image


class WheelOdometry:
    """Wheel encoders of the differential drive, integrated into a pose (the classic dead reckoning).

    Each update reads how far the base truly moved, converts it to left and right wheel travel, corrupts
    each wheel with noise proportional to its travel (slip, radius error), and integrates the noisy wheel
    travel with the differential-drive equations. The error therefore grows with distance driven.
    """

    def __init__(self, robot, noise: SensorNoise, rng: np.random.Generator, spec: OdometrySpec = ODOMETRY,
                 origin: tuple[float, float, float] | None = None):
        self.robot, self.noise, self.rng = robot, noise, rng
        self.separation, self.rate_hz = robot.limits.wheel_separation, spec.rate_hz
        self._last_true = robot.base_pose()
        # The integration starts from the pose the robot is told it starts at, not from where it truly is.
        self.pose = np.array(origin, dtype=float) if origin is not None else self._last_true.copy()
        self.velocity = np.zeros(2)
        self.distance = 0.0

    def expected_drift(self, distance: float) -> float:
        """1-sigma position error after driving ``distance`` m straight: the wheels' own random walk plus the
        lateral error that the heading random walk integrates into (D * sigma_theta / sqrt(3))."""
        k = self.noise.odom_translation
        along = k * math.sqrt(distance / 2)
        sigma_theta = math.sqrt(2 * distance) * k / self.separation
        return math.hypot(along, distance * sigma_theta / math.sqrt(3))

    def update(self, stamp: float, dt: float) -> Odometry:
        true = self.robot.base_pose()
        delta = true[:2] - self._last_true[:2]
        heading = self._last_true[2]
        forward = delta[0] * math.cos(heading) + delta[1] * math.sin(heading)
        dtheta = math.atan2(math.sin(true[2] - self._last_true[2]), math.cos(true[2] - self._last_true[2]))
        self._last_true = true
        left = forward - dtheta * self.separation / 2
        right = forward + dtheta * self.separation / 2
        # Per-wheel error grows as a random walk with the distance that wheel rolled; turning adds heading error.
        k_t, k_r = self.noise.odom_translation, self.noise.odom_rotation
        if k_t > 0:
            left += self.rng.normal(0.0, k_t * math.sqrt(abs(left)))
            right += self.rng.normal(0.0, k_t * math.sqrt(abs(right)))
        turn_error = self.rng.normal(0.0, k_r * math.sqrt(abs(dtheta))) if k_r > 0 else 0.0
        ds = (left + right) / 2
        dth = (right - left) / self.separation + turn_error
        mid = self.pose[2] + dth / 2
        self.pose = self.pose + np.array([ds * math.cos(mid), ds * math.sin(mid), dth])
        self.pose[2] = math.atan2(math.sin(self.pose[2]), math.cos(self.pose[2]))
        self.velocity = np.array([ds / dt, dth / dt]) if dt > 0 else np.zeros(2)
        self.distance += abs(ds)
        return Odometry(stamp, self.pose.copy(), self.velocity.copy(), self.distance)
