"""A tiny numpy ray caster for perception tests: RGB-D frames of cylinders, spheres and boxes on a table.

Every pixel's ray (through the pixel centre, integer + 0.5, like CameraIntrinsics) is intersected with the
shapes analytically; the nearest hit gives the depth along the optical axis, the surface normal gives
Lambertian shading. Frames use a world with z up; the camera pose is a 4x4 ``T_world_camera`` (optical frame:
z forward, x right, y down). Not a simulator: just known answers for tests and benchmarks.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from servicebot.skills.camera import CameraIntrinsics


@dataclass(frozen=True)
class Cylinder:
    center: tuple[float, float, float]  # centre of the cylinder (of its bounding volume)
    radius: float
    height: float
    color: tuple[float, float, float]  # RGB 0-1
    axis: str = "z"  # "z" standing, "x" or "y" lying along that world axis


@dataclass(frozen=True)
class Sphere:
    center: tuple[float, float, float]
    radius: float
    color: tuple[float, float, float]


@dataclass(frozen=True)
class Block:
    """An axis-aligned box."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    color: tuple[float, float, float]


@dataclass(frozen=True)
class Table:
    """A horizontal rectangle (the top of a desk) at height ``z``; the floor is z = 0 everywhere."""

    x_range: tuple[float, float]
    y_range: tuple[float, float]
    z: float
    color: tuple[float, float, float] = (0.55, 0.47, 0.40)


FLOOR_COLOR = (0.5, 0.5, 0.5)


def look_at(position, target) -> np.ndarray:
    """T_world_camera for a camera at ``position`` looking at ``target`` with image-up roughly world z."""
    position = np.asarray(position, dtype=float)
    z = np.asarray(target, dtype=float) - position
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    transform = np.eye(4)
    transform[:3, :3] = np.stack([x, y, z], axis=1)
    transform[:3, 3] = position
    return transform


def _rays(intrinsics: CameraIntrinsics, T_world_camera: np.ndarray):
    u = np.arange(intrinsics.width) + 0.5
    v = np.arange(intrinsics.height) + 0.5
    uu, vv = np.meshgrid(u, v)
    d_cam = np.stack([(uu - intrinsics.cx) / intrinsics.fx, (vv - intrinsics.cy) / intrinsics.fy,
                      np.ones_like(uu)], axis=-1)  # z = 1, so the ray parameter t is the depth
    d_world = d_cam @ T_world_camera[:3, :3].T
    return T_world_camera[:3, 3], d_world


def _hit_plane_z(o, d, z, x_range=None, y_range=None):
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (z - o[2]) / d[..., 2]
    p = o + t[..., None] * d
    ok = t > 1e-6
    if x_range is not None:
        ok &= (p[..., 0] >= x_range[0]) & (p[..., 0] <= x_range[1])
        ok &= (p[..., 1] >= y_range[0]) & (p[..., 1] <= y_range[1])
    normal = np.zeros_like(d)
    normal[..., 2] = 1.0
    return np.where(ok, t, np.inf), normal


def _hit_cylinder(o, d, cyl: Cylinder):
    axis_index = "xyz".index(cyl.axis)
    a_idx = [i for i in range(3) if i != axis_index]
    c = np.asarray(cyl.center, dtype=float)
    oc = o - c
    da, db = d[..., a_idx[0]], d[..., a_idx[1]]
    qa = da ** 2 + db ** 2
    qb = 2 * (oc[a_idx[0]] * da + oc[a_idx[1]] * db)
    qc = oc[a_idx[0]] ** 2 + oc[a_idx[1]] ** 2 - cyl.radius ** 2
    disc = qb ** 2 - 4 * qa * qc
    with np.errstate(invalid="ignore", divide="ignore"):
        t_side = (-qb - np.sqrt(disc)) / (2 * qa)
    along = oc[axis_index] + t_side * d[..., axis_index]
    side_ok = (disc >= 0) & (t_side > 1e-6) & (np.abs(along) <= cyl.height / 2)
    t_side = np.where(side_ok, t_side, np.inf)
    p = oc + np.where(side_ok, t_side, 0.0)[..., None] * d
    n_side = p.copy()
    n_side[..., axis_index] = 0
    n_side /= np.maximum(np.linalg.norm(n_side, axis=-1, keepdims=True), 1e-12)

    best_t, best_n = t_side, n_side
    for sign in (1.0, -1.0):  # the two caps
        with np.errstate(divide="ignore", invalid="ignore"):
            t_cap = (sign * cyl.height / 2 - oc[axis_index]) / d[..., axis_index]
        pc = oc + t_cap[..., None] * d
        radial = pc[..., a_idx[0]] ** 2 + pc[..., a_idx[1]] ** 2
        cap_ok = (t_cap > 1e-6) & (radial <= cyl.radius ** 2)
        t_cap = np.where(cap_ok, t_cap, np.inf)
        n_cap = np.zeros_like(d)
        n_cap[..., axis_index] = sign
        closer = t_cap < best_t
        best_t = np.where(closer, t_cap, best_t)
        best_n = np.where(closer[..., None], n_cap, best_n)
    return best_t, best_n


