"""Forward kinematics from a URDF: a tree of homogeneous transforms.

A URDF describes a robot as links (rigid bodies) joined by joints. Every joint has an *origin* (xyz, rpy:
where the child frame sits in the parent frame when the joint is at zero) and, if it moves, an *axis* in
the child frame. The transform from parent to child for a joint value q is

    T_parent_child(q) = T_origin @ M(q),   M(q) = Rot(axis, q) (revolute) or Trans(axis * q) (prismatic)

and the pose of any link is the product of those transforms along the path from the root
(the course's ``P = T_12 T_23 ... T_7g [0 0 0 1]^T``). Rotations are built with Rodrigues' formula
``R = I + sin(q) K + (1 - cos(q)) K^2`` where K is the skew matrix of the unit axis.

``KinematicTree`` is the whole robot (any link, a dict of joint values). ``Chain`` is one serial path
(e.g. base_link -> la_grip_centre) with the fixed transforms between its moving joints multiplied out in
advance, so ``Chain.fk`` costs only n small matrix products; ``Chain.fk_batch`` evaluates many joint
vectors at once (the inverse-kinematics Jacobian uses it for its 2n central differences in one call).

Roll-pitch-yaw follows the URDF convention: R = Rz(yaw) @ Ry(pitch) @ Rx(roll) (fixed axes x, y, z).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

DEFAULT_URDF = Path(__file__).resolve().parents[2] / "assets" / "robot" / "servicebot.urdf"

MOVING_TYPES = ("revolute", "continuous", "prismatic")


# ----------------------------------------------------------------------------------------- transforms
def wrap_angle(angle):
    """Wrap angles to (-pi, pi] (scalars or arrays)."""
    wrapped = np.mod(np.asarray(angle, dtype=float) + math.pi, 2 * math.pi) - math.pi
    wrapped = np.where(wrapped == -math.pi, math.pi, wrapped)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


def skew(v: Sequence[float]) -> np.ndarray:
    """The matrix K with K @ w == v x w."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """3x3 rotation Rz(yaw) Ry(pitch) Rx(roll), the URDF convention."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_rpy(rotation: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw of a rotation matrix (inverse of rpy_to_matrix; pitch in [-pi/2, pi/2]).

    At pitch = +-pi/2 (gimbal lock) roll and yaw are not separable: roll is set to 0 and yaw takes the
    whole rotation about z.
    """
    r = np.asarray(rotation, dtype=float)
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) < 1e-9:
        roll = 0.0
        yaw = math.atan2(-r[0, 1], r[1, 1])
    else:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    return np.array([roll, pitch, yaw])


def make_transform(rotation: np.ndarray | None = None, translation: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform from a 3x3 rotation and a translation."""
    t = np.eye(4)
    if rotation is not None:
        t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def pose_to_matrix(xyz: Sequence[float], rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 transform from a position and roll-pitch-yaw."""
    return make_transform(rpy_to_matrix(*rpy), xyz)


def matrix_to_pose(transform: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(xyz, rpy) of a 4x4 transform."""
    return np.array(transform[:3, 3], dtype=float), matrix_to_rpy(transform[:3, :3])


def invert_transform(transform: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform: [R^T, -R^T p] (cheaper and exacter than a general inverse)."""
    inv = np.eye(4)
    rt = transform[:3, :3].T
    inv[:3, :3] = rt
    inv[:3, 3] = -rt @ transform[:3, 3]
    return inv


def axis_angle_matrix(axis: Sequence[float], angle: float) -> np.ndarray:
    """3x3 rotation by angle about a unit axis (Rodrigues)."""
    k = skew(axis)
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def rotation_error(rotation_desired: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Rotation vector w (axis * angle, angle in [0, pi]) with Rot(w) @ rotation == rotation_desired.

    This is the angular error the IK drives to zero: its norm is the geodesic angle between the two
    orientations, already wrapped (an error of 350 degrees about an axis is -10 degrees about it).
    """
    r = rotation_desired @ rotation.T
    cos_angle = min(1.0, max(-1.0, (r[0, 0] + r[1, 1] + r[2, 2] - 1.0) / 2.0))
    vx, vy, vz = (r[2, 1] - r[1, 2]) / 2.0, (r[0, 2] - r[2, 0]) / 2.0, (r[1, 0] - r[0, 1]) / 2.0
    sin_angle = math.sqrt(vx * vx + vy * vy + vz * vz)
    angle = math.atan2(sin_angle, cos_angle)
    if sin_angle > 1e-6:
        scale = angle / sin_angle
        return np.array([vx * scale, vy * scale, vz * scale])
    if cos_angle > 0:  # tiny rotation: w ~ vee
        return np.array([vx, vy, vz])
    # angle ~ pi: the axis is the dominant column of (R + I) / 2 = a a^T
    sym = (r + np.eye(3)) / 2.0
    col = int(np.argmax(np.diag(sym)))
    axis = sym[:, col] / math.sqrt(max(sym[col, col], 1e-12))
    return axis * angle


# ----------------------------------------------------------------------------------------- URDF model
@dataclass(frozen=True)
class Inertial:
    mass: float
    com: np.ndarray          # centre of mass in the link frame
    inertia: np.ndarray      # 3x3 about the centre of mass, in the link frame axes


@dataclass(frozen=True)
class Joint:
    name: str
    type: str                # revolute, continuous, prismatic, fixed
    parent: str
    child: str
    origin: np.ndarray       # 4x4 parent -> child at q = 0
    axis: np.ndarray         # unit axis in the child frame (zeros for fixed)
    lower: float = -math.inf
    upper: float = math.inf
    effort: float = math.inf
    velocity: float = math.inf
    damping: float = 0.0
    mimic: tuple[str, float, float] | None = None  # (joint, multiplier, offset)

    @property
    def moves(self) -> bool:
        return self.type in MOVING_TYPES

    @property
    def actuated(self) -> bool:
        """A degree of freedom of its own: moving and not a mimic of another joint."""
        return self.moves and self.mimic is None

    def motion(self, q: float) -> np.ndarray:
        """T_parent_child(q) = origin @ M(q)."""
        if self.type in ("revolute", "continuous"):
            return self.origin @ make_transform(axis_angle_matrix(self.axis, q))
        if self.type == "prismatic":
            return self.origin @ make_transform(None, self.axis * q)
        return self.origin


def _floats(text: str | None, default: Sequence[float]) -> np.ndarray:
    return np.array([float(v) for v in text.split()]) if text else np.array(default, dtype=float)


def _parse_joint(element: ET.Element) -> Joint:
    name = element.get("name")
    origin = element.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, (0, 0, 0))
    rpy = _floats(origin.get("rpy") if origin is not None else None, (0, 0, 0))
    kind = element.get("type")
    axis_el = element.find("axis")
    axis = _floats(axis_el.get("xyz") if axis_el is not None else None, (1, 0, 0))
    axis = axis / np.linalg.norm(axis) if kind in MOVING_TYPES else np.zeros(3)
    limit = element.find("limit")
    lower, upper, effort, velocity = -math.inf, math.inf, math.inf, math.inf
    if limit is not None:
        effort = float(limit.get("effort", "inf"))
        velocity = float(limit.get("velocity", "inf"))
        if kind in ("revolute", "prismatic"):
            lower = float(limit.get("lower", "0"))
            upper = float(limit.get("upper", "0"))
    dynamics = element.find("dynamics")
    damping = float(dynamics.get("damping", "0")) if dynamics is not None else 0.0
    mimic_el = element.find("mimic")
    mimic = None
    if mimic_el is not None:
        mimic = (mimic_el.get("joint"), float(mimic_el.get("multiplier", "1")), float(mimic_el.get("offset", "0")))
    return Joint(name, kind, element.find("parent").get("link"), element.find("child").get("link"),
                 pose_to_matrix(xyz, rpy), axis, lower, upper, effort, velocity, damping, mimic)


def _parse_inertial(link: ET.Element) -> Inertial | None:
    el = link.find("inertial")
    if el is None:
        return None
    origin = el.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, (0, 0, 0))
    rpy = _floats(origin.get("rpy") if origin is not None else None, (0, 0, 0))
    i = el.find("inertia")
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    ixx, ixy, ixz, iyy, iyz, izz = (float(i.get(n, "0")) for n in names) if i is not None else (0.0,) * 6
    rot = rpy_to_matrix(*rpy)
    tensor = rot @ np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) @ rot.T
    return Inertial(float(el.find("mass").get("value", "0")), xyz, tensor)


