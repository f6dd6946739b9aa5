"""Head look-at: pan and tilt that point the camera's optical axis at a 3D point.

Geometry (from the URDF): head_pan turns about the vertical axis, head_tilt about a horizontal axis
(0, -1, 0), so a positive tilt looks up; the camera sits ``a`` ahead of and ``d`` above the tilt axis and
looks along the tilt link's x (the optical frame's z).

Closed form. The camera has no sideways offset, so its optical axis lies in the vertical plane through the
pan axis: pan = atan2(y, x) of the point relative to the pan axis. In that plane, with the point at
horizontal distance r and height h from the tilt axis (rho = hypot(r, h), phi = atan2(h, r)), the optical
axis is the line at distance d from the tilt axis with direction (cos t, sin t); the point lies on it when
-r sin t + h cos t = d, i.e. rho sin(phi - t) = d:

    tilt = phi - asin(d / rho)

Refinement. A few Gauss-Newton steps on the aiming error (the point's x/z and y/z in the optical frame,
zero when it is on the optical axis) against the real forward kinematics absorb anything the closed form
ignores. The answer is clamped to the joint limits and reports the remaining aiming error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from servicebot.skills.kinematics import Chain, KinematicTree, invert_transform


@dataclass
class HeadCommand:
    pan: float
    tilt: float
    aim_error: float        # rad between the optical axis and the direction to the point
    within_limits: bool     # False when the limits stopped the head short of the point
    reason: str = ""


class HeadController:
    """Look-at for the chain base_link -> camera_optical_frame (joints head_pan, head_tilt)."""

    def __init__(self, tree: KinematicTree, base: str = "base_link", camera: str = "camera_optical_frame"):
        self.chain: Chain = tree.chain(base, camera)
        if len(self.chain.joint_names) != 2:
            raise ValueError(f"expected a pan-tilt chain {base} -> {camera}, got joints {self.chain.joint_names}")
        # Geometry at zero: pan axis position in the base frame, tilt axis and camera in the pan frame.
        self._pan_origin = self.chain.fixed[0][:3, 3]
        tilt_in_pan = self.chain.fixed[1]
        camera_in_tilt = self.chain.fixed[2]
        self._tilt_forward = float(tilt_in_pan[0, 3])
        self._tilt_height = float(tilt_in_pan[2, 3])
        self._camera_up = float(camera_in_tilt[2, 3])      # d: offset of the optical axis above the tilt axis

    def aim_error(self, pan: float, tilt: float, point: Sequence[float]) -> float:
        """Angle between the optical axis and the line from the camera to the point."""
        local = self._in_camera(np.array([pan, tilt]), np.asarray(point, dtype=float))
        return math.atan2(math.hypot(local[0], local[1]), local[2])

    def _in_camera(self, q: np.ndarray, point: np.ndarray) -> np.ndarray:
        return (invert_transform(self.chain.fk(q)) @ np.append(point, 1.0))[:3]

    def closed_form(self, point: Sequence[float]) -> tuple[float, float]:
        """Pan and tilt from the geometry alone (before limits)."""
        px, py, pz = np.asarray(point, dtype=float) - self._pan_origin
        pan = math.atan2(py, px)
        r = math.hypot(px, py) - self._tilt_forward
        h = pz - self._tilt_height
        rho = math.hypot(r, h)
        if rho <= abs(self._camera_up) + 1e-9:
            return pan, 0.0  # the point is inside the camera's offset circle: no tilt can see it
        tilt = math.atan2(h, r) - math.asin(self._camera_up / rho)
        return pan, tilt

    def look_at(self, point: Sequence[float], refine_steps: int = 4, tolerance: float = 1e-6) -> HeadCommand:
        """Pan and tilt that put ``point`` (base frame) on the optical axis."""
        point = np.asarray(point, dtype=float)
        q = np.array(self.closed_form(point))
        h = 1e-6
        for _ in range(refine_steps):
            local = self._in_camera(q, point)
            if local[2] <= 1e-9:
                break
            error = local[:2] / local[2]
            if np.max(np.abs(error)) < tolerance:
                break
            jac = np.empty((2, 2))
            for i in range(2):
                dq = np.zeros(2)
                dq[i] = h
                plus, minus = self._in_camera(q + dq, point), self._in_camera(q - dq, point)
                jac[:, i] = (plus[:2] / plus[2] - minus[:2] / minus[2]) / (2 * h)
            q = q - np.linalg.lstsq(jac, error, rcond=None)[0]
        clamped = self.chain.clamp(q)
        within = bool(np.allclose(clamped, q, atol=1e-9))
        err = self.aim_error(clamped[0], clamped[1], point)
        reason = ""
        if not within:
            reason = (f"point needs pan {q[0]:.3f}, tilt {q[1]:.3f} rad, outside the head limits "
                      f"pan [{self.chain.lower[0]}, {self.chain.upper[0]}], tilt [{self.chain.lower[1]}, "
                      f"{self.chain.upper[1]}]; clamped, {err:.3f} rad off")
        return HeadCommand(float(clamped[0]), float(clamped[1]), float(err), within, reason)