def _hit_sphere(o, d, sph: Sphere):
    oc = o - np.asarray(sph.center, dtype=float)
    qa = np.einsum("...i,...i->...", d, d)
    qb = 2 * d @ oc
    qc = oc @ oc - sph.radius ** 2
    disc = qb ** 2 - 4 * qa * qc
    with np.errstate(invalid="ignore"):
        t = (-qb - np.sqrt(disc)) / (2 * qa)
    ok = (disc >= 0) & (t > 1e-6)
    t = np.where(ok, t, np.inf)
    p = oc + np.where(ok, t, 0.0)[..., None] * d
    n = p / sph.radius
    return t, n


def _hit_block(o, d, blk: Block):
    lo = np.asarray(blk.center) - np.asarray(blk.size) / 2
    hi = np.asarray(blk.center) + np.asarray(blk.size) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lo - o) / d
        t2 = (hi - o) / d
    t_near = np.minimum(t1, t2)
    t_far = np.maximum(t1, t2)
    t_enter = np.nanmax(t_near, axis=-1)
    t_exit = np.nanmin(t_far, axis=-1)
    ok = (t_enter <= t_exit) & (t_enter > 1e-6)
    face = np.nanargmax(t_near, axis=-1)
    n = np.zeros_like(d)
    for k in range(3):
        sel = face == k
        n[..., k] = np.where(sel, -np.sign(d[..., k]), 0.0)
    return np.where(ok, t_enter, np.inf), n


def render(intrinsics: CameraIntrinsics, T_world_camera: np.ndarray, shapes: list, table: Table | None = None,
           light_direction=(0.3, 0.2, 1.0), ambient: float = 0.35, light_color=(1.0, 1.0, 1.0),
           depth_noise: float = 0.0,
           color_noise: float = 0.0, rng: np.random.Generator | int | None = 0):
    """Render (bgr uint8 (H, W, 3), depth float32 metres (H, W), labels int (H, W)) of the scene.

    ``labels`` holds the index of the shape seen at each pixel (-1: table, -2: floor); ``light_direction``
    points toward the light (world frame).
    """
    rng = np.random.default_rng(rng)
    o, d = _rays(intrinsics, T_world_camera)
    t, n = _hit_plane_z(o, d, 0.0)
    labels = np.full(t.shape, -2)
    colors = np.broadcast_to(np.asarray(FLOOR_COLOR, dtype=float), d.shape).copy()
    if table is not None:
        tt, tn = _hit_plane_z(o, d, table.z, table.x_range, table.y_range)
        closer = tt < t
        t, n = np.where(closer, tt, t), np.where(closer[..., None], tn, n)
        labels[closer] = -1
        colors[closer] = table.color
    for index, shape in enumerate(shapes):
        if isinstance(shape, Cylinder):
            st, sn = _hit_cylinder(o, d, shape)
        elif isinstance(shape, Sphere):
            st, sn = _hit_sphere(o, d, shape)
        else:
            st, sn = _hit_block(o, d, shape)
        closer = st < t
        t, n = np.where(closer, st, t), np.where(closer[..., None], sn, n)
        labels[closer] = index
        colors[closer] = shape.color
    light = np.asarray(light_direction, dtype=float)
    light /= np.linalg.norm(light)
    shade = ambient + (1 - ambient) * np.clip(n @ light, 0.0, 1.0)
    rgb = colors * shade[..., None] * np.asarray(light_color, dtype=float)
    if color_noise > 0:
        rgb = rgb + rng.normal(0.0, color_noise, rgb.shape)
    bgr = (np.clip(rgb, 0, 1)[..., ::-1] * 255).round().astype(np.uint8)
    depth = np.where(np.isfinite(t), t, 0.0)
    if depth_noise > 0:
        depth = depth + rng.normal(0.0, depth_noise, depth.shape) * (depth > 0)
    return bgr, depth.astype(np.float32), labels


def camera_frame_point(T_world_camera: np.ndarray, point_world) -> np.ndarray:
    """A world point in the camera's optical frame."""
    inverse = np.linalg.inv(T_world_camera)
    return inverse[:3, :3] @ np.asarray(point_world, dtype=float) + inverse[:3, 3]
