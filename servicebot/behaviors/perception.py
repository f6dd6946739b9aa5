"""Perception behaviours: find an object on a surface, point the head at an object or a point.

``find_object`` is an active search (:class:`~servicebot.skills.active_search.ActiveSearch`) run tick by tick:

1. **resolve the surface**: ``place`` names a place or a location (the location's surface); empty means the
   surface the robot's current location faces (the location nearest the robot's pose, within 1 m);
2. **plan**: the surface's corners, seen from the robot's pose, give the pan range, the near and far edges
   and hence the tilt rows; if the surface lies outside the head's reach the base first turns toward it;
3. **search**: for each view, turn the base if the plan says so (closed loop on odometry yaw), send the
   head there, wait until it has arrived and stopped, take *one* frame (rendering costs ~80 ms, so
   never on every tick) and detect with the trained recognizer;
4. **refine**: a detection cut by the image border or occluded is centred (head look-at) and looked at
   again, at most ``refine`` times, because its size and centre are less certain;
5. **report**: on success the blackboard key ``detections/<object>`` gets a dict (below) that the grasp
   reads; when every view was taken without seeing it, or after ``timeout`` s of sim time, the behaviour
   fails with a sentence saying what was searched.

``detections/<object>``::

    {"base": [x, y, z],         # the object's centre in base_link at detection time
     "odom_pose": [x, y, yaw],  # odometry pose at detection time (to carry "base" forward as the robot moves)
     "map": [x, y, z] | None,   # centre in the map frame
     "map_source": "localizer" | "odometry",
     "height", "radius",        # catalog size (m); radius of a box: half its smaller horizontal side
     "standing": bool, "pose": "standing" | "lying" | "round",
     "confidence", "stamp", "place", "views"}

The map position uses the ``localizer`` service's ``estimate`` (x, y, yaw) when there is one; otherwise
dead reckoning. The odometry frame starts at the house's start pose (:class:`~servicebot.messages.Odometry`),
so the start pose composed with the odometry's motion is the odometry pose itself.

``look_at`` points the head (closed-form look-at refined on the URDF's kinematics,
:class:`~servicebot.skills.head_control.HeadController`) at a detected object or at a point.
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np
from py_trees.common import Access, Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.registry import register
from servicebot.perception import MIN_CONFIDENCE, detect, load_recognizer, operating_confidence, target_names
from servicebot.robot_spec import CAMERA
from servicebot.skills.active_search import ActiveSearch, SearchStep
from servicebot.skills.head_control import HeadController
from servicebot.skills.kinematics import load_robot

HORIZONTAL_FOV = CAMERA.horizontal_fov
VERTICAL_FOV = 2 * math.atan(math.tan(CAMERA.horizontal_fov / 2) * CAMERA.height / CAMERA.width)
#: A location is "where the robot is" when its pose is this close (m).
LOCATION_RADIUS = 1.0
HEAD_TOLERANCE = 0.01  # rad: the head has arrived
HEAD_STILL = 0.05  # rad/s: ... and stopped
VIEW_DEADLINE = 3.0  # s: take the frame anyway after this long
SETTLE = 0.15  # s after arriving, before the frame
TURN_TOLERANCE = 0.03  # rad
TURN_RATE = 0.8  # rad/s at most while turning for a view


@lru_cache(maxsize=1)
def head_controller() -> HeadController:
    return HeadController(load_robot())


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def to_base(pose, point) -> np.ndarray:
    """A map-frame point in the base frame of a robot at ``pose`` (x, y, yaw)."""
    x, y, yaw = (float(v) for v in pose[:3])
    d = np.asarray(point, dtype=float) - np.array([x, y, 0.0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])


def to_map(pose, point) -> np.ndarray:
    x, y, yaw = (float(v) for v in pose[:3])
    c, s = math.cos(yaw), math.sin(yaw)
    px, py, pz = (float(v) for v in point)
    return np.array([x + c * px - s * py, y + s * px + c * py, pz])


def carry_forward(base_then, pose_then, pose_now) -> np.ndarray:
    """A point seen in base_link at ``pose_then`` expressed in base_link at ``pose_now`` (same frame poses)."""
    return to_base(pose_now, to_map(pose_then, base_then))


def map_pose(context) -> tuple[np.ndarray, str]:
    """The robot's pose in the map frame and where it comes from ("localizer" or "odometry")."""
    localizer = context.services.get("localizer")
    estimate = getattr(localizer, "estimate", None) if localizer is not None else None
    if estimate is not None:
        return np.asarray(estimate, dtype=float)[:3], "localizer"
    return np.asarray(context.robot.odometry.pose, dtype=float)[:3], "odometry"


