"""Pinhole camera model shared by the simulator (which renders) and perception (which back-projects).

Frames follow the ROS optical convention: z forward (depth), x right, y down in the image.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraIntrinsics:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    near: float = 0.05  # clipping planes of the renderer, metres
    far: float = 10.0

    @classmethod
    def from_fov(cls, width: int, height: int, horizontal_fov: float, near: float = 0.05,
                 far: float = 10.0) -> "CameraIntrinsics":
        """Square pixels, principal point at the image centre, horizontal field of view in radians."""
        f = (width / 2) / math.tan(horizontal_fov / 2)
        return cls(width, height, f, f, width / 2, height / 2, near, far)

    @property
    def vertical_fov(self) -> float:
        return 2 * math.atan((self.height / 2) / self.fy)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    def project(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) optical-frame points -> (N, 2) pixel (u, v)."""
        p = np.asarray(points, dtype=float)
        return np.stack([self.fx * p[:, 0] / p[:, 2] + self.cx, self.fy * p[:, 1] / p[:, 2] + self.cy], axis=1)

    def backproject(self, depth: np.ndarray) -> np.ndarray:
        """Depth image (H, W) in metres along the optical axis -> (H, W, 3) points in the optical frame.

        Pixel centres are at integer + 0.5; invalid depth (0, NaN, inf) gives NaN points.
        """
        h, w = depth.shape
        u = np.arange(w) + 0.5
        v = np.arange(h) + 0.5
        z = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan).astype(np.float32)
        x = (u[None, :] - self.cx) / self.fx * z
        y = (v[:, None] - self.cy) / self.fy * z
        return np.stack([x, y, z], axis=-1)
