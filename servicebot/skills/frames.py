"""A small tf-like tree of named coordinate frames.

Every edge stores the pose of a child frame in its parent frame as a 4x4 homogeneous transform
T_parent_child (it maps child coordinates to parent coordinates: p_parent = T_parent_child @ p_child).
Two sources fill the tree for the robot:

- localization gives map -> base_link (x, y, theta of the base on the map),
- the joint states give base_link -> every robot link, through forward kinematics of the URDF.

``lookup(target, source)`` returns T_target_source, the transform that takes points expressed in
``source`` into ``target`` (the tf convention of lookupTransform(target_frame, source_frame)): both frames
are chained up to their common root and T_target_source = inv(T_root_target) @ T_root_source.
Perception uses it to put a point seen in camera_optical_frame on the map, manipulation to put an object
from the map into base_link.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from servicebot.skills.kinematics import KinematicTree, invert_transform, make_transform


class FrameLookupError(KeyError):
    """A frame is unknown or two frames are not connected."""

    def __str__(self) -> str:  # KeyError quotes its message; show it plainly
        return str(self.args[0]) if self.args else ""


def planar_pose(x: float, y: float, theta: float, z: float = 0.0) -> np.ndarray:
    """4x4 of a pose on the floor: position (x, y, z) and heading theta about z."""
    c, s = math.cos(theta), math.sin(theta)
    return make_transform(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), (x, y, z))


class FrameTree:
    """Named frames with one parent each; lookups between any two connected frames."""

    def __init__(self) -> None:
        self._parent: dict[str, str] = {}
        self._transform: dict[str, np.ndarray] = {}   # child -> T_parent_child
        self._frames: set[str] = set()

    @property
    def frames(self) -> list[str]:
        return sorted(self._frames)

    def __contains__(self, frame: str) -> bool:
        return frame in self._frames

    def parent(self, frame: str) -> str | None:
        return self._parent.get(frame)

    def set_transform(self, parent: str, child: str, transform: np.ndarray) -> None:
        """Set (or replace) the pose of ``child`` in ``parent``. A child has one parent; cycles are refused."""
        transform = np.asarray(transform, dtype=float)
        if transform.shape != (4, 4):
            raise ValueError(f"transform {parent} -> {child} must be 4x4, got shape {transform.shape}")
        if parent == child:
            raise ValueError(f"frame '{child}' cannot be its own parent")
        ancestor = parent
        while ancestor in self._parent:
            ancestor = self._parent[ancestor]
            if ancestor == child:
                raise ValueError(f"setting {parent} -> {child} would make a cycle")
        self._parent[child] = parent
        self._transform[child] = transform
        self._frames.update((parent, child))

    def set_planar_pose(self, parent: str, child: str, x: float, y: float, theta: float) -> None:
        """Localization's answer: ``child`` (e.g. base_link) at (x, y, theta) in ``parent`` (e.g. map)."""
        self.set_transform(parent, child, planar_pose(x, y, theta))

    def set_robot_state(self, tree: KinematicTree, joint_positions: Mapping[str, float],
                        base: str = "base_link") -> None:
        """Attach every link of the robot below ``base`` from the joint values (forward kinematics).

        Each link is stored directly under ``base`` (one FK pass over the URDF), so lookups between robot
        links cost one product.
        """
        poses = tree.all_link_poses(joint_positions, base=base)
        for joint in tree.path_to_root(base):  # links above base (world, virtual base links) are not attached
            poses.pop(joint.parent, None)
        for link, pose in poses.items():
            if link != base:
                self.set_transform(base, link, pose)
        self._frames.add(base)

    def _to_root(self, frame: str) -> tuple[str, np.ndarray]:
        if frame not in self._frames:
            raise FrameLookupError(f"unknown frame '{frame}'; known frames: {', '.join(self.frames)}")
        transform = np.eye(4)
        while frame in self._parent:
            transform = self._transform[frame] @ transform
            frame = self._parent[frame]
        return frame, transform

    def lookup(self, target: str, source: str) -> np.ndarray:
        """T_target_source: maps points in ``source`` coordinates to ``target`` coordinates."""
        root_t, t_root_target = self._to_root(target)
        root_s, t_root_source = self._to_root(source)
        if root_t != root_s:
            raise FrameLookupError(f"frames '{target}' (tree of '{root_t}') and '{source}' (tree of '{root_s}') "
                                   "are not connected; set the transform that links them (e.g. map -> base_link "
                                   "from localization)")
        return invert_transform(t_root_target) @ t_root_source

    def transform_points(self, points: np.ndarray, target: str, source: str) -> np.ndarray:
        """(N, 3) points in ``source`` -> (N, 3) in ``target`` (a single (3,) point gives (3,))."""
        pts = np.asarray(points, dtype=float)
        t = self.lookup(target, source)
        out = pts.reshape(-1, 3) @ t[:3, :3].T + t[:3, 3]
        return out.reshape(pts.shape)

    def transform_vectors(self, vectors: np.ndarray, target: str, source: str) -> np.ndarray:
        """Directions (rotation only) from ``source`` to ``target``."""
        v = np.asarray(vectors, dtype=float)
        r = self.lookup(target, source)[:3, :3]
        return (v.reshape(-1, 3) @ r.T).reshape(v.shape)