def resolve_surface(house, name: str, pose) -> tuple[str | None, str]:
    """(place name, "") for a place or location name, or for "" the surface of the location the robot is
    at; (None, reason) when there is none."""
    if name:
        if name in house.places:
            return name, ""
        if name in house.locations:
            place = house.locations[name].place
            if place:
                return place, ""
            return None, f"location '{name}' faces no surface; give a place ({', '.join(house.places)})"
        return None, (f"'{name}' is neither a place ({', '.join(house.places)}) nor a location "
                      f"({', '.join(house.locations)})")
    nearest = min(house.locations.values(), key=lambda loc: math.hypot(loc.pose[0] - pose[0], loc.pose[1] - pose[1]))
    distance = math.hypot(nearest.pose[0] - pose[0], nearest.pose[1] - pose[1])
    if distance > LOCATION_RADIUS:
        return None, (f"no place given and the robot is at no location (nearest '{nearest.name}' is "
                      f"{distance:.1f} m away); give a place")
    if not nearest.place:
        return None, f"no place given and location '{nearest.name}' faces no surface; give a place"
    return nearest.place, ""


def surface_plan(place, pose, object_height: float, head: HeadController, overlap: float = 0.15):
    """(turn first, ActiveSearch) covering the place's area from ``pose``: the pan range from its corners'
    bearings, near and far from their distances, and a first base turn when the head cannot reach it."""
    corners = np.c_[place.area.corners(), np.full(4, place.height)]
    centre = np.array([*place.area.center, place.height])
    centre_base = to_base(pose, centre)
    centre_bearing = math.atan2(centre_base[1], centre_base[0])
    pan_low, pan_high = (float(v) for v in (head.chain.lower[0], head.chain.upper[0]))
    reach = min(abs(pan_low), pan_high) - HORIZONTAL_FOV / 2
    turn = centre_bearing if abs(centre_bearing) > min(reach, 1.0) else 0.0
    facing = (pose[0], pose[1], pose[2] + turn)
    base = np.array([to_base(facing, c) for c in corners])
    pan_origin = head._pan_origin
    rel = base[:, :2] - pan_origin[:2]
    centre_rel = to_base(facing, centre)[:2] - pan_origin[:2]
    bearing_centre = math.atan2(centre_rel[1], centre_rel[0])
    bearings = bearing_centre + np.array([wrap(math.atan2(r[1], r[0]) - bearing_centre) for r in rel])
    half = HORIZONTAL_FOV * (1 - overlap) / 2
    low, high = bearings.min() + half, bearings.max() - half
    if low > high:
        low = high = (bearings.min() + bearings.max()) / 2
    distances = np.linalg.norm(rel, axis=1)
    near = max(float(np.maximum(rel[:, 0], 0.0).min()), 0.3)
    far = max(float(distances.max()), near)
    camera_height = float(head.chain.fk(np.zeros(2))[2, 3])
    search = ActiveSearch.for_surface(camera_height, place.height + object_height / 2, near, far, HORIZONTAL_FOV,
                                      VERTICAL_FOV, pan_limits=(float(np.clip(low, pan_low, pan_high)),
                                                                float(np.clip(high, pan_low, pan_high))),
                                      tilt_limits=(float(head.chain.lower[1]), float(head.chain.upper[1])),
                                      overlap=overlap)
    return turn, search


def detection_record(detection, otype, pose_odom, pose_map, map_source, stamp, place, views) -> dict[str, Any]:
    if otype.shape == "box":
        radius = min(otype.size[0], otype.size[1]) / 2
    else:
        radius = otype.radius
    return {
        "base": [float(v) for v in detection.position_base],
        "odom_pose": [float(v) for v in pose_odom],
        "map": [float(v) for v in to_map(pose_map, detection.position_base)] if pose_map is not None else None,
        "map_source": map_source,
        "height": float(otype.height), "radius": float(radius),
        "standing": detection.pose != "lying", "pose": detection.pose,
        "confidence": float(detection.confidence), "stamp": float(stamp), "place": place, "views": views,
    }


class _HeadMotion:
    """Waits until the head has reached its set-point and stopped (or a deadline), then a short settle."""

    def __init__(self, robot, pan: float, tilt: float, now: float):
        self.pan, self.tilt = pan, tilt
        robot.head(pan, tilt)
        self.deadline = now + VIEW_DEADLINE
        self.arrived_at: float | None = None

    def ready(self, robot, now: float) -> bool:
        joints = robot.joints
        state = dict(zip(joints.names, zip(joints.position, joints.velocity)))
        (pan, pan_v), (tilt, tilt_v) = state["head_pan"], state["head_tilt"]
        there = (abs(pan - self.pan) < HEAD_TOLERANCE and abs(tilt - self.tilt) < HEAD_TOLERANCE
                 and max(abs(pan_v), abs(tilt_v)) < HEAD_STILL)
        if there and self.arrived_at is None:
            self.arrived_at = now
        if self.arrived_at is not None and now - self.arrived_at >= SETTLE:
            return True
        return now >= self.deadline


