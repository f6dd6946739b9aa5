"""Manipulation behaviours: grasp an object, put it on a surface, hold it out to a person.

Registered: ``grasp {object, arm: auto|left|right}``, ``place_on {place | location}``, ``hand_over {}``,
``carry {}`` (tuck the held object in for driving), ``holding {}`` (condition: still in the hand; for a
``guard`` around the transport), ``prepare_arms {arm: left|right|both}`` and
``known_object_pose {object}`` (the stand-in for perception, below).

All three drive the arms through one mission service, ``arms`` (:class:`ArmDriver`, made on first use):
a 240 Hz computed-torque PID per arm (servicebot.skills.arm_control) run on every physics step through
``RobotInterface.on_physics_step``, fed with the measured joints and the arm's own model (gravity torques
and mass matrix, evaluated for both arms at once at 60 Hz). Behaviours tick at 20 Hz and only hand the
driver trajectories and wait for them; the grasp, place, carry and hand-over searches (many IK solves)
are spread over ticks (``grasp_planning.*_steps``, a few IK attempts per tick), so no tick stalls the
tree.
Once an arm has been commanded it stays under torque control for the rest of the mission (holding its
last set-point), so a held object stays held while the base drives.

The grasp is physical: open, approach along the gripper axis, close with a force limit until the fingers
stall on the object (contact felt from the finger joint, no ground truth), lift, hold. No constraint
attaches the object. An object too far to one side for either arm (the apple at the end of the kitchen
counter, 0.5 m left of the kitchen location) is first brought into reach by a sideways shift of the base
(turn, drive, turn back on odometry); a ball is grasped at its centre with the hand tilted down, and the
place keeps that tilt. Over a surface higher than the prepare pose's hand (the 0.9 m counter) the hand
is lifted above it before it reaches forward, and an object is lifted above it before it is carried over
the edge. Poses come from the blackboard, never from the simulator:

- ``detections/<object>`` (written by ``find_object``): {"base": [x, y, z] centre in base_link at detection
  time, "odom_pose": [x, y, yaw] odometry at that time, optional "height", "radius", "standing"}. The grasp
  moves the point into the current base frame with the odometry since then.
- ``manipulation/held`` (written by ``grasp``, read by ``place_on`` / ``hand_over``): {"object", "arm",
  "kind", "grip_above_bottom", "height"}.

``known_object_pose`` is a stand-in for ``find_object`` until perception exists: it writes the detection
from where the house file puts the object (the simulator spawns it exactly there), so a mission using
it is *not* perceiving anything; the grasp command says so in its JSON.
"""
from __future__ import annotations

import math
from typing import Any, Iterator

import numpy as np
import py_trees
from py_trees.common import Access, Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.registry import register
from servicebot.robot_spec import ARM_JOINTS, GRIPPER_CLOSED, GRIPPER_JOINT, GRIPPER_OPEN, PREPARE_POSE
from servicebot.skills import grasp_planning as gp
from servicebot.skills.arm_control import ArmController, ComputedTorqueGains, WaypointPath
from servicebot.skills.inverse_kinematics import NewtonRaphsonIK
from servicebot.skills.kinematics import arm_chain, load_robot
from servicebot.skills.trajectory import plan_joint_trajectory

