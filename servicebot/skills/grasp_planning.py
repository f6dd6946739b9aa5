"""Grasp, place and hand-over poses for a two-finger gripper and an upright cylinder, in base_link.

The gripper. The grip centre frame (``la_grip_centre`` / ``ra_grip_centre``, 0.13 m below joint 7) has its
-z axis pointing from the wrist through the fingers (the approach direction) and its y axis along the line
the two fingers close on. The fingers are 0.09 m plates from 0.06 to 0.15 m below joint 7, 0.04 m wide
across the closing plane; the palm ends 0.07 m below joint 7.

Grasping a standing cylinder (a can, a tube of crisps) means the fingers must close horizontally on its
sides, so the grip y axis is horizontal. Two families of grasp do that:

- frontal: the approach is horizontal, d = (cos a, sin a, 0); grip z = -d, grip y = (-sin a, cos a, 0),
  grip x = y x z = up. The yaw a points from the shoulder at the object (the arm's natural reach), or
  close to it. The grip centre sits at the cylinder's axis, ``depth`` beyond its centre, at a height that
  keeps the wrist and the fingers' lower edge clear of the surface.
- top-down: the approach is d = (0, 0, -1); grip z = up, the closing line y horizontal (any yaw), the grip
  centre 3 cm below the object's top, so the palm stays above it.

A ball (``Cylinder.round``: the apple) is touched by the flat finger plates only at its equator. Any
approach whose closing line is horizontal grips it there, so it is first approached tilted down
(``frontal_rotation(yaw, pitch=...)``: the hand turned about its closing line, the plates still vertical)
with the grip centre at the ball's centre: the forearm and wrist then stay well above the surface it lies
on. The place puts it down with the same tilt, so it keeps its orientation.

A grasp is a sequence of poses: pre-grasp (``approach_distance`` back along d), grasp, then lift (straight
up). Each pose is solved by Newton-Raphson IK (servicebot.skills.inverse_kinematics) as a full 6-DoF target
and the straight lines between them by the Cartesian line follower (servicebot.skills.trajectory), so a
plan is only returned when the whole motion is feasible within the joint limits. Candidates are tried in
order (frontal at a few yaws and both rolls of the hand - the gripper is symmetric under a half turn about
its axis - then top-down), and the first feasible one wins: the cheapest reliable grasp for the object.

Placing reverses the grasp: the grip centre goes to a point above the new spot at the height that puts the
object's bottom on the surface (the grip's height above the object's bottom is known from the grasp), a
little above it; the arm lowers along a line that ends below the surface (the controller stops on contact),
opens, and retreats back along the approach axis and up. A hand-over holds the object out in front of the
robot at a person's hand height.

Which arm: the arm on the object's side of the robot reaches it without crossing the body; the course
uses the left arm for the pringles and the right for the drink, which decides only when the object is
near the middle. If the preferred arm has no feasible plan, the other one is tried.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from servicebot.skills.inverse_kinematics import NewtonRaphsonIK
from servicebot.skills.steps import Steps, run_steps
from servicebot.skills.trajectory import CartesianPath, cartesian_line

#: Shoulder (joint 1) positions in base_link: the arms hang from the spine at y = +-0.195.
SHOULDER = {"left": np.array([0.0, 0.195, 1.12]), "right": np.array([0.0, -0.195, 1.12])}
#: The course's arm for each object (robot.md: left for the pringles, right for the drink).
COURSE_ARM = {"pringles": "left", "drink": "right"}
FINGER_BELOW_GRIP = 0.02       # m: finger tips below the grip centre along the approach
FINGER_HALF_WIDTH = 0.02       # m: half the finger plates' width (across the closing plane)
PALM_ABOVE_GRIP = 0.06         # m: palm's end above the grip centre along the approach
WRIST_RADIUS = 0.035           # m: the forearm and wrist links
UP = np.array([0.0, 0.0, 1.0])


class GraspPlanningError(RuntimeError):
    """No feasible grasp (or place) plan; the message says what was tried."""


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder: centre (x, y, z) in base_link, radius and height (m)."""

    centre: tuple[float, float, float]
    radius: float
    height: float
    #: A ball (an apple) rather than a can: the fingers' flat plates touch it only at its equator, so
    #: the grasp closes there (see ``frontal_grasp_height``).
    round: bool = False

    @property
    def bottom(self) -> float:
        return float(self.centre[2] - self.height / 2)

    @property
    def top(self) -> float:
        return float(self.centre[2] + self.height / 2)


