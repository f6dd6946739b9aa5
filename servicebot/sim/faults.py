"""Scenario faults: changes to the world during a mission that the robot is not told about.

A scenario's ``events`` list schedules them, each at a sim time or after the mission's first event of a
kind (optionally with a delay)::

    events:
      - {after: detected, move_object: {object: drink, position: [7.3, 12.5]}}  # moved after it was seen
      - {after: grasped, delay: 4, drop_object: drink}                          # slips out while carried
      - {at: 30, kidnap: [2.0, 7.0, 90]}                                        # x, y, yaw (deg)
      - {after: asked_for_help, delay: 5, remove_obstacle: box}                 # a person clears the way

The robot finds out the way a real one would: from its sensors (the laser, the camera, the grippers).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import pybullet as p

from servicebot.errors import UserError
from servicebot.sim.ground_truth import GroundTruth

ACTIONS = ("move_object", "drop_object", "kidnap", "remove_obstacle")
SLIP_SECONDS = 1.0  # how long a dropped object stays frictionless


@dataclass
class Fault:
    action: str
    args: Any
    at: float | None = None
    after: str | None = None
    delay: float = 0.0
    due: float | None = None  # sim time it fires, once its trigger happened
    fired: bool = False


class FaultInjector:
    def __init__(self, world, events: list[dict], where: str = "scenario"):
        self.world = world
        self.truth = GroundTruth(world)
        self.faults = [self._parse(e, f"{where}: events[{i}]") for i, e in enumerate(events or [])]
        self._undo: list[tuple[float, Any]] = []  # (sim time, action): the end of a fault that lasts a while

    def _parse(self, raw: Any, at: str) -> Fault:
        if not isinstance(raw, dict):
            raise UserError(f"{at}: expected a mapping like {{at: 30, kidnap: [x, y, yaw_deg]}}")
        actions = [k for k in raw if k in ACTIONS]
        unknown = [k for k in raw if k not in ACTIONS + ("at", "after", "delay")]
        if unknown or len(actions) != 1:
            raise UserError(f"{at}: expected one action ({', '.join(ACTIONS)}) with 'at' or 'after' (and 'delay'); "
                            f"got keys {', '.join(map(str, raw))}")
        if ("at" in raw) == ("after" in raw):
            raise UserError(f"{at}: give exactly one of 'at' (sim seconds) or 'after' (an event kind, e.g. grasped)")
        action = actions[0]
        args = raw[action]
        names = set(self.world.object_ids)
        if action == "kidnap" and not (isinstance(args, list) and len(args) == 3):
            raise UserError(f"{at}.kidnap: expected [x, y, yaw_deg]")
        if action == "drop_object" and args not in names:
            raise UserError(f"{at}.drop_object: unknown object '{args}'; known: {', '.join(sorted(names))}")
        if action == "move_object" and not (isinstance(args, dict) and args.get("object") in names
                                            and isinstance(args.get("position"), list) and len(args["position"]) == 2):
            raise UserError(f"{at}.move_object: expected {{object: name, position: [x, y]}} with an object of the "
                            f"house ({', '.join(sorted(names))})")
        movable = sorted(f.name for f in self.world.house.furniture if f.movable)
        if action == "remove_obstacle" and args not in movable:
            raise UserError(f"{at}.remove_obstacle: unknown obstacle '{args}'; the scenario's obstacles are: "
                            f"{', '.join(movable) or 'none (add them under obstacles:)'}")
        fault = Fault(action, args, at=raw.get("at"), after=raw.get("after"), delay=float(raw.get("delay", 0.0)))
        if fault.at is not None:
            fault.due = float(fault.at)
        return fault

    def update(self, events) -> list[str]:
        """Fire what is due; returns descriptions of the faults fired now."""
        fired = []
        now = self.world.time
        for due, undo in [u for u in self._undo if now >= u[0]]:
            self._undo.remove((due, undo))
            undo()
        for fault in self.faults:
            if fault.fired:
                continue
            if fault.due is None and any(e.kind == fault.after for e in events):
                fault.due = now + fault.delay
            if fault.due is not None and now >= fault.due:
                fault.fired = True
                fired.append(self._apply(fault))
        return fired

    def _apply(self, fault: Fault) -> str:
        world, c = self.world, self.world.client
        if fault.action == "kidnap":
            x, y, yaw = fault.args
            self.truth.set_robot_pose(float(x), float(y), math.radians(float(yaw)))
            return f"robot kidnapped to ({x}, {y}, {yaw} deg)"
        if fault.action == "remove_obstacle":
            for body in [b for b, n in world.body_names.items() if n == f"furniture:{fault.args}"]:
                p.removeBody(body, physicsClientId=c)
                world.body_names.pop(body)
            return f"{fault.args} taken away"
        if fault.action == "drop_object":
            # A slip, not an opened hand: the object's surface turns frictionless for a moment, so it slides
            # out between the fingers under its own weight and the fingers close on nothing, as they would
            # on a wet can. Its friction comes back once it is down.
            body = world.object_ids[fault.args]
            friction = p.getDynamicsInfo(body, -1, physicsClientId=c)[1]
            p.changeDynamics(body, -1, lateralFriction=0.0, physicsClientId=c)
            self._undo.append((world.time + SLIP_SECONDS, lambda: p.changeDynamics(
                body, -1, lateralFriction=friction, physicsClientId=c)))
            return f"{fault.args} slipped out of the gripper"
        name, (x, y) = fault.args["object"], fault.args["position"]
        body = world.object_ids[name]
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
        p.resetBasePositionAndOrientation(body, [float(x), float(y), pos[2] + 0.002], orn, physicsClientId=c)
        p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        return f"{name} moved to ({x}, {y})"

    @property
    def pending(self) -> int:
        return sum(not f.fired for f in self.faults)