GRIP_FORCE = 2.0            # N m per finger motor: ~25 N squeeze at the grip centre
#: rad: a finger stalled this far short of fully closed holds something; only fully closed is empty.
#: Measured: closing on nothing the finger reaches -0.300 (GRIPPER_CLOSED) within 0.25 s, and a dropped
#: object lets it snap there. Held objects stall it anywhere short of that: a drink gripped through its
#: axis at -0.07, one gripped at the fingertips creeps to -0.19 while lifted, and an apple squeezed
#: towards the fingertips while the base drives creeps to -0.25 with the fingers still touching it (a
#: margin of 0.12, then 0.05, called those drops).
CONTACT_MARGIN = 0.015
JOINT_SPEED = 1.0           # rad/s, gross motions
JOINT_ACCELERATION = 2.0    # rad/s^2
LINE_SPEED = 0.3            # rad/s in joint space along Cartesian lines (about 5 cm/s at the hand)
SETTLED = 0.03              # rad: an arm this close to its goal has arrived
HELD_KEY = "manipulation/held"
RAISE_ABOVE_SURFACE = 0.05  # m: hand this far above a high surface before reaching over it
HIGH_SURFACE_MARGIN = 0.02  # m: a surface this close below the prepare pose's hand (or above) counts as high
PLACE_SPEED = 0.4           # rad/s: arm moves with an object in the hand (slower: less swing)
SETTLE_BEFORE_LOWERING = 0.8  # s
COMPENSATE_DAMPING = True
MODEL_EVERY = 4             # physics steps between evaluations of the arms' G(q) and M(q) (60 Hz)


class ManipulationFailure(Exception):
    """A step of a manipulation script failed; the message is the behaviour's failure reason."""


# ------------------------------------------------------------------------------------------ the driver
class ArmDriver:
    """Both arms' controllers, run before every physics step (the mission service ``arms``)."""

    def __init__(self, robot, dt: float = 1.0 / 240.0):
        self.robot = robot
        self.dt = dt
        self.tree = load_robot()
        self.chains = {side: arm_chain(self.tree, side) for side in ARM_JOINTS}
        self.ik = {side: NewtonRaphsonIK(chain, seed=0) for side, chain in self.chains.items()}
        self.gains = ComputedTorqueGains.from_yaml()
        self.controllers: dict[str, ArmController] = {}
        self._state_index: dict[str, list[int]] | None = None  # arm joints' places in the joint state
        self._model: dict | None = None  # the last G(q), M(q) per arm, and how many steps ago
        self._model_age = 0
        self._remove = robot.on_physics_step(self._step)

    def close(self) -> None:
        self._remove()

    # --- state ----------------------------------------------------------------------------------
    def joint_positions(self, side: str) -> np.ndarray:
        joints = self.robot.joints.as_dict()
        return np.array([joints[n] for n in ARM_JOINTS[side]])

    def grip_opening(self, side: str) -> tuple[float, float]:
        """(position, velocity) of the gripper's driven finger joint."""
        state = self.robot.joints
        i = state.names.index(GRIPPER_JOINT[side])
        return float(state.position[i]), float(state.velocity[i])

    def grip_pose(self, side: str) -> np.ndarray:
        """Grip-centre pose in base_link from the measured joints (the robot's own kinematics)."""
        return self.chains[side].fk(self.joint_positions(side))

    # --- commands -------------------------------------------------------------------------------
    def controller(self, side: str) -> ArmController:
        if side not in self.controllers:
            chain = self.chains[side]
            damping = [self.tree.joints[n].damping for n in ARM_JOINTS[side]] if COMPENSATE_DAMPING else None
            ctrl = ArmController(ARM_JOINTS[side], chain.effort, self.dt, computed=self.gains, damping=damping)
            ctrl.hold(self.joint_positions(side))
            self.controllers[side] = ctrl
        return self.controllers[side]

    def move_to(self, side: str, goal, speed: float = JOINT_SPEED) -> float:
        """Joint-space move from the current set-point to ``goal``; returns its duration (s)."""
        ctrl = self.controller(side)
        start = ctrl.goal
        trajectory = plan_joint_trajectory(start, goal, speed, JOINT_ACCELERATION)
        ctrl.follow(trajectory, self.robot.time)
        return trajectory.duration

    def follow_path(self, side: str, waypoints, speed: float = LINE_SPEED) -> float:
        ctrl = self.controller(side)
        path = WaypointPath.at_speed([ctrl.goal, *waypoints], speed)
        ctrl.follow(path, self.robot.time)
        return path.duration

    def hold_here(self, side: str) -> None:
        self.controller(side).hold(self.joint_positions(side))

    def arrived(self, side: str, tolerance: float = SETTLED) -> bool:
        ctrl = self.controller(side)
        return ctrl.done(self.robot.time) and ctrl.error(self.joint_positions(side)) < tolerance

    # --- the 240 Hz loop ------------------------------------------------------------------------
    def _step(self, dt: float) -> None:
        if not self.controllers:
            return
        state = self.robot.joints
        if self._state_index is None:
            index = {n: i for i, n in enumerate(state.names)}
            self._state_index = {side: [index[n] for n in ARM_JOINTS[side]] for side in ARM_JOINTS}
        # The model terms change with the pose only: at the arms' speeds (<= 1 rad/s) they move less than
        # 0.02 rad between evaluations at 60 Hz, which the PID absorbs; the torque loop stays at 240 Hz.
        sides = tuple(self.controllers)
        if self._model is None or self._model_age >= MODEL_EVERY or tuple(self._model) != sides:
            self._model, self._model_age = self.robot.arms_dynamics(sides), 0
        self._model_age += 1
        model = self._model
        for side, ctrl in self.controllers.items():
            idx = self._state_index[side]
            gravity, mass = model[side]
            tau = ctrl.update(self.robot.time, state.position[idx], state.velocity[idx], gravity, mass)
            self.robot.arm_torques(side, tau)


