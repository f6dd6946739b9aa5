"""The load one joint carries, from the URDF's masses: gravity torques and the inertia about the axis.

Gravity (statics). Holding the robot still against gravity, joint j must supply

    G_j(q) = -a_j . sum_{links k below j} (c_k - p_j) x (m_k g)

with a_j the joint axis and p_j a point on it, c_k the centre of mass of link k, all in one frame: the
moment of the weight of everything beyond the joint about its axis. This is exactly the G(q) of
M(q) q'' + C(q, q') q' + B q' + G(q) = tau, the torque inverse dynamics returns at zero velocity and
acceleration, so it serves as the PID's gravity feed-forward and as the gravity of a test plant.

Inertia. When only joint j moves and the others are held, everything below it turns as one rigid body about
the axis, with moment of inertia I_j = sum_k a^T (I_k + m_k (|r_k|^2 E - r_k r_k^T)) a (parallel axis
theorem, r_k = c_k - p_j). ``RigidJointLoad`` packs I_j, the total mass and centre of mass below the joint
and its damping into a 1-DoF model whose gravity torque follows the joint angle exactly
(the centre of mass rotates about the axis by Rodrigues' formula).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from servicebot.skills.kinematics import KinematicTree

GRAVITY = np.array([0.0, 0.0, -9.81])


def subtree_links(tree: KinematicTree, joint_name: str) -> list[str]:
    """Links moved by a joint: its child and everything below it."""
    links, stack = [], [tree.joints[joint_name].child]
    while stack:
        link = stack.pop()
        links.append(link)
        stack.extend(j.child for j in tree.children.get(link, []))
    return links


def _joint_axis_point(tree: KinematicTree, poses: Mapping[str, np.ndarray], joint_name: str) -> tuple[np.ndarray, np.ndarray]:
    joint = tree.joints[joint_name]
    frame = poses[joint.child]          # the child frame sits on the joint, its axis is in that frame
    return frame[:3, :3] @ joint.axis, frame[:3, 3]


def gravity_torques(tree: KinematicTree, q: Mapping[str, float], joints: Sequence[str],
                    gravity: Sequence[float] = GRAVITY, base: str = "base_link") -> np.ndarray:
    """G(q) for the named joints: the torque each must apply to hold the robot still (N m)."""
    poses = tree.all_link_poses(q, base=base)
    g = np.asarray(gravity, dtype=float)
    out = np.zeros(len(joints))
    for i, name in enumerate(joints):
        axis, point = _joint_axis_point(tree, poses, name)
        moment = np.zeros(3)
        for link in subtree_links(tree, name):
            inertial = tree.inertials.get(link)
            if inertial is None or inertial.mass == 0.0:
                continue
            com = poses[link][:3, :3] @ inertial.com + poses[link][:3, 3]
            moment += np.cross(com - point, inertial.mass * g)
        out[i] = -axis @ moment
    return out


@dataclass
class RigidJointLoad:
    """Everything below one joint as a rigid body turning about the joint axis (other joints held)."""

    joint: str
    inertia: float              # kg m^2 about the axis
    mass: float                 # kg below the joint
    axis: np.ndarray            # unit axis (base frame)
    com_parallel: np.ndarray    # centre of mass offset from the axis point: part along the axis ...
    com_perpendicular: np.ndarray   # ... and part perpendicular to it, at angle ``angle0``
    angle0: float               # joint angle at which the offsets were taken
    damping: float              # viscous N m s / rad (URDF dynamics)
    effort: float               # N m, the joint's limit
    gravity: np.ndarray

    def __post_init__(self) -> None:
        # G(angle) = -a . (r(angle) x m g) is linear in r = r_par + cos(d) r_perp + sin(d) (a x r_perp):
        # G = c0 + c1 cos(d) + c2 sin(d), three numbers computed once.
        weight = self.mass * self.gravity
        self._c = [float(-self.axis @ np.cross(v, weight)) for v in
                   (self.com_parallel, self.com_perpendicular, np.cross(self.axis, self.com_perpendicular))]

    def gravity_torque(self, angle: float) -> float:
        """Torque needed to hold the load at ``angle`` against gravity."""
        d = angle - self.angle0
        return self._c[0] + self._c[1] * math.cos(d) + self._c[2] * math.sin(d)


def rigid_joint_load(tree: KinematicTree, joint_name: str, q: Mapping[str, float],
                     gravity: Sequence[float] = GRAVITY, base: str = "base_link") -> RigidJointLoad:
    """The 1-DoF load of ``joint_name`` at configuration ``q``."""
    poses = tree.all_link_poses(q, base=base)
    axis, point = _joint_axis_point(tree, poses, joint_name)
    inertia, mass, first_moment = 0.0, 0.0, np.zeros(3)
    for link in subtree_links(tree, joint_name):
        inertial = tree.inertials.get(link)
        if inertial is None:
            continue
        rot = poses[link][:3, :3]
        r = rot @ inertial.com + poses[link][:3, 3] - point
        tensor = rot @ inertial.inertia @ rot.T + inertial.mass * (r @ r * np.eye(3) - np.outer(r, r))
        inertia += float(axis @ tensor @ axis)
        mass += inertial.mass
        first_moment += inertial.mass * r
    com = first_moment / mass if mass > 0 else np.zeros(3)
    parallel = (com @ axis) * axis
    joint = tree.joints[joint_name]
    return RigidJointLoad(joint_name, inertia, mass, axis, parallel, com - parallel, q.get(joint_name, 0.0),
                          joint.damping, joint.effort, np.asarray(gravity, dtype=float))