@register
class FindObject(MissionBehaviour):
    """Search a surface for an object with the head (and base turns); write ``detections/<object>``."""

    NAME = "find_object"
    PARAMS = {
        "object": Param(str, kind="object", help="the catalog object to find"),
        "place": Param(str, default="", help="a place or a location name; default: where the robot is"),
        "timeout": Param(float, default=120.0, help="sim seconds before giving up"),
        "min_confidence": Param((float, type(None)), default=None,
                                help="recognizer probability to accept a detection (default: its operating point)"),
        "refine": Param(int, default=2, help="views to centre a detection cut by the border or occluded"),
    }

    def __init__(self, context, name: str | None = None, **params: Any):
        super().__init__(context, name, **params)
        self.key = f"detections/{self.params['object']}"
        self.blackboard.register_key(key=self.key, access=Access.WRITE)

    def setup(self, **kwargs: Any) -> None:
        """Before the mission: load the recognizer and render one frame, so that neither the model's load
        nor the renderer's first frame (~0.4 s with EGL) stalls a tick of the mission."""
        load_recognizer()
        robot = self.context.robot
        if robot is not None and hasattr(robot, "capture"):
            robot.capture()

    def initialise(self) -> None:
        self._phase = "plan"
        self._deadline = self.context.now + self.params["timeout"]
        self._views = 0
        self._refinements = 0
        self._search: ActiveSearch | None = None
        self._motion: _HeadMotion | None = None
        self._turn_target: float | None = None
        self._step: SearchStep | None = None
        self._place = ""
        self._pending: Status | None = None

    # --- phases ---------------------------------------------------------------------------------
    def update(self) -> Status:
        robot, now = self.context.robot, self.context.now
        if self._phase == "plan":
            status = self._plan()
            if status is not None:
                return status
        if now > self._deadline:
            robot.stop()
            return self.fail(f"the {self.params['object']} was not found on the {self._place} within "
                             f"{self.params['timeout']:g} s ({self._views} views)")
        if self._phase == "turn":
            if not self._turning(robot):
                return Status.RUNNING
            self._phase = "aim"
            self._motion = _HeadMotion(robot, self._step.pan, self._step.tilt, now)
        if self._phase == "aim":
            if not self._motion.ready(robot, now):
                return Status.RUNNING
            return self._look()
        return Status.RUNNING

    def _plan(self) -> Status | None:
        house, name = self.context.house, self.params["object"]
        self._recognizer = load_recognizer()
        known = target_names(house.catalog, self._recognizer)
        if name not in known:
            return self.fail(f"'{name}' is not an object perception can recognise; it knows {', '.join(known)}")
        self._type = house.catalog[name]
        pose, _ = map_pose(self.context)
        place, reason = resolve_surface(house, self.params["place"], pose)
        if place is None:
            return self.fail(reason)
        self._place = place
        turn, self._search = surface_plan(house.places[place], pose, self._type.height, head_controller())
        self.event("search", object=name, place=place, views=len(self._search.steps), first_turn=round(turn, 3))
        self._phase = "turn"
        self._next_view(turn_first=turn)
        return None

    def _next_view(self, seen: bool = False, turn_first: float = 0.0) -> bool:
        step = self._search.next_step(seen)
        if step is None:
            return False
        self._step = step
        turn = step.base_turn + turn_first
        yaw = float(self.context.robot.odometry.pose[2])
        self._turn_target = wrap(yaw + turn) if abs(turn) > 1e-6 else None
        self._phase = "turn"
        return True

    def _turning(self, robot) -> bool:
        """Drive the base toward the turn target; True once there and stopped."""
        if self._turn_target is None:
            return True
        odometry = robot.odometry
        error = wrap(self._turn_target - float(odometry.pose[2]))
        if abs(error) < TURN_TOLERANCE:
            robot.stop()
            if abs(float(odometry.velocity[1])) < 0.05:
                self._turn_target = None
                return True
            return False
        robot.drive(0.0, float(np.clip(2.0 * error, -TURN_RATE, TURN_RATE)))
        return False

    def _look(self) -> Status:
        robot, name = self.context.robot, self.params["object"]
        image = robot.capture()
        self._views += 1
        pose_odom = np.asarray(robot.odometry.pose, dtype=float).copy()
        pose, source = map_pose(self.context)
        threshold = self.params["min_confidence"]
        if threshold is None:  # the operating point training chose on held-out views
            threshold = operating_confidence(self._recognizer)
        detections = detect(image, self.context.house.catalog, self._recognizer, map_pose=pose,
                            min_confidence=min(threshold, MIN_CONFIDENCE))
        recorder = self.context.services.get("recorder")
        if recorder is not None:
            names = sorted(self.context.house.catalog)
            segmentation = np.zeros(image.depth.shape[:2], dtype=np.uint16)
            for d in reversed(detections):  # the most confident drawn last, on top
                segmentation[d.mask] = names.index(d.label) + 1 if d.label in names else 0
            recorder.log_camera(image.rgb, image.depth, segmentation,
                                [(d.bbox, f"{d.label} {d.confidence:.2f}") for d in detections], names)
        best = next((d for d in detections if d.label == name and d.confidence >= threshold), None)
        if best is not None and (best.touches_border or best.occluded) and self._refinements < self.params["refine"]:
            # Centre it and look again: a cut or hidden region says less about size and centre.
            self._refinements += 1
            command = head_controller().look_at(best.position_base)
            self._motion = _HeadMotion(robot, command.pan, command.tilt, self.context.now)
            self._phase = "aim"
            return Status.RUNNING
        if best is not None:
            record = detection_record(best, self._type, pose_odom, pose, source, image.stamp, self._place, self._views)
            self.blackboard.set(self.key, record, overwrite=True)
            if recorder is not None and record["map"] is not None:
                recorder.log_detection(name, np.array(record["map"]))
            self.event("detected", object=name, map=[round(v, 4) for v in record["map"]], source=source,
                       confidence=round(record["confidence"], 3), views=self._views)
            self._search.next_step(seen=True)
            return Status.SUCCESS
        if not self._next_view():
            return self.fail(f"the {name} is not on the {self._place}: not seen in {self._views} views "
                             "(head sweep over the surface and a full turn of the base)")
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.context.robot is not None:
            self.context.robot.stop()