def arm_driver(context) -> ArmDriver:
    driver = context.services.get("arms")
    if driver is None:
        driver = context.services["arms"] = ArmDriver(context.robot)
    return driver


# ------------------------------------------------------------------------------------------ helpers
def to_current_base(point_base, odom_then, odom_now) -> np.ndarray:
    """A point seen in base_link when the odometry read ``odom_then``, in base_link now (``odom_now``)."""
    x, y, yaw = odom_then
    c, s = math.cos(yaw), math.sin(yaw)
    px, py, pz = point_base
    world = np.array([x + c * px - s * py, y + s * px + c * py])
    x2, y2, yaw2 = odom_now
    c2, s2 = math.cos(yaw2), math.sin(yaw2)
    d = world - np.array([x2, y2])
    return np.array([c2 * d[0] + s2 * d[1], -s2 * d[0] + c2 * d[1], pz])


def map_to_base(points_xy, pose) -> np.ndarray:
    """Map-frame (x, y) points into base_link for a robot at ``pose`` (x, y, yaw)."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.atleast_2d(np.asarray(points_xy, dtype=float)) - np.array([x, y])
    return np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])


def robot_map_pose(context) -> np.ndarray:
    """Where the robot believes it is: a localization service's estimate, else the odometry."""
    localizer = context.services.get("localizer")
    pose = getattr(localizer, "estimate", None) if localizer is not None else None
    return np.asarray(pose if pose is not None else context.robot.odometry.pose, dtype=float)


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def blackboard_storage() -> dict:
    return py_trees.blackboard.Blackboard.storage


