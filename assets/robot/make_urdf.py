"""Writes servicebot.urdf, the 21-DoF Justina-like robot, from the numbers in the robot description.

Run `python assets/robot/make_urdf.py` after changing a number; tests check the URDF on disk matches.

Structure (21 DoF):
  world -> base_x (prismatic x) -> base_y (prismatic y) -> base_yaw (revolute z) -> base_link
      The three virtual base joints give an exact planar base; the simulator only ever commands them as a
      differential drive (v along the heading, w about z), so the base stays non-holonomic.
  base_link -> torso (fixed) -> spine (fixed, torso height 0.9 m + fixed spine 0.3 m)
  spine -> head_pan (z) -> head_tilt (-y) -> camera_link (+ optical frame)
  spine -> la_1 .. la_7 -> la_grip (+y finger) and la_grip_mimic (-y finger, mimics la_grip)
  spine -> ra_1 .. ra_7 -> ra_grip, ra_grip_mimic
"""
from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent

# Arm chain (same for both arms): origin z offset from the previous link, axis, limits left/right, effort.
ARM_JOINTS = [
    # (z offset, axis, (lo, hi) left, (lo, hi) right, effort N m, link mass kg, link length m, radius m)
    (0.0, (0, -1, 0), (-1.7, 1.7), (-1.7, 1.7), 16.0, 0.30, 0.06381, 0.045),
    (-0.06381, (1, 0, 0), (-0.75, 1.85), (-1.85, 0.75), 8.0, 1.00, 0.215, 0.040),
    (-0.215, (0, 0, 1), (-2.5, 2.5), (-2.5, 2.5), 6.0, 0.30, 0.065, 0.038),
    (-0.065, (0, -1, 0), (-0.5, 2.5), (-0.5, 2.5), 8.0, 0.70, 0.18, 0.035),
    (-0.18, (0, 0, 1), (-2.5, 2.5), (-2.5, 2.5), 6.0, 0.20, 0.03, 0.032),
    (-0.03, (0, -1, 0), (-1.4, 2.0), (-1.4, 2.0), 6.0, 0.20, 0.055, 0.030),
    (-0.055, (0, 0, 1), (-2.5, 2.5), (-2.5, 2.5), 3.0, 0.30, 0.05, 0.030),
]
ARM_VELOCITY = 3.0
SHOULDER_Y = 0.195
SHOULDER_Z = -0.08
TORSO_Z = 0.9
SPINE_Z = 0.3
FINGER_SIZE = (0.04, 0.005, 0.09)
FINGER_Y = 0.04
FINGER_Z = -0.06
FINGER_LIMITS = (-0.3, 1.5)
GRIP_CENTRE_Z = -0.13

GREY = "0.6 0.6 0.62 1"
DARK = "0.15 0.15 0.17 1"
BLUE = "0.15 0.3 0.7 1"
WHITE = "0.9 0.9 0.9 1"


def box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def cylinder_inertia(m: float, r: float, h: float) -> tuple[float, float, float]:
    side = m * (3 * r**2 + h**2) / 12
    return (side, side, m * r**2 / 2)