@register
class LookAt(MissionBehaviour):
    """Point the head at a detected object (``detections/<object>``) or at a point (map or base frame)."""

    NAME = "look_at"
    PARAMS = {
        "object": Param(str, default="", help="an object found before (its detection on the blackboard)"),
        "point": Param(list, default=None, help="[x, y, z] instead of an object"),
        "frame": Param(str, default="map", help="frame of point: map | base"),
        "tolerance": Param(float, default=0.02, help="rad"),
    }

    def __init__(self, context, name: str | None = None, **params: Any):
        super().__init__(context, name, **params)
        self.key = f"detections/{self.params['object']}" if self.params["object"] else None
        if self.key:
            self.blackboard.register_key(key=self.key, access=Access.READ)

    def initialise(self) -> None:
        self._error: str | None = None
        self._motion = None
        target = self._target()
        if target is None:
            return
        command = head_controller().look_at(target)
        if not command.within_limits and command.aim_error > 0.05:
            self._error = f"cannot look at {np.round(target, 3).tolist()} (base frame): {command.reason}"
            return
        self._command = command
        self.context.robot.head(command.pan, command.tilt)
        self._deadline = self.context.now + VIEW_DEADLINE

    def _target(self) -> np.ndarray | None:
        obj, point = self.params["object"], self.params["point"]
        if bool(obj) == (point is not None):
            self._error = "give exactly one of object or point"
            return None
        if obj:
            record = self.bb_get(self.key)
            if record is None:
                self._error = f"no detection of the {obj} yet; run find_object first"
                return None
            return carry_forward(record["base"], record["odom_pose"], self.context.robot.odometry.pose)
        if len(point) != 3 or not all(isinstance(v, (int, float)) for v in point):
            self._error = f"point: expected [x, y, z] in metres, got {point!r}"
            return None
        if self.params["frame"] == "base":
            return np.asarray(point, dtype=float)
        if self.params["frame"] != "map":
            self._error = f"frame: expected map or base, got '{self.params['frame']}'"
            return None
        pose, _ = map_pose(self.context)
        return to_base(pose, point)

    def update(self) -> Status:
        if self._error:
            return self.fail(self._error)
        joints = self.context.robot.joints.as_dict()
        error = max(abs(joints["head_pan"] - self._command.pan), abs(joints["head_tilt"] - self._command.tilt))
        if error <= self.params["tolerance"]:
            return Status.SUCCESS
        if self.context.now > self._deadline:
            return self.fail(f"head did not reach pan {self._command.pan:.2f}, tilt {self._command.tilt:.2f}")
        return Status.RUNNING