class ScriptedBehaviour(MissionBehaviour):
    """A behaviour whose work is a generator: it yields while waiting, returns when done, raises
    ManipulationFailure to fail. Every wait has a sim-time deadline."""

    def initialise(self) -> None:
        self._script: Iterator[None] | None = self.script()

    def script(self) -> Iterator[None]:  # pragma: no cover - overridden
        raise NotImplementedError
        yield

    def update(self) -> Status:
        try:
            next(self._script)
            return Status.RUNNING
        except StopIteration:
            return Status.SUCCESS
        except ManipulationFailure as failure:
            return self.fail(str(failure))

    def wait_for(self, condition, seconds: float, what: str) -> Iterator[None]:
        deadline = self.context.now + seconds
        while not condition():
            if self.context.now > deadline:
                raise ManipulationFailure(f"{what} took longer than {seconds:g} s")
            yield

    def pause(self, seconds: float) -> Iterator[None]:
        until = self.context.now + seconds
        while self.context.now < until:
            yield

    def move(self, arms: ArmDriver, side: str, duration: float, what: str, tolerance: float = SETTLED):
        self.event("arm_motion", arm=side, motion=what, duration=round(duration, 2))
        try:
            yield from self.wait_for(lambda: arms.arrived(side, tolerance), duration + 2.0, what)
        except ManipulationFailure:
            error = arms.controller(side).goal - arms.joint_positions(side)
            raise ManipulationFailure(f"{what}: the {side} arm stopped {np.max(np.abs(error)):.2f} rad short of its "
                                      f"goal (joint errors {np.round(error, 2).tolist()})") from None

    def bb_write(self, key: str, value: Any) -> None:
        if not self.blackboard.is_registered(key=key, access=Access.WRITE):
            self.blackboard.register_key(key=key, access=Access.WRITE)
        self.blackboard.set(key, value)

    def bb_read(self, key: str, default: Any = None) -> Any:
        if not self.blackboard.is_registered(key=key, access=Access.READ):
            self.blackboard.register_key(key=key, access=Access.READ)
        return self.blackboard.get(key) if self.blackboard.exists(key) else default