def inertial(m: float, ixyz: tuple[float, float, float], xyz: str = "0 0 0") -> str:
    ixx, iyy, izz = ixyz
    return (f'<inertial><origin xyz="{xyz}" rpy="0 0 0"/><mass value="{m:.4f}"/>'
            f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/></inertial>')


def geometry(kind: str, dims: tuple[float, ...]) -> str:
    if kind == "box":
        return f'<geometry><box size="{dims[0]} {dims[1]} {dims[2]}"/></geometry>'
    if kind == "cylinder":
        return f'<geometry><cylinder radius="{dims[0]}" length="{dims[1]}"/></geometry>'
    return f'<geometry><sphere radius="{dims[0]}"/></geometry>'


def shape(kind: str, dims: tuple[float, ...], xyz: str, color: str, collide: bool = True, rpy: str = "0 0 0") -> str:
    g = geometry(kind, dims)
    material = "rgba_" + color.replace(" ", "_")
    out = f'<visual><origin xyz="{xyz}" rpy="{rpy}"/>{g}<material name="{material}"><color rgba="{color}"/></material></visual>'
    if collide:
        out += f'<collision><origin xyz="{xyz}" rpy="{rpy}"/>{g}</collision>'
    return out


def link(name: str, body: str = "", mass: float = 0.01, ixyz=(1e-5, 1e-5, 1e-5), com: str = "0 0 0") -> str:
    return f'  <link name="{name}">{inertial(mass, ixyz, com)}{body}</link>\n'


def joint(name: str, kind: str, parent: str, child: str, xyz: str, axis=None, limits=None,
          effort: float = 100.0, velocity: float = 3.0, rpy: str = "0 0 0", extra: str = "") -> str:
    out = f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    out += f'<origin xyz="{xyz}" rpy="{rpy}"/>'
    if axis is not None:
        out += f'<axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>'
    if limits is not None:
        out += f'<limit lower="{limits[0]}" upper="{limits[1]}" effort="{effort}" velocity="{velocity}"/>'
    if kind in ("revolute", "prismatic", "continuous"):
        out += '<dynamics damping="0.05" friction="0.0"/>'
    return out + extra + "</joint>\n"


def arm(side: str) -> str:
    prefix = "la" if side == "left" else "ra"
    sign = 1 if side == "left" else -1
    parent = "spine_link"
    out = ""
    for i, (z, axis, lim_l, lim_r, effort, mass, length, radius) in enumerate(ARM_JOINTS, start=1):
        name = f"{prefix}_{i}"
        child = f"{prefix}_link{i}"
        xyz = f"0 {sign * SHOULDER_Y} {SHOULDER_Z}" if i == 1 else f"0 0 {z}"
        limits = lim_l if side == "left" else lim_r
        out += joint(name, "revolute", parent, child, xyz, axis, limits, effort, ARM_VELOCITY)
        # The link reaches down to the next joint origin (or the palm for link 7).
        half = length / 2
        body = shape("cylinder", (radius, length), f"0 0 {-half}", BLUE if i % 2 else GREY)
        out += link(child, body, mass, cylinder_inertia(mass, radius, length), f"0 0 {-half}")
        parent = child
    # Palm, fingers and the grip centre frame.
    palm = shape("box", (0.05, 0.1, 0.02), "0 0 -0.06", DARK)
    out = out.replace(f'<link name="{prefix}_link7">', f'<link name="{prefix}_link7">{palm}', 1)
    fmass = 0.05
    fx, fy, fz = FINGER_SIZE
    for finger, fsign, mimic in (("grip", 1, ""), ("grip_mimic", -1, f'<mimic joint="{prefix}_grip" multiplier="1" offset="0"/>')):
        child = f"{prefix}_finger_{'a' if fsign > 0 else 'b'}"
        out += joint(f"{prefix}_{finger}", "revolute", f"{prefix}_link7", child, f"0 {fsign * FINGER_Y} {FINGER_Z}",
                     (fsign, 0, 0), FINGER_LIMITS, 4.0, 2.0, extra=mimic)
        body = shape("box", (fx, fy, fz), f"0 0 {-fz / 2}", WHITE)
        out += link(child, body, fmass, box_inertia(fmass, fx, fy, fz), f"0 0 {-fz / 2}")
    out += joint(f"{prefix}_grip_centre_joint", "fixed", f"{prefix}_link7", f"{prefix}_grip_centre", f"0 0 {GRIP_CENTRE_Z}")
    out += link(f"{prefix}_grip_centre")
    return out


def urdf() -> str:
    out = '<?xml version="1.0"?>\n<!-- Generated by make_urdf.py: edit that file, not this one. -->\n'
    out += '<robot name="servicebot">\n'
    out += link("world")
    out += joint("base_x", "prismatic", "world", "base_x_link", "0 0 0", (1, 0, 0), (-50, 50), 2000, 1.0)
    out += link("base_x_link", mass=0.1)
    out += joint("base_y", "prismatic", "base_x_link", "base_y_link", "0 0 0", (0, 1, 0), (-50, 50), 2000, 1.0)
    out += link("base_y_link", mass=0.1)
    out += joint("base_yaw", "continuous", "base_y_link", "base_link", "0 0 0", (0, 0, 1), (-1e9, 1e9), 2000, 2.0)
    # Base: body box centred 0.235 m above the floor; wheels and casters are visual only (the virtual
    # joints carry the base, so nothing rubs on the floor).
    base = shape("box", (0.42, 0.42, 0.20), "0 0 0.235", DARK)
    for y in (0.24, -0.24):
        base += shape("cylinder", (0.06, 0.04), f"0 {y} 0.065", "0.1 0.1 0.1 1", collide=False, rpy=f"{math.pi / 2} 0 0")
    for x in (0.24, -0.24):
        base += shape("sphere", (0.06,), f"{x} 0 0.06", "0.1 0.1 0.1 1", collide=False)
    out += link("base_link", base, 30.0, box_inertia(30.0, 0.42, 0.42, 0.2), "0 0 0.235")
    out += joint("laser_joint", "fixed", "base_link", "laser_link", "0.17 0 0.44")
    out += link("laser_link", shape("cylinder", (0.04, 0.07), "0 0 -0.02", "0.2 0.2 0.2 1"), 0.2, cylinder_inertia(0.2, 0.04, 0.07))
    # Torso column from the top of the base to the spine.
    top = TORSO_Z + SPINE_Z
    column_h = top - 0.335
    out += joint("torso_joint", "fixed", "base_link", "torso_link", "0 0 0")
    torso = shape("box", (0.14, 0.22, column_h), f"-0.02 0 {0.335 + column_h / 2}", GREY)
    torso += shape("box", (0.16, 0.36, 0.12), f"-0.02 0 {top - 0.06}", GREY)
    out += link("torso_link", torso, 8.0, box_inertia(8.0, 0.14, 0.22, column_h), f"0 0 {0.335 + column_h / 2}")
    out += joint("spine_joint", "fixed", "torso_link", "spine_link", f"0 0 {top}")
    out += link("spine_link", mass=0.5, ixyz=box_inertia(0.5, 0.1, 0.1, 0.05))
    # Head: pan 0.10 m above the spine, tilt 0.06 m above pan, camera 0.065 m above tilt.
    out += joint("head_pan", "revolute", "spine_link", "head_pan_link", "0 0 0.10", (0, 0, 1), (-3.14, 3.14), 5.0, 3.0)
    out += link("head_pan_link", shape("cylinder", (0.03, 0.06), "0 0 0.03", GREY), 0.3, cylinder_inertia(0.3, 0.03, 0.06))
    out += joint("head_tilt", "revolute", "head_pan_link", "head_tilt_link", "0 0 0.06", (0, -1, 0), (-1.2, 1.0), 5.0, 3.0)
    head = shape("box", (0.08, 0.20, 0.06), "0.0 0 0.04", WHITE)
    out += link("head_tilt_link", head, 0.5, box_inertia(0.5, 0.08, 0.2, 0.06), "0 0 0.04")
    out += joint("camera_joint", "fixed", "head_tilt_link", "camera_link", "0.045 0 0.065")
    out += link("camera_link", shape("box", (0.03, 0.16, 0.03), "0 0 0", DARK, collide=False))
    out += joint("camera_optical_joint", "fixed", "camera_link", "camera_optical_frame", "0 0 0",
                 rpy=f"{-math.pi / 2} 0 {-math.pi / 2}")
    out += link("camera_optical_frame")
    out += arm("left")
    out += arm("right")
    return out + "</robot>\n"


if __name__ == "__main__":
    (HERE / "servicebot.urdf").write_text(urdf())
    print(f"wrote {HERE / 'servicebot.urdf'}")