# Named groups of degrees of freedom (the robot description's table). Order matters: it is the order of
# the joint vector a group's chain uses.
GROUPS: dict[str, tuple[str, ...]] = {
    "base": ("base_x", "base_y", "base_yaw"),
    "head": ("head_pan", "head_tilt"),
    "left_arm": tuple(f"la_{i}" for i in range(1, 8)),
    "right_arm": tuple(f"ra_{i}" for i in range(1, 8)),
    "left_gripper": ("la_grip",),
    "right_gripper": ("ra_grip",),
}


class KinematicTree:
    """All joints and links of a URDF; forward kinematics of any link for a dict of joint values."""

    def __init__(self, joints: Sequence[Joint], links: Sequence[str], inertials: Mapping[str, Inertial] | None = None,
                 name: str = "robot"):
        self.name = name
        self.joints: dict[str, Joint] = {j.name: j for j in joints}
        self.links: list[str] = list(links)
        self.inertials: dict[str, Inertial] = dict(inertials or {})
        self.parent_joint: dict[str, Joint] = {j.child: j for j in joints}
        self.children: dict[str, list[Joint]] = {link: [] for link in self.links}
        for j in joints:
            self.children.setdefault(j.parent, []).append(j)
        roots = [link for link in self.links if link not in self.parent_joint]
        if len(roots) != 1:
            raise ValueError(f"URDF {name}: expected one root link, found {roots}")
        self.root = roots[0]

    # -- construction
    @classmethod
    def from_urdf(cls, path: str | Path = DEFAULT_URDF) -> "KinematicTree":
        root = ET.parse(str(path)).getroot()
        return cls.from_element(root)

    @classmethod
    def from_string(cls, text: str) -> "KinematicTree":
        return cls.from_element(ET.fromstring(text))

    @classmethod
    def from_element(cls, root: ET.Element) -> "KinematicTree":
        links = [el.get("name") for el in root.findall("link")]
        inertials = {}
        for el in root.findall("link"):
            inertial = _parse_inertial(el)
            if inertial is not None:
                inertials[el.get("name")] = inertial
        joints = [_parse_joint(el) for el in root.findall("joint")]
        return cls(joints, links, inertials, root.get("name", "robot"))

    # -- degrees of freedom
    @property
    def actuated_joints(self) -> list[str]:
        """Names of the independent degrees of freedom, in URDF order (mimic joints excluded)."""
        return [j.name for j in self.joints.values() if j.actuated]

    @property
    def dof(self) -> int:
        return len(self.actuated_joints)

    def group(self, name: str) -> tuple[str, ...]:
        if name not in GROUPS:
            raise KeyError(f"unknown joint group '{name}'; known groups: {', '.join(GROUPS)}")
        return GROUPS[name]

    def limits(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) arrays for the named joints (+-inf for continuous joints)."""
        return (np.array([self.joints[n].lower for n in names]), np.array([self.joints[n].upper for n in names]))

    def joint_value(self, joint: Joint, q: Mapping[str, float]) -> float:
        """A joint's value from the dict; mimic joints follow their leader; missing joints are 0."""
        if joint.mimic is not None:
            leader, multiplier, offset = joint.mimic
            return multiplier * q.get(leader, 0.0) + offset
        return q.get(joint.name, 0.0)

    # -- paths and forward kinematics
    def path_to_root(self, link: str) -> list[Joint]:
        """Joints from the root down to the link, root first."""
        if link not in self.children and link not in self.parent_joint:
            raise KeyError(f"unknown link '{link}' in {self.name}")
        path = []
        while link in self.parent_joint:
            joint = self.parent_joint[link]
            path.append(joint)
            link = joint.parent
        return path[::-1]

    def path(self, base: str, tip: str) -> list[Joint]:
        """Joints from base down to tip (base must be an ancestor of tip)."""
        down = self.path_to_root(tip)
        if base == self.root:
            return down
        for i, joint in enumerate(down):
            if joint.parent == base:
                return down[i:]
        if base == tip:
            return []
        raise ValueError(f"link '{base}' is not an ancestor of '{tip}' in {self.name}")

    def fk(self, tip: str, q: Mapping[str, float] | None = None, base: str = "base_link") -> np.ndarray:
        """4x4 pose of link ``tip`` in the frame of link ``base`` for joint values ``q`` (dict; missing = 0).

        ``base`` may be any link: the transform goes up to the common ancestor and down again.
        """
        q = q or {}
        t_root_tip = self._from_root(tip, q)
        if base == self.root:
            return t_root_tip
        return invert_transform(self._from_root(base, q)) @ t_root_tip

    def _from_root(self, link: str, q: Mapping[str, float]) -> np.ndarray:
        t = np.eye(4)
        for joint in self.path_to_root(link):
            t = t @ joint.motion(self.joint_value(joint, q))
        return t

    def all_link_poses(self, q: Mapping[str, float] | None = None, base: str = "base_link") -> dict[str, np.ndarray]:
        """Pose of every link in the ``base`` frame, in one pass over the tree."""
        q = q or {}
        poses = {self.root: np.eye(4)}
        stack = [self.root]
        while stack:
            link = stack.pop()
            for joint in self.children.get(link, []):
                poses[joint.child] = poses[link] @ joint.motion(self.joint_value(joint, q))
                stack.append(joint.child)
        if base != self.root:
            inv = invert_transform(poses[base])
            poses = {name: inv @ t for name, t in poses.items()}
        return poses

    def chain(self, base: str, tip: str) -> "Chain":
        """The serial chain from link ``base`` down to link ``tip`` (e.g. base_link -> la_grip_centre)."""
        return Chain.from_joints(self.path(base, tip), base, tip)