# ------------------------------------------------------------------------------------------ grasp
@register
class Grasp(ScriptedBehaviour):
    """Grasp an upright object seen by find_object, lift it and hold it (success: held after the lift)."""

    NAME = "grasp"
    PARAMS = {"object": Param(str, kind="object", help="the object to grasp"),
              "arm": Param(str, default="auto", help="auto | left | right"),
              "hold_seconds": Param(float, default=2.5, help="hold the object up this long before succeeding")}

    def script(self) -> Iterator[None]:
        name = self.params["object"]
        if self.params["arm"] not in ("auto", "left", "right"):
            raise ManipulationFailure(f"unknown arm '{self.params['arm']}'; use auto, left or right")
        detection = self.bb_read(f"detections/{name}")
        if detection is None:
            raise ManipulationFailure(f"no detection of the {name} on the blackboard; run find_object first")
        if detection.get("standing", True) is False:
            raise ManipulationFailure(f"the {name} is lying down; only upright objects can be grasped")
        catalog = self.context.house.catalog.get(name)
        radius = float(detection.get("radius") or (catalog.radius if catalog else 0.033))
        height = float(detection.get("height") or (catalog.height if catalog else 0.12))
        robot = self.context.robot
        round_ = detection.get("pose") == "round" or (catalog is not None and catalog.shape == "sphere")
        seen_from = detection.get("odom_pose", robot.odometry.pose)
        centre = to_current_base(detection["base"], seen_from, robot.odometry.pose)
        shift = gp.sidestep_for_reach(centre)
        if shift:
            # Out of either arm's reach to the side: move the base along the surface first.
            self.event("sidestep", object=name, metres=round(shift, 3))
            yield from self.sidestep(shift)
            centre = to_current_base(detection["base"], seen_from, robot.odometry.pose)
        cylinder = gp.Cylinder(tuple(centre), radius, height, round=round_)
        arms = arm_driver(self.context)
        plan, reasons = None, []
        for side in gp.arm_order(name, centre, self.params["arm"]):
            try:
                plan = yield from gp.plan_grasp_steps(arms.ik[side], cylinder, side, PREPARE_POSE[side])
                break
            except gp.GraspPlanningError as error:
                reasons.append(str(error))
        if plan is None:
            raise ManipulationFailure("; ".join(reasons))
        side = plan.arm
        self.event("grasp_plan", object=name, arm=side, grasp=plan.kind, centre=np.round(centre, 3).tolist())
        robot.gripper(side, GRIPPER_OPEN, GRIP_FORCE)
        yield from self.reach_pre_grasp(arms, side, plan, cylinder.bottom)
        yield from self.move(arms, side, arms.follow_path(side, plan.approach_path), "the approach", 0.05)
        # Close with a force limit until the fingers stall on the object.
        robot.gripper(side, GRIPPER_CLOSED, GRIP_FORCE)
        yield from self.pause(0.3)
        yield from self.wait_for(lambda: abs(arms.grip_opening(side)[1]) < 0.05, 2.0, "closing the gripper")
        yield from self.pause(0.2)
        if not hand_holds(robot, side):
            robot.gripper(side, GRIPPER_OPEN, GRIP_FORCE)
            yield from self.pause(0.4)
            yield from self.move(arms, side, arms.follow_path(side, plan.approach_path[::-1]), "backing off", 0.1)
            raise ManipulationFailure(f"the gripper closed on nothing: the {name} was not between the fingers")
        # Where the hand really closed (it may sag below the plan): the place needs the object's bottom.
        grip_above_bottom = float(arms.grip_pose(side)[2, 3] - cylinder.bottom)
        yield from self.move(arms, side, arms.follow_path(side, plan.lift_path), "the lift", 0.08)
        held_since = self.context.now
        while self.context.now - held_since < self.params["hold_seconds"]:
            if not hand_holds(robot, side):
                raise ManipulationFailure(f"the {name} slipped out of the {side} gripper")
            yield
        self.bb_write(HELD_KEY, {"object": name, "arm": side, "kind": plan.kind, "height": height,
                                 "grip_above_bottom": grip_above_bottom, "pitch": plan.pitch})
        self.event("grasped", object=name, arm=side, grasp=plan.kind)

    def sidestep(self, shift: float, speed: float = 0.15, turn_rate: float = 0.8) -> Iterator[None]:
        """Move the base ``shift`` m to its left (right if negative) and face the same way again: turn a
        quarter turn, drive straight, turn back, each closed on the odometry (a differential base cannot
        strafe)."""
        robot = self.context.robot
        heading = float(robot.odometry.pose[2])
        side = math.copysign(math.pi / 2, shift)
        yield from self.turn_to(heading + side, turn_rate)
        start = robot.odometry.pose[:2].copy()
        deadline = self.context.now + 3.0 * abs(shift) / speed + 2.0
        while math.hypot(*(robot.odometry.pose[:2] - start)) < abs(shift) - 0.005:
            if self.context.now > deadline:
                robot.stop()
                raise ManipulationFailure(f"could not move {abs(shift):.2f} m sideways to reach the object (blocked?)")
            remaining = abs(shift) - math.hypot(*(robot.odometry.pose[:2] - start))
            error = _wrap(heading + side - float(robot.odometry.pose[2]))
            robot.drive(min(speed, max(0.04, 1.5 * remaining)), 2.0 * error)
            yield
        robot.stop()
        yield from self.turn_to(heading, turn_rate)

    def turn_to(self, yaw: float, rate: float, tolerance: float = 0.01) -> Iterator[None]:
        robot = self.context.robot
        deadline = self.context.now + 10.0
        while abs(_wrap(yaw - float(robot.odometry.pose[2]))) > tolerance:
            if self.context.now > deadline:
                robot.stop()
                raise ManipulationFailure("turning the base before the grasp took longer than 10 s")
            error = _wrap(yaw - float(robot.odometry.pose[2]))
            robot.drive(0.0, float(np.clip(2.0 * error, -rate, rate)))
            yield
        robot.stop()
        yield from self.pause(0.3)

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.context.robot is not None:
            self.context.robot.stop()

    def reach_pre_grasp(self, arms: ArmDriver, side: str, plan: gp.GraspPlan, surface: float) -> Iterator[None]:
        """From wherever the arm is: via the prepare pose (hand up in front of the body), over the surface if
        the straight joint move would dip into it, to the pre-grasp pose."""
        ik = arms.ik[side]
        prepare = np.asarray(PREPARE_POSE[side], dtype=float)
        yield from self.move(arms, side, arms.move_to(side, prepare), "raising the arm")
        here = prepare
        if ik.chain.fk(prepare)[2, 3] < surface + HIGH_SURFACE_MARGIN:
            # A surface above the prepare pose's hand (the kitchen counter): lift the hand above it while
            # it is still behind the surface's edge, or the forward reach drives the hand into that edge.
            try:
                high = yield from gp.plan_carry_steps(ik, side, prepare, max(gp.CARRY_HEIGHT, surface + RAISE_ABOVE_SURFACE))
            except gp.GraspPlanningError:
                high = None
            if high is not None:
                yield from self.move(arms, side, arms.move_to(side, high), "lifting the hand above the surface")
                here = high
        if gp.needs_raised_approach(ik, here, plan.q_pre_grasp, surface, clearance=0.06):
            raised = plan.pre_grasp.copy()
            raised[2, 3] += 0.08
            over = ik.solve(raised, seed=plan.q_pre_grasp, rng=0)
            if over.success:
                yield from self.move(arms, side, arms.move_to(side, over.q), "reaching over the surface")
        yield from self.move(arms, side, arms.move_to(side, plan.q_pre_grasp, speed=0.6), "the pre-grasp pose", 0.02)


