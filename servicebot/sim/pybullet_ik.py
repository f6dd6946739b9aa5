"""PyBullet's own inverse kinematics on the servicebot URDF: the baseline of `servicebot bench ik`.

PyBullet's ``calculateInverseKinematics`` (damped least squares in Bullet's C++ code) runs in a private
DIRECT client. The robot is loaded with its three virtual base joints (base_x, base_y, base_yaw) made fixed,
so PyBullet solves the same 7-joint problem as our solver (base_link -> grip centre) instead of sliding the
base; everything else is the URDF on disk.

To give it a fair chance a query starts from the given seed, lets PyBullet iterate internally
(``maxNumIterations`` with ``residualThreshold``), and is repeated from its own answer up to ``rounds``
times while the error is above tolerance. Answers are clamped to the joint limits (a solution outside them
is not one) and checked with PyBullet's forward kinematics.
"""
from __future__ import annotations

import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pybullet as p

from servicebot.skills.kinematics import DEFAULT_URDF, rotation_error

BASE_JOINTS = ("base_x", "base_y", "base_yaw")


@dataclass
class PyBulletIKResult:
    q: np.ndarray
    position_error: float
    orientation_error: float
    calls: int


def _fixed_base_urdf(text: str) -> str:
    """The URDF with the virtual base joints turned into fixed joints."""
    for name in BASE_JOINTS:
        text = re.sub(rf'(<joint name="{name}" type=")[a-z]+(")', r"\1fixed\2", text)
    return text


def _matrix_to_quaternion(rotation: np.ndarray) -> list[float]:
    """3x3 rotation -> PyBullet quaternion (x, y, z, w)."""
    r = rotation
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        w, x, y, z = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        w, x, y, z = (r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        w, x, y, z = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        w, x, y, z = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s
    return [float(x), float(y), float(z), float(w)]


class PyBulletIK:
    """calculateInverseKinematics for one arm tip (e.g. la_grip_centre) of the servicebot URDF."""

    def __init__(self, tip_link: str = "la_grip_centre", joint_names: Sequence[str] | None = None,
                 urdf: str | Path = DEFAULT_URDF, max_iterations: int = 200, residual_threshold: float = 1e-6,
                 rounds: int = 10, position_tolerance: float = 1e-4, orientation_tolerance: float = 1e-3,
                 use_null_space: bool = False):
        self.client = p.connect(p.DIRECT)
        text = _fixed_base_urdf(Path(urdf).read_text())
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as handle:
            handle.write(text)
            path = handle.name
        try:
            self.body = p.loadURDF(path, useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                                   physicsClientId=self.client)
        finally:
            Path(path).unlink(missing_ok=True)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        self.movable: list[int] = []        # joint indices in the order of IK result vectors
        lower, upper = [], []
        for j in range(p.getNumJoints(self.body, physicsClientId=self.client)):
            info = p.getJointInfo(self.body, j, physicsClientId=self.client)
            name, kind = info[1].decode(), info[2]
            self.joint_index[name] = j
            self.link_index[info[12].decode()] = j
            if kind != p.JOINT_FIXED:
                self.movable.append(j)
                lower.append(info[8])
                upper.append(info[9])
        self.tip = self.link_index[tip_link]
        prefix = tip_link.split("_")[0]
        self.joint_names = list(joint_names or [f"{prefix}_{i}" for i in range(1, 8)])
        self._slots = [self.movable.index(self.joint_index[n]) for n in self.joint_names]
        self.lower = np.array(lower)
        self.upper = np.array(upper)
        self.max_iterations = max_iterations
        self.residual_threshold = residual_threshold
        self.rounds = rounds
        self.position_tolerance = position_tolerance
        self.orientation_tolerance = orientation_tolerance
        self.use_null_space = use_null_space

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None

    def __enter__(self) -> "PyBulletIK":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _set(self, full: np.ndarray) -> None:
        for slot, j in enumerate(self.movable):
            p.resetJointState(self.body, j, float(full[slot]), physicsClientId=self.client)

    def tip_pose(self, q: Sequence[float]) -> np.ndarray:
        """PyBullet's forward kinematics of the tip for the arm joints q (others at 0), as a 4x4."""
        full = np.zeros(len(self.movable))
        full[self._slots] = q
        self._set(full)
        state = p.getLinkState(self.body, self.tip, computeForwardKinematics=True, physicsClientId=self.client)
        pose = np.eye(4)
        pose[:3, :3] = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        pose[:3, 3] = state[4]
        return pose

    def solve(self, target: np.ndarray, seed: Sequence[float]) -> PyBulletIKResult:
        """Joint values of the arm reaching the 4x4 target (in base_link = world) from ``seed``."""
        position = [float(v) for v in target[:3, 3]]
        orientation = _matrix_to_quaternion(target[:3, :3])
        full = np.zeros(len(self.movable))
        full[self._slots] = seed
        kwargs = dict(maxNumIterations=self.max_iterations, residualThreshold=self.residual_threshold,
                      physicsClientId=self.client)
        if self.use_null_space:
            kwargs.update(lowerLimits=self.lower.tolist(), upperLimits=self.upper.tolist(),
                          jointRanges=(self.upper - self.lower).tolist(), restPoses=full.tolist())
        q = np.asarray(seed, dtype=float)
        pos_err = ori_err = float("inf")
        calls = 0
        for _ in range(self.rounds):
            self._set(full)
            answer = p.calculateInverseKinematics(self.body, self.tip, position, orientation, **kwargs)
            calls += 1
            full = np.clip(np.array(answer), self.lower, self.upper)
            q = full[self._slots]
            pose = self.tip_pose(q)
            pos_err = float(np.linalg.norm(target[:3, 3] - pose[:3, 3]))
            ori_err = float(np.linalg.norm(rotation_error(target[:3, :3], pose[:3, :3])))
            if pos_err <= self.position_tolerance and ori_err <= self.orientation_tolerance:
                break
        return PyBulletIKResult(q, pos_err, ori_err, calls)
