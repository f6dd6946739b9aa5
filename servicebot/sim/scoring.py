"""The scorer: decides from simulator ground truth whether a mission did what it promised.

A task's ``expect`` list holds conditions, each a one-key mapping:

- ``robot_at: {location: kitchen, within_m: 0.1, within_deg: 5}``
- ``object_on: {object: drink, place: kitchen counter, within_m: 0.1}`` (or ``location: kitchen``, meaning the
  surface it faces): at rest, upright, on that surface (within ``within_m`` of its usable area)
- ``object_lifted: {object: drink, height_m: 0.05, held_s: 2}``: lifted that high off its surface and held
  that long while touching both fingers of one gripper
- ``object_held_out: {object: drink, location: living room}``: held in a gripper, in front of the robot at a
  person's hand height; with ``location``, at some time while the robot stood there (a hand-over happens
  then, whatever the robot does afterwards), else at the end
- ``no_wall_collisions: {}``
- ``any_of: [conditions]``: one of them holds

The robot's beliefs never enter here; only the simulator's truth does.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from servicebot.house import House
from servicebot.sim.ground_truth import GroundTruth


def _angle(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class Scorer:
    def __init__(self, world, house: House):
        self.world, self.house = world, house
        self.truth = GroundTruth(world)
        self._lift_since: dict[str, float | None] = {}
        self._lift_best: dict[str, float] = {}
        self._rest_z = {o.name: o.position[2] for o in house.objects}
        self._held_out_at: dict[str, set[str]] = {}

    # --- during the run -----------------------------------------------------------------------------
    def held_by(self, name: str) -> str | None:
        """'left' / 'right' when both fingers of that gripper touch the object."""
        contacts = self.truth.object_contacts(name)
        for side, prefix in (("left", "la"), ("right", "ra")):
            if f"robot:{prefix}_finger_a" in contacts and f"robot:{prefix}_finger_b" in contacts:
                return side
        return None

    def observe(self, context=None) -> None:
        """Track lifts over time (held_s needs a history)."""
        for name in self.world.object_ids:
            pos, _ = self.truth.object_pose(name)
            lift = pos[2] - self._rest_z[name]
            held = self.held_by(name) is not None
            if held and lift >= 0.0:
                self._lift_best[name] = max(self._lift_best.get(name, 0.0), lift)
            since = self._lift_since.get(name)
            if held and lift >= 0.05:
                if since is None:
                    self._lift_since[name] = self.world.time
            else:
                self._lift_since[name] = None
            if held and self._held_out(name)[0]:
                robot = self.truth.robot_pose()
                for loc in self.house.locations.values():
                    if math.hypot(robot[0] - loc.pose[0], robot[1] - loc.pose[1]) <= 0.3:
                        self._held_out_at.setdefault(name, set()).add(loc.name)

    def lift(self, name: str) -> tuple[float, float]:
        """(current lift above the rest height, seconds it has been held >= 5 cm up)."""
        pos, _ = self.truth.object_pose(name)
        since = self._lift_since.get(name)
        return pos[2] - self._rest_z[name], (self.world.time - since) if since is not None else 0.0

    # --- at the end ---------------------------------------------------------------------------------
    def judge(self, expect: list[dict], context=None) -> dict[str, dict[str, Any]]:
        results: dict[str, dict[str, Any]] = {}
        for i, condition in enumerate(expect):
            kind = next(iter(condition))
            ok, detail = self.check(condition)
            results[f"{i}:{kind}"] = {"ok": bool(ok), "detail": detail}
        return results

    def check(self, condition: dict) -> tuple[bool, str]:
        (kind, args), = condition.items()
        if kind == "any_of":  # e.g. handed over, or put on the table beside the person
            outcomes = [self.check(c) for c in args]
            return any(ok for ok, _ in outcomes), " | ".join(d for _, d in outcomes)
        check = getattr(self, f"_check_{kind}", None)
        if check is None:
            raise ValueError(f"unknown expectation '{kind}'")
        return check(**(args or {}))

    def _check_robot_at(self, location: str, within_m: float = 0.1, within_deg: float = 5.0):
        goal = self.house.location(location).pose
        pose = self.truth.robot_pose()
        dist = math.hypot(pose[0] - goal[0], pose[1] - goal[1])
        heading = abs(math.degrees(_angle(pose[2] - goal[2])))
        ok = dist <= within_m and heading <= within_deg
        return ok, f"{dist:.3f} m and {heading:.1f} deg from {location}"

    def _check_object_on(self, object: str, place: str | None = None, location: str | None = None,  # noqa: A002
                         within_m: float = 0.1):
        if place is None:  # the surface the location faces
            place = self.house.location(location).place
            if place is None:
                return False, f"location '{location}' faces no surface to put things on"
        surface = self.house.place(place)
        pos, _ = self.truth.object_pose(object)
        lin, ang = self.truth.object_velocity(object)
        at_rest = np.linalg.norm(lin) < 0.02 and np.linalg.norm(ang) < 0.2
        height_ok = abs(pos[2] - (surface.height + self.house.catalog[object].height / 2)) < 0.02
        area_ok = bool(surface.area.contains(pos[:2], within_m))
        # A ball has no "upright"; everything else must stand as it stood.
        upright = self.house.catalog[object].shape == "sphere" or self.truth.object_upright(object)
        ok = at_rest and height_ok and area_ok and upright and self.held_by(object) is None
        return ok, (f"{object} at ({pos[0]:.2f}, {pos[1]:.2f}, {pos[2]:.2f}); on {place}: {area_ok and height_ok}, "
                    f"at rest: {at_rest}, upright: {upright}")

    def _check_object_lifted(self, object: str, height_m: float = 0.05, held_s: float = 2.0):  # noqa: A002
        lift, held = self.lift(object)
        ok = lift >= height_m and held >= held_s - 1e-6 and self.held_by(object) is not None
        return ok, f"{object} lifted {lift:.3f} m, held {held:.1f} s by {self.held_by(object) or 'nothing'}"

    def _check_object_held_out(self, object: str, location: str | None = None, min_z: float = 0.8,  # noqa: A002
                               max_z: float = 1.4):
        if location is not None:
            self.house.location(location)  # an unknown name is an error, not a silent False
            places = self._held_out_at.get(object, set())
            return location in places, (f"{object} held out at {location}" if location in places else
                                        f"{object} never held out at {location} (held out at: "
                                        f"{', '.join(sorted(places)) or 'nowhere'})")
        return self._held_out(object, min_z, max_z)

    def _held_out(self, object: str, min_z: float = 0.8, max_z: float = 1.4):  # noqa: A002
        pos, _ = self.truth.object_pose(object)
        robot = self.truth.robot_pose()
        rel = pos[:2] - robot[:2]
        ahead = rel[0] * math.cos(robot[2]) + rel[1] * math.sin(robot[2])
        side = self.held_by(object)
        ok = side is not None and min_z <= pos[2] <= max_z and ahead > 0.3
        return ok, f"{object} at height {pos[2]:.2f} m, {ahead:.2f} m ahead, held by {side or 'nothing'}"

    def _check_no_wall_collisions(self):
        walls = [c for c in self.world.collision_log if c.other == "wall"]
        where = ", ".join(f"{c.robot_link} at {c.stamp:.1f} s" for c in walls[:3])
        return not walls, f"{len(walls)} wall collisions" + (f" ({where})" if walls else "")