# ------------------------------------------------------------------------------------------ place
@register
class PlaceOn(ScriptedBehaviour):
    """Put the held object down, upright, on a surface in reach: lower until contact, open, retreat."""

    NAME = "place_on"
    PARAMS = {"place": Param(str, default="", kind="place", help="the surface (a place of the house)"),
              "location": Param(str, default="", kind="location", help="or: the surface this location faces")}

    def script(self) -> Iterator[None]:
        held = self.bb_read(HELD_KEY)
        if not held:
            raise ManipulationFailure("holding nothing (grasp first)")
        house = self.context.house
        place = self.params["place"]
        if not place:
            if not self.params["location"]:
                raise ManipulationFailure("give a place or a location to put the object on")
            place = house.location(self.params["location"]).place
            if place is None:
                raise ManipulationFailure(f"location '{self.params['location']}' faces no surface")
        surface = house.place(place)
        side, name = held["arm"], held["object"]
        if not still_holding(self.context, held):
            raise ManipulationFailure(f"the {name} is no longer in the {side} gripper (dropped on the way)")
        robot = self.context.robot
        pose = robot_map_pose(self.context)
        corners = map_to_base(surface.area.corners()[:, :2], pose)
        others = []
        for key, value in blackboard_storage().items():
            if key.startswith("/detections/") and key != f"/detections/{name}" and isinstance(value, dict):
                others.append(to_current_base(value["base"], value.get("odom_pose", robot.odometry.pose),
                                              robot.odometry.pose)[:2])
        arms = arm_driver(self.context)
        try:
            spot = gp.choose_place_spot(corners, side, others)
            plan = yield from gp.plan_place_steps(arms.ik[side], side, spot, surface.height, held["grip_above_bottom"],
                                                  held["kind"], arms.joint_positions(side),
                                                  pitch=float(held.get("pitch", 0.0)))
        except gp.GraspPlanningError as error:
            raise ManipulationFailure(f"cannot put the {name} on the {place}: {error}") from None
        self.event("place_plan", object=name, place=place, spot=np.round(spot, 3).tolist())
        yield from self.move_over(arms, side, plan, surface.height, float(held["grip_above_bottom"]))
        # A tall object (the pringles) swings in the fingers after a brisk arm motion: let it settle, or it
        # touches down tilted, tips over and rolls off the table.
        yield from self.pause(SETTLE_BEFORE_LOWERING)
        # Lower along the line; contact shows as the hand lagging behind its reference.
        arms.follow_path(side, plan.lower_path, speed=0.15)
        ctrl = arms.controller(side)
        deadline = self.context.now + ctrl.trajectory.duration + 2.0
        release_z = plan.release[2, 3]
        while True:
            measured = arms.grip_pose(side)[2, 3]
            reference = arms.chains[side].fk(ctrl.last_reference)[2, 3]
            if reference < release_z - 0.005 and measured - reference > 0.004:
                stop = "contact"   # the object touches the surface: the hand lags its reference
                break
            if ctrl.done(self.context.now) and arms.arrived(side, 0.05):
                stop = "end of the line"
                break
            if self.context.now > deadline:
                raise ManipulationFailure("lowering the object took too long")
            yield
        arms.hold_here(side)
        self.event("lowered", stop=stop, above_release_m=round(float(arms.grip_pose(side)[2, 3] - release_z), 4))
        robot.gripper(side, GRIPPER_OPEN, GRIP_FORCE)
        yield from self.pause(0.6)
        yield from self.move(arms, side, arms.follow_path(side, plan.retreat_path), "the retreat", 0.08)
        self.bb_write(HELD_KEY, None)
        self.event("placed", object=name, place=place)

    def move_over(self, arms: ArmDriver, side: str, plan: gp.PlacePlan, surface: float,
                  grip_above_bottom: float) -> Iterator[None]:
        """From the carry pose to the pre-place pose without sweeping the held object into the surface's
        edge: first straight up while still behind the edge when the object's bottom is below the surface
        (the 0.9 m kitchen counter), then over it (via a raised pose if the joint move would dip)."""
        ik = arms.ik[side]
        here = arms.controller(side).goal
        bottom_above = surface + grip_above_bottom + RAISE_ABOVE_SURFACE
        if ik.chain.fk(here)[2, 3] < bottom_above:
            try:
                high, _ = yield from gp.plan_carry_between_steps(ik, side, here, bottom_above, surface + grip_above_bottom + 0.01)
            except gp.GraspPlanningError:
                high = None
            if high is not None:
                yield from self.move(arms, side, arms.move_to(side, high, speed=PLACE_SPEED), "lifting the object", 0.06)
                here = high
        if gp.needs_raised_approach(ik, here, plan.q_pre_place, surface + grip_above_bottom, front_x=0.3,
                                    clearance=0.02):
            raised = plan.pre_place.copy()
            raised[2, 3] += 0.08
            over = ik.solve(raised, seed=plan.q_pre_place, rng=0)
            if over.success:
                yield from self.move(arms, side, arms.move_to(side, over.q, speed=PLACE_SPEED), "reaching over the surface",
                                     0.06)
        yield from self.move(arms, side, arms.move_to(side, plan.q_pre_place, speed=PLACE_SPEED), "moving over the surface",
                             0.06)