@dataclass
class GraspSettings:
    approach_distance: float = 0.10   # m, pre-grasp back along the approach
    lift_height: float = 0.10         # m, straight up after closing
    depth: float = 0.01               # m, grip centre beyond the object's axis (frontal): deeper in the hand
    min_height: float = 0.065         # m, grip centre at least this far above the object's bottom (frontal)
    max_height: float = 0.10          # m, and at most this far (grasp long objects low: less tipping torque)
    top_down_below_top: float = 0.03  # m, top-down grip centre below the object's top
    round_above_equator: float = 0.012  # m, frontal grip centre above a ball's equator (< FINGER_HALF_WIDTH)
    frontal_yaws: tuple[float, ...] = (0.0, -0.3, 0.3, 0.6, -0.6)   # rad, offsets from the shoulder's bearing
    round_pitches: tuple[float, ...] = (0.4, 0.6)   # rad: a ball is first approached from above the front
    step: float = 0.01                # m between Cartesian waypoints
    max_joint_jump: float = 0.3       # rad between consecutive waypoints
    place_clearance: float = 0.01     # m, release height above the surface ...
    place_overshoot: float = 0.03     # m, the lowering line ends this far below the release (stop on contact)
    place_above: float = 0.08         # m, pre-place height above the release
    retreat_distance: float = 0.10    # m back along the approach after releasing


@dataclass
class GraspPlan:
    """A feasible grasp: poses (4x4 grip centre in base_link) and the joint motions between them."""

    arm: str
    kind: str                          # "frontal" or "top_down"
    approach: np.ndarray               # unit approach direction in base_link
    pre_grasp: np.ndarray
    grasp: np.ndarray
    lift: np.ndarray
    q_pre_grasp: np.ndarray
    approach_path: list[np.ndarray]    # joint vectors pre-grasp -> grasp
    lift_path: list[np.ndarray]        # joint vectors grasp -> lift
    grip_above_bottom: float           # m: grip centre height above the object's bottom at the grasp
    tried: list[str] = field(default_factory=list)

    @property
    def pitch(self) -> float:
        """How far the approach points below the horizontal (rad): the place keeps it, so the object keeps
        its orientation (a ball turned in the hand would be put down turned)."""
        return float(math.asin(np.clip(-self.approach[2], -1.0, 1.0))) if self.kind == "frontal" else 0.0

    @property
    def q_grasp(self) -> np.ndarray:
        return self.approach_path[-1]

    @property
    def q_lift(self) -> np.ndarray:
        return self.lift_path[-1]


@dataclass
class PlacePlan:
    arm: str
    kind: str
    spot: np.ndarray                   # (x, y) of the object's centre on the surface, base_link
    pre_place: np.ndarray
    release: np.ndarray
    q_pre_place: np.ndarray
    lower_path: list[np.ndarray]       # pre-place -> below the release (stop on contact)
    retreat_path: list[np.ndarray]     # release -> back along the approach and up
    release_index: int                 # index in lower_path of the release pose itself


# ------------------------------------------------------------------------------------------ orientation
def frontal_rotation(yaw: float, flip: bool = False, pitch: float = 0.0) -> np.ndarray:
    """Grip-centre rotation approaching along yaw (tilted ``pitch`` rad downward), fingers closing
    horizontally. Tilting turns the hand about its closing line, so the finger plates stay vertical."""
    d = np.array([math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), -math.sin(pitch)])
    z = -d
    y = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    if flip:
        y = -y
    x = np.cross(y, z)
    return np.column_stack([x, y, z])


def top_down_rotation(yaw: float) -> np.ndarray:
    """Grip-centre rotation approaching straight down, fingers closing along (-sin yaw, cos yaw, 0)."""
    z = UP.copy()
    y = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    x = np.cross(y, z)
    return np.column_stack([x, y, z])


def pose(rotation: np.ndarray, position: Sequence[float]) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


def approach_direction(grip_pose: np.ndarray) -> np.ndarray:
    """The approach direction (grip -z) of a grip-centre pose."""
    return -np.asarray(grip_pose)[:3, 2]