@dataclass
class Chain:
    """A serial chain: T(q) = A_0 M_1(q_1) A_1 M_2(q_2) ... M_n(q_n) A_n with constant A_i.

    A_i collects the joint origins and the fixed joints between moving joint i and i+1, so evaluating the
    chain costs n products of 4x4 matrices whatever the number of fixed joints.
    """

    base: str
    tip: str
    joint_names: list[str]
    lower: np.ndarray
    upper: np.ndarray
    types: list[str]
    axes: np.ndarray            # (n, 3) unit axes
    fixed: np.ndarray           # (n + 1, 4, 4): A_0 .. A_n
    effort: np.ndarray = field(default_factory=lambda: np.zeros(0))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @classmethod
    def from_joints(cls, joints: Sequence[Joint], base: str, tip: str) -> "Chain":
        fixed = [np.eye(4)]
        names, lower, upper, types, axes, effort, velocity = [], [], [], [], [], [], []
        for joint in joints:
            if joint.moves:
                if joint.mimic is not None:
                    raise ValueError(f"chain {base} -> {tip} passes a mimic joint '{joint.name}'")
                fixed[-1] = fixed[-1] @ joint.origin
                fixed.append(np.eye(4))
                names.append(joint.name)
                lower.append(joint.lower)
                upper.append(joint.upper)
                types.append(joint.type)
                axes.append(joint.axis)
                effort.append(joint.effort)
                velocity.append(joint.velocity)
            else:
                fixed[-1] = fixed[-1] @ joint.origin
        chain = cls(base, tip, names, np.array(lower, dtype=float), np.array(upper, dtype=float), types,
                    np.array(axes, dtype=float).reshape(-1, 3), np.array(fixed), np.array(effort, dtype=float),
                    np.array(velocity, dtype=float))
        chain._prepare()
        return chain

    def _prepare(self) -> None:
        # M_i(q) = I + sin(q) K + (1 - cos(q)) K^2 (revolute) or I + q P (prismatic, P = axis in the
        # translation column) is linear in (1, sin q, 1 - cos q, q), so G_i(q) = M_i(q) A_i is too:
        # G_i = A_i + sin(q) K A_i + (1 - cos q) K^2 A_i + q P A_i, with the four matrices precomputed.
        # A_0 is folded into the first factor, and the factors are padded with identities to a power of two
        # so the product is a balanced tree of batched matrix products.
        n = len(self.joint_names)
        padded = 1
        while padded < max(n, 1):
            padded *= 2
        k4 = np.zeros((padded, 4, 4))
        p4 = np.zeros((padded, 4, 4))
        revolute = np.zeros(padded, dtype=bool)
        for i, axis in enumerate(self.axes):
            revolute[i] = self.types[i] != "prismatic"
            if revolute[i]:
                k4[i, :3, :3] = skew(axis)
            else:
                p4[i, :3, 3] = axis
        after = np.concatenate([self.fixed[1:], np.broadcast_to(np.eye(4), (padded - n, 4, 4))])
        before = np.broadcast_to(np.eye(4), (padded, 4, 4)).copy()
        before[0] = self.fixed[0]
        self._a = before @ after
        self._ka = before @ k4 @ after
        self._k2a = before @ (k4 @ k4) @ after
        self._pa = before @ p4 @ after
        self._padding = np.zeros(padded - n)
        self._revolute = revolute[:n].astype(float)
        self._prismatic = (~revolute[:n]).astype(float)
        self._all_revolute = bool(revolute[:n].all())
        self._offsets_cache: dict[float, np.ndarray] = {}
        # Angles are wrapped to (-pi, pi] for continuous joints and for revolute joints whose whole range lies
        # within it (then q and q + 2 pi are the same pose and only one of them is inside the limits).
        self._continuous = np.array([t == "continuous" or (t == "revolute" and lo >= -math.pi and hi <= math.pi)
                                     for t, lo, hi in zip(self.types, self.lower, self.upper)], dtype=bool)
        self._any_continuous = bool(self._continuous.any())

    @property
    def n(self) -> int:
        return len(self.joint_names)

    @property
    def continuous(self) -> np.ndarray:
        """Mask of joints without limits (wrapped instead of clamped)."""
        return np.array([t == "continuous" for t in self.types], dtype=bool)

    def clamp(self, q: np.ndarray) -> np.ndarray:
        """Angles wrapped to (-pi, pi] (continuous joints, and revolute ones with limits inside it), then
        clamped to [lower, upper]."""
        q = np.asarray(q, dtype=float)
        if self._any_continuous:
            # pi - ((pi - q) mod 2 pi) lies in (-pi, pi]
            q = np.where(self._continuous, math.pi - np.mod(math.pi - q, 2 * math.pi), q)
        return np.minimum(np.maximum(q, self.lower), self.upper)

    def within_limits(self, q: np.ndarray, tolerance: float = 1e-9) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lower - tolerance) and np.all(q <= self.upper + tolerance))

    def _factors(self, q: np.ndarray) -> np.ndarray:
        """(..., m, 4, 4) factors G_i(q_i) = M_i(q_i) A_i (A_0 folded into G_1, identities padding to m)."""
        q = np.asarray(q, dtype=float)
        if len(self._padding) and q.shape[-1] == self.n:
            q = np.concatenate([q, np.broadcast_to(self._padding, q.shape[:-1] + self._padding.shape)], axis=-1)
        if self._all_revolute:
            s = np.sin(q)[..., None, None]
            c = (1.0 - np.cos(q))[..., None, None]
            return self._a + s * self._ka + c * self._k2a
        rev = np.concatenate([self._revolute, np.ones(len(self._padding))])
        pri = np.concatenate([self._prismatic, np.zeros(len(self._padding))])
        s = (np.sin(q) * rev)[..., None, None]
        c = ((1.0 - np.cos(q)) * rev)[..., None, None]
        lin = (q * pri)[..., None, None]
        return self._a + s * self._ka + c * self._k2a + lin * self._pa

    @staticmethod
    def _product(g: np.ndarray) -> np.ndarray:
        """Ordered product over axis -3 of (..., 2^k, 4, 4) by pairwise reduction (k batched products)."""
        while g.shape[-3] > 1:
            g = g[..., 0::2, :, :] @ g[..., 1::2, :, :]
        return g[..., 0, :, :]

    def fk_batch(self, q: np.ndarray) -> np.ndarray:
        """(B, 4, 4) tip poses for a (B, n) array of joint vectors."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if self.n == 0:
            return np.broadcast_to(self.fixed[0], (q.shape[0], 4, 4)).copy()
        return self._product(self._factors(q))

    def fk(self, q: np.ndarray) -> np.ndarray:
        """4x4 pose of the tip in the base frame for the joint vector q (length n)."""
        if self.n == 0:
            return self.fixed[0].copy()
        return self._product(self._factors(q))

    def fk_perturbed(self, q: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """T(q), T(q + step e_i) and T(q - step e_i) for every joint i: what central differences need.

        All 2n + 1 joint vectors are evaluated in one batched call. Returns (4x4, (n, 4, 4), (n, 4, 4)).
        """
        offsets = self._offsets_cache.get(step)
        if offsets is None:   # (2n + 1, padded size): zero, +step e_i, -step e_i; zero in the padding
            eye = np.eye(self.n, len(self._padding) + self.n)
            offsets = np.vstack([np.zeros(eye.shape[1]), step * eye, -step * eye])
            self._offsets_cache[step] = offsets
        q = np.concatenate([np.asarray(q, dtype=float), self._padding])
        poses = self._product(self._factors(q + offsets))
        return poses[0], poses[1:self.n + 1], poses[self.n + 1:]

    def fk_all(self, q: np.ndarray) -> np.ndarray:
        """(n + 1, 4, 4): the frame of every moving joint (after its motion) and the tip, in the base frame.

        Frame i (0-based) is the child frame of joint i; its z is not necessarily the joint axis — use
        ``axes`` in that frame.
        """
        q = np.asarray(q, dtype=float)
        frames = []
        t = self.fixed[0]
        for i in range(self.n):
            if self._revolute[i]:
                motion = make_transform(axis_angle_matrix(self.axes[i], q[i]))
            else:
                motion = make_transform(None, self.axes[i] * q[i])
            t = t @ motion
            frames.append(t)
            t = t @ self.fixed[i + 1]
        frames.append(t)
        return np.array(frames)

    def geometric_jacobian(self, q: np.ndarray) -> np.ndarray:
        """6 x n analytic Jacobian [v; w] of the tip in the base frame (for checks and comparison).

        Column i: revolute  [a_i x (p_tip - p_i); a_i], prismatic [a_i; 0], with a_i the axis in the base frame.
        """
        frames = self.fk_all(q)
        p_tip = frames[-1][:3, 3]
        jac = np.zeros((6, self.n))
        for i in range(self.n):
            axis = frames[i][:3, :3] @ self.axes[i]
            if self._revolute[i]:
                jac[:3, i] = np.cross(axis, p_tip - frames[i][:3, 3])
                jac[3:, i] = axis
            else:
                jac[:3, i] = axis
        return jac

    def random_configuration(self, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
        """Uniform joint vector within the limits (continuous joints in (-pi, pi]), ``margin`` inside them."""
        lo = np.where(np.isfinite(self.lower), self.lower + margin, -math.pi)
        hi = np.where(np.isfinite(self.upper), self.upper - margin, math.pi)
        return rng.uniform(lo, hi)

    def as_dict(self, q: np.ndarray) -> dict[str, float]:
        return {name: float(v) for name, v in zip(self.joint_names, q)}

    def from_dict(self, q: Mapping[str, float], default: float = 0.0) -> np.ndarray:
        return np.array([q.get(name, default) for name in self.joint_names], dtype=float)


def load_robot(path: str | Path = DEFAULT_URDF) -> KinematicTree:
    """The servicebot kinematic tree (parsed once per call; keep the result)."""
    return KinematicTree.from_urdf(path)


ARM_CHAIN_TIPS = {"left": ("left_arm", "la_grip_centre"), "right": ("right_arm", "ra_grip_centre")}


def arm_chain(tree: KinematicTree, side: str) -> Chain:
    """base_link -> {la,ra}_grip_centre for side 'left' or 'right'."""
    if side not in ARM_CHAIN_TIPS:
        raise KeyError(f"unknown arm '{side}'; known arms: left, right")
    return tree.chain("base_link", ARM_CHAIN_TIPS[side][1])