# ------------------------------------------------------------------------------------------ hand-over
@register
class HandOver(ScriptedBehaviour):
    """Hold the grasped object out in front of the robot at a person's hand height (about 1 m)."""

    NAME = "hand_over"
    PARAMS = {"height": Param(float, default=gp.HAND_OVER_HEIGHT, help="grip height above the floor (m)")}

    def script(self) -> Iterator[None]:
        held = self.bb_read(HELD_KEY)
        if not held:
            raise ManipulationFailure("holding nothing to hand over (grasp first)")
        side = held["arm"]
        arms = arm_driver(self.context)
        try:
            goal = yield from gp.plan_hand_over_steps(arms.ik[side], side, arms.joint_positions(side), self.params["height"])
        except gp.GraspPlanningError as error:
            raise ManipulationFailure(str(error)) from None
        yield from self.move(arms, side, arms.move_to(side, goal, speed=0.6), "holding the object out")
        if not still_holding(self.context, held):
            raise ManipulationFailure(f"the {held['object']} was dropped on the way")
        self.event("held_out", object=held["object"], arm=side)


@register
class Carry(ScriptedBehaviour):
    """Bring the held object in close to the body for driving (the hand ~0.3 m ahead of the base centre
    instead of ~0.5 m after a grasp), keeping it upright and lifted."""

    NAME = "carry"
    PARAMS = {"height": Param(float, default=0.95, help="grip height above the floor (m)")}

    def script(self) -> Iterator[None]:
        held = self.bb_read(HELD_KEY)
        if not held:
            raise ManipulationFailure("holding nothing to carry (grasp first)")
        side = held["arm"]
        arms = arm_driver(self.context)
        # Never lower the hand on the way in: after a grasp off a high surface (the kitchen counter) the
        # object's bottom is only a lift above it, and lowering while pulling back drags it over the edge.
        height = max(self.params["height"], float(arms.grip_pose(side)[2, 3]))
        try:
            goal, _ = yield from gp.plan_carry_between_steps(arms.ik[side], side, arms.joint_positions(side), height,
                                                             self.params["height"])
        except gp.GraspPlanningError as error:
            raise ManipulationFailure(str(error)) from None
        yield from self.move(arms, side, arms.move_to(side, goal, speed=0.6), "tucking the object in", 0.05)
        if not still_holding(self.context, held):
            raise ManipulationFailure(f"the {held['object']} was dropped on the way")