def shoulder_bearing(arm: str, xy: Sequence[float]) -> float:
    """Yaw of the horizontal line from the arm's shoulder to the point (x, y)."""
    s = SHOULDER[arm]
    return math.atan2(xy[1] - s[1], xy[0] - s[0])


# ------------------------------------------------------------------------------------------ arm choice
def arm_order(object_name: str, centre: Sequence[float], preference: str = "auto", side_band: float = 0.03) -> list[str]:
    """Arms to try, best first: the requested one, else the one on the object's side (the course's choice
    for an object within ``side_band`` of the middle), then the other arm."""
    if preference in ("left", "right"):
        return [preference]
    if preference != "auto":
        raise ValueError(f"unknown arm '{preference}'; use auto, left or right")
    y = float(centre[1])
    if abs(y) <= side_band:
        first = COURSE_ARM.get(object_name, "left" if y >= 0 else "right")
    else:
        first = "left" if y > 0 else "right"
    return [first, "right" if first == "left" else "left"]


# ------------------------------------------------------------------------------------------ reach
def sidestep_for_reach(centre: Sequence[float], lane: float = 0.15, band: float = 0.25) -> float:
    """How far the base should move sideways (m, + to its left) before grasping an object at ``centre``.

    The arms reach best straight ahead of their shoulders (y = +-0.195): the desk and table locations put
    an object about 0.15 m to one side. An object further out than ``band`` (an apple at the far end of
    the kitchen counter, 0.5 m to the left) is beyond a comfortable reach of either arm, so the base first
    shifts along the surface until the object is ``lane`` to the side of the nearer arm. Zero when it is
    already within the band.
    """
    y = float(centre[1])
    if abs(y) <= band:
        return 0.0
    return y - math.copysign(lane, y)


# ------------------------------------------------------------------------------------------ grasp
def frontal_grasp_height(cylinder: Cylinder, settings: GraspSettings) -> float:
    """Grip centre height: the middle of the object, kept within [min_height, max_height] above its bottom.

    A ball is different: a vertical finger plate touches it only at its equator, and only while the
    equator lies within the plate's width (FINGER_HALF_WIDTH either side of the grip centre). Closing
    above the equator with the plate's lower edge still on it keeps the contact normals horizontal (no
    squeeze pushing the ball down into the surface) while lifting the wrist as far as possible off it.
    """
    if cylinder.round:
        return float(cylinder.centre[2]) + settings.round_above_equator
    return cylinder.bottom + float(np.clip(cylinder.height / 2, settings.min_height, settings.max_height))