def hand_holds(robot, side: str) -> bool:
    """The hand holds something: its fingers stalled short of fully closed (the finger joint, no ground
    truth; see CONTACT_MARGIN)."""
    return robot.joints.as_dict()[GRIPPER_JOINT[side]] >= GRIPPER_CLOSED + CONTACT_MARGIN


def still_holding(context, held: dict) -> bool:
    """The hand that grasped ``held`` still holds it."""
    return hand_holds(context.robot, held["arm"])


@register
class Holding(MissionBehaviour):
    """Condition: the object grasped is still in the hand. For a ``guard`` around the transport, so that an
    object slipping out stops the drive at once; fails (clearing ``manipulation/held``) once the fingers
    close on nothing."""

    NAME = "holding"
    PARAMS = {}

    def update(self) -> Status:
        if not self.blackboard.is_registered(key=HELD_KEY, access=Access.WRITE):
            self.blackboard.register_key(key=HELD_KEY, access=Access.WRITE)
        held = self.blackboard.get(HELD_KEY) if self.blackboard.exists(HELD_KEY) else None
        if not held:
            return self.fail("holding nothing (grasp first)")
        if not still_holding(self.context, held):
            self.blackboard.set(HELD_KEY, None)
            self.event("dropped", object=held["object"], arm=held["arm"])
            return self.fail(f"the {held['object']} slipped out of the {held['arm']} gripper")
        return Status.SUCCESS


@register
class PrepareArms(ScriptedBehaviour):
    """Raise an arm (or both) to the course's prepare pose: hand up in front of the body."""

    NAME = "prepare_arms"
    PARAMS = {"arm": Param(str, default="both", help="left | right | both")}

    def script(self) -> Iterator[None]:
        sides = ("left", "right") if self.params["arm"] == "both" else (self.params["arm"],)
        arms = arm_driver(self.context)
        duration = max(arms.move_to(side, PREPARE_POSE[side]) for side in sides)
        yield from self.wait_for(lambda: all(arms.arrived(s) for s in sides), duration + 2.0, "raising the arms")


# ------------------------------------------------------------------------------------------ stand-in
@register
class KnownObjectPose(MissionBehaviour):
    """NOT perception: writes ``detections/<object>`` from where the house file puts the object (the pose
    the simulator spawned it at), for grasping before find_object exists. Missions using it say so."""

    NAME = "known_object_pose"
    PARAMS = {"object": Param(str, kind="object")}

    def update(self) -> Status:
        name = self.params["object"]
        placed = self.context.house.object(name)
        odom = np.asarray(self.context.robot.odometry.pose, dtype=float)
        base = map_to_base([placed.position[:2]], robot_map_pose(self.context))[0]
        key = f"detections/{name}"
        self.blackboard.register_key(key=key, access=Access.WRITE)
        self.blackboard.set(key, {"base": [float(base[0]), float(base[1]), float(placed.position[2])],
                                  "odom_pose": odom.tolist(), "height": placed.type.height,
                                  "radius": placed.type.radius, "standing": True, "source": "house file"})
        return Status.SUCCESS