def grasp_candidates(cylinder: Cylinder, arm: str, settings: GraspSettings) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(kind, rotation, grip position) in the order they are tried."""
    centre = np.asarray(cylinder.centre, dtype=float)
    out = []
    bearing = shoulder_bearing(arm, centre[:2])
    if cylinder.round:
        # A ball can be held around any great circle through its equator points: approaching tilted down,
        # the forearm and wrist stay well above the surface (on the 0.9 m kitchen counter a level approach
        # brings the wrist within millimetres of its top). The grip centre is the ball's centre.
        for pitch in settings.round_pitches:
            for offset in settings.frontal_yaws:
                for flip in (False, True):
                    out.append(("frontal", frontal_rotation(bearing + offset, flip, pitch), centre.copy()))
    z = frontal_grasp_height(cylinder, settings)
    for offset in settings.frontal_yaws:
        yaw = bearing + offset
        d = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        position = np.array([centre[0], centre[1], z]) + settings.depth * d
        for flip in (False, True):
            out.append(("frontal", frontal_rotation(yaw, flip), position))
    # Top-down: fingers 3 cm below a can's top; around a ball's equator.
    z_top = float(cylinder.centre[2]) if cylinder.round else cylinder.top - settings.top_down_below_top
    for yaw in (bearing, bearing + math.pi / 2):
        out.append(("top_down", top_down_rotation(yaw), np.array([centre[0], centre[1], z_top])))
    return out


def plan_grasp(solver: NewtonRaphsonIK, cylinder: Cylinder, arm: str, seed: Sequence[float],
               settings: GraspSettings | None = None) -> GraspPlan:
    """The first feasible grasp of ``cylinder`` with ``arm`` (solver is that arm's IK); raises if none."""
    return run_steps(plan_grasp_steps(solver, cylinder, arm, seed, settings))


def plan_grasp_steps(solver: NewtonRaphsonIK, cylinder: Cylinder, arm: str, seed: Sequence[float],
                     settings: GraspSettings | None = None) -> Steps[GraspPlan]:
    """:func:`plan_grasp`, yielding after each candidate (see :mod:`servicebot.skills.steps`)."""
    settings = settings or GraspSettings()
    tried = []
    for kind, rotation, position in grasp_candidates(cylinder, arm, settings):
        grasp = pose(rotation, position)
        d = approach_direction(grasp)
        pre = pose(rotation, position - settings.approach_distance * d)
        label = f"{kind} approach ({d[0]:.2f}, {d[1]:.2f}, {d[2]:.2f})"
        first = yield from solver.solve_steps(pre, seed=np.asarray(seed, dtype=float), rng=0)
        if not first.success:
            tried.append(f"{label}: pre-grasp unreachable")
            continue
        line = cartesian_line(solver, pre, position, first.q, settings.step, settings.max_joint_jump)
        if not line.success:
            tried.append(f"{label}: approach {line.reason}")
            continue
        lift = grasp.copy()
        lift[2, 3] += settings.lift_height
        up = cartesian_line(solver, grasp, lift[:3, 3], line.joint_path[-1], settings.step, settings.max_joint_jump)
        if not up.success:
            tried.append(f"{label}: lift {up.reason}")
            continue
        return GraspPlan(arm, kind, d, pre, grasp, lift, line.joint_path[0], line.joint_path, up.joint_path,
                         float(position[2] - cylinder.bottom), tried)
    raise GraspPlanningError(f"no feasible grasp with the {arm} arm for the object at "
                             f"{np.round(cylinder.centre, 3).tolist()} (base_link): " + "; ".join(tried))


# ------------------------------------------------------------------------------------------ place
def choose_place_spot(area_corners: np.ndarray, arm: str, keep_away: Sequence[Sequence[float]] = (),
                      reach: float = 0.45, clearance: float = 0.12, lateral: float = 0.1) -> np.ndarray:
    """Where on a surface to put the object down (x, y in base_link).

    ``area_corners`` (4, 2) is the usable area of the surface in base_link (a convex quadrilateral). The spot
    is the point of the area nearest to a comfortable reach in front of the arm's shoulder (``reach``
    ahead, ``lateral`` outward), moved along the surface's front to stay ``clearance`` away from objects
    already there (``keep_away``, their (x, y)).
    """
    corners = np.asarray(area_corners, dtype=float)
    sign = 1.0 if arm == "left" else -1.0
    wish = np.array([reach, SHOULDER[arm][1] + sign * lateral])
    candidates = [wish + np.array([0.0, sign * k * 0.04]) for k in range(0, 8)]
    candidates += [wish + np.array([0.0, -sign * k * 0.04]) for k in range(1, 8)]
    best, best_cost = None, math.inf
    for c in candidates:
        spot = _nearest_in_polygon(corners, c)
        gap = min((float(np.linalg.norm(spot - np.asarray(o, dtype=float)[:2])) for o in keep_away), default=math.inf)
        if gap < clearance:
            continue
        cost = float(np.linalg.norm(spot - wish))
        if cost < best_cost:
            best, best_cost = spot, cost
    if best is None:
        raise GraspPlanningError("the surface has no free spot within reach (all candidates are within "
                                 f"{clearance} m of an object already there)")
    return best


def _nearest_in_polygon(corners: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The point of the convex polygon ``corners`` (in order) nearest to ``point``."""
    if _inside(corners, point):
        return point.copy()
    best, best_d = None, math.inf
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        ab = b - a
        t = float(np.clip(np.dot(point - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0))
        q = a + t * ab
        d = float(np.linalg.norm(q - point))
        if d < best_d:
            best, best_d = q, d
    # A hair inside, so the spot is on the surface and not on its boundary.
    centre = corners.mean(axis=0)
    return best + 1e-3 * (centre - best) / max(np.linalg.norm(centre - best), 1e-9)


def _inside(corners: np.ndarray, point: np.ndarray) -> bool:
    signs = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        cross = (b[0] - a[0]) * (point[1] - a[1]) - (b[1] - a[1]) * (point[0] - a[0])
        signs.append(cross)
    signs = np.array(signs)
    return bool(np.all(signs >= 0) or np.all(signs <= 0))


def plan_place(solver: NewtonRaphsonIK, arm: str, spot: Sequence[float], surface_height: float,
               grip_above_bottom: float, kind: str, seed: Sequence[float],
               settings: GraspSettings | None = None, pitch: float = 0.0) -> PlacePlan:
    """Put the held object down with its centre over ``spot`` (x, y) and its bottom on the surface; a
    frontal grasp is put down with the hand tilted by the grasp's ``pitch``."""
    return run_steps(plan_place_steps(solver, arm, spot, surface_height, grip_above_bottom, kind, seed, settings,
                                      pitch))


def plan_place_steps(solver: NewtonRaphsonIK, arm: str, spot: Sequence[float], surface_height: float,
                     grip_above_bottom: float, kind: str, seed: Sequence[float],
                     settings: GraspSettings | None = None, pitch: float = 0.0) -> Steps[PlacePlan]:
    """:func:`plan_place`, yielding after each candidate (see :mod:`servicebot.skills.steps`)."""
    settings = settings or GraspSettings()
    spot = np.asarray(spot, dtype=float)
    z_release = surface_height + grip_above_bottom + settings.place_clearance
    bearing = shoulder_bearing(arm, spot)
    if kind == "top_down":
        rotations = [top_down_rotation(bearing), top_down_rotation(bearing + math.pi / 2)]
    else:
        rotations = [frontal_rotation(bearing + o, f, pitch) for o in settings.frontal_yaws for f in (False, True)]
    tried = []
    for rotation in rotations:
        d = -rotation[:, 2]
        offset = settings.depth * d if kind != "top_down" and abs(pitch) < 1e-6 else np.zeros(3)
        offset[2] = 0.0
        release = pose(rotation, [spot[0] + offset[0], spot[1] + offset[1], z_release])
        pre = release.copy()
        pre[2, 3] += settings.place_above
        first = yield from solver.solve_steps(pre, seed=np.asarray(seed, dtype=float), rng=0)
        if not first.success:
            tried.append("pre-place unreachable")
            continue
        bottom = release[:3, 3] - np.array([0.0, 0.0, settings.place_overshoot])
        down = cartesian_line(solver, pre, bottom, first.q, settings.step, settings.max_joint_jump)
        if not down.success:
            tried.append(f"lowering {down.reason}")
            continue
        release_index = int(round(settings.place_above / settings.step))
        release_index = min(release_index, len(down.joint_path) - 1)
        back = release[:3, 3] - settings.retreat_distance * d + np.array([0.0, 0.0, 0.03])
        out = cartesian_line(solver, release, back, down.joint_path[release_index], settings.step,
                             settings.max_joint_jump)
        if not out.success:
            tried.append(f"retreat {out.reason}")
            continue
        return PlacePlan(arm, kind, spot, pre, release, first.q, down.joint_path, out.joint_path, release_index)
    raise GraspPlanningError(f"no feasible place with the {arm} arm at {np.round(spot, 3).tolist()} "
                             f"(surface at {surface_height:.2f} m): " + "; ".join(tried))


# ------------------------------------------------------------------------------------------ hand-over
HAND_OVER_HEIGHT = 1.0     # m: a standing person's hand, where they take an object from


def hand_over_pose(arm: str, height: float = HAND_OVER_HEIGHT, reach: float = 0.5) -> np.ndarray:
    """Grip-centre pose holding the object out in front of the robot (frontal grasp orientation)."""
    y = SHOULDER[arm][1] * 0.6
    return pose(frontal_rotation(0.0), [reach, y, height])


def plan_hand_over(solver: NewtonRaphsonIK, arm: str, seed: Sequence[float], height: float = HAND_OVER_HEIGHT) -> np.ndarray:
    """Joint vector of the hand-over pose (tries a few reaches and both hand rolls); raises if none."""
    return run_steps(plan_hand_over_steps(solver, arm, seed, height))


def plan_hand_over_steps(solver: NewtonRaphsonIK, arm: str, seed: Sequence[float],
                         height: float = HAND_OVER_HEIGHT) -> Steps[np.ndarray]:
    """:func:`plan_hand_over`, yielding after each IK solve (see :mod:`servicebot.skills.steps`)."""
    for reach in (0.5, 0.45, 0.55, 0.4):
        for flip in (False, True):
            target = pose(frontal_rotation(0.0, flip), hand_over_pose(arm, height, reach)[:3, 3])
            result = yield from solver.solve_steps(target, seed=np.asarray(seed, dtype=float), rng=0)
            if result.success:
                return result.q
    raise GraspPlanningError(f"no hand-over pose for the {arm} arm at height {height:.2f} m")


CARRY_HEIGHT = 0.95        # m: grip height for driving with an object (its bottom above the tables)


def plan_carry(solver: NewtonRaphsonIK, arm: str, seed: Sequence[float], height: float = CARRY_HEIGHT) -> np.ndarray:
    """Joint vector holding the object upright close in front of the body, for driving."""
    return run_steps(plan_carry_steps(solver, arm, seed, height))


def plan_carry_steps(solver: NewtonRaphsonIK, arm: str, seed: Sequence[float],
                     height: float = CARRY_HEIGHT) -> Steps[np.ndarray]:
    """:func:`plan_carry`, yielding after each IK solve (see :mod:`servicebot.skills.steps`)."""
    sign = 1.0 if arm == "left" else -1.0
    for reach in (0.30, 0.33, 0.36, 0.40):
        for flip in (False, True):
            target = pose(frontal_rotation(0.0, flip), [reach, sign * 0.2, height])
            result = yield from solver.solve_steps(target, seed=np.asarray(seed, dtype=float), rng=0)
            if result.success:
                return result.q
    raise GraspPlanningError(f"no carry pose for the {arm} arm at height {height:.2f} m")


def plan_carry_between(solver: NewtonRaphsonIK, arm: str, seed: Sequence[float], highest: float, lowest: float,
                       step: float = 0.02) -> tuple[np.ndarray, float]:
    """The highest carry pose from ``highest`` down to ``lowest`` (m, every ``step``) that the arm reaches:
    (joint vector, grip height). Close to the body the hand reaches only so high (about 1.02 m)."""
    return run_steps(plan_carry_between_steps(solver, arm, seed, highest, lowest, step))


def plan_carry_between_steps(solver: NewtonRaphsonIK, arm: str, seed: Sequence[float], highest: float, lowest: float,
                             step: float = 0.02) -> Steps[tuple[np.ndarray, float]]:
    """:func:`plan_carry_between`, yielding after each IK solve (see :mod:`servicebot.skills.steps`)."""
    heights = list(np.arange(highest, lowest - 1e-9, -step)) if highest > lowest else []
    for height in [*heights, lowest]:
        try:
            return (yield from plan_carry_steps(solver, arm, seed, float(height))), float(height)
        except GraspPlanningError:
            continue
    raise GraspPlanningError(f"no carry pose for the {arm} arm between {lowest:.2f} and {highest:.2f} m")


# ------------------------------------------------------------------------------------------ sweeps
def grip_heights(solver: NewtonRaphsonIK, path: Sequence[Sequence[float]]) -> np.ndarray:
    """(k, 3) grip-centre positions along a joint path (for clearance checks)."""
    return np.array([solver.chain.fk(np.asarray(q, dtype=float))[:3, 3] for q in path])


def needs_raised_approach(solver: NewtonRaphsonIK, start: Sequence[float], goal: Sequence[float],
                          surface_height: float, front_x: float = 0.25, clearance: float = 0.03,
                          samples: int = 20) -> bool:
    """Whether a joint-space line start -> goal brings the wrist or grip below ``surface_height +
    clearance`` while ahead of ``front_x`` (where the surface may be)."""
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    for s in np.linspace(0.0, 1.0, samples):
        frames = solver.chain.fk_all(start + s * (goal - start))
        for frame in frames[-3:]:   # wrist joints and grip centre
            p = frame[:3, 3]
            if p[0] > front_x and p[2] < surface_height + clearance:
                return True
    return False


def cartesian_path_ok(path: CartesianPath) -> bool:
    return path.success and len(path.joint_path) > 0
