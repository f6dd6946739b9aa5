"""Scenario files: change the house for one run (format in ``assets/README.md``).

A scenario names a seed and changes what the house file says: the robot's start pose (with noise),
object poses (with noise, or on another place), objects removed, extra obstacles the robot's map does
not know (a box in a corridor), the person's place and photo, and sensor noise. Everything random is
drawn from the scenario's seed, so a scenario is one reproducible run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from servicebot.datafile import Section
from servicebot.errors import UserError
from servicebot.house import (DEFAULT_HOUSE, ROBOT_HALF_WIDTH, Box, Furniture, House, Person, PlacedObject,
                              _check_geometry, _xy, load_house)
from servicebot.messages import SensorNoise


@dataclass
class Scenario:
    """A house as changed for one run, plus the run's seed and sensor noise."""

    house: House
    seed: int = 0
    noise: SensorNoise = field(default_factory=SensorNoise)
    file: Path | None = None
    #: Where the robot really starts (the house's ``start`` plus the scenario's start noise). The robot
    #: is only told ``house.start``; this one is for the simulator.
    true_start: tuple[float, float, float] | None = None
    #: Keys a mission runner reads (task, command, expect, time_limit...), kept as raw data here.
    mission: dict = field(default_factory=dict)


#: Top-level keys reserved for the mission runner; this module passes them through untouched.
MISSION_KEYS = ("task", "params", "command", "wav", "expect", "time_limit", "outcome", "events")


def default_scenario(seed: int = 0, house_file: str | Path = DEFAULT_HOUSE) -> Scenario:
    return Scenario(load_house(house_file), seed)


def load_scenario(path: str | Path, seed: int | None = None) -> Scenario:
    """Read a scenario file and apply it to its house; ``seed`` overrides the file's seed."""
    path = Path(path)
    top = Section.load(path)
    house_file = top.string("house", None)
    house = load_house(path.parent / house_file if house_file else DEFAULT_HOUSE)
    seed = seed if seed is not None else top.integer("seed", 0)
    top.raw("seed", None)
    rng = np.random.default_rng(seed)

    start = true_start = house.start
    robot = top.section("robot", None)
    if robot is not None:
        value = robot.raw("start", None)
        if isinstance(value, str):
            if value not in house.locations:
                raise robot.error(f"no location named '{value}'; known: {', '.join(house.locations)}", "start")
            start = house.locations[value].pose
        elif value is not None:
            xyyaw = robot.vector("start", 3, hint="[x, y, yaw_deg] or a location name")
            start = (xyyaw[0], xyyaw[1], math.radians(xyyaw[2]))
        spread = robot.vector("noise", 3, (0.0, 0.0, 0.0), hint="[dx, dy, dyaw_deg] uniform +- spread")
        true_start = (start[0] + rng.uniform(-spread[0], spread[0]), start[1] + rng.uniform(-spread[1], spread[1]),
                      start[2] + math.radians(rng.uniform(-spread[2], spread[2])))
        robot.done()

    objects = {o.name: o for o in house.objects}
    where = {o.name: f"{house.file}: objects" for o in house.objects}
    for name, entry in top.named_sections("objects", None):
        if name in objects:
            current = objects[name]
        elif name in house.catalog:
            current = None
        else:
            raise entry.error(f"'{name}' is neither in the house nor in the catalog; known: "
                              f"{', '.join(sorted(house.catalog))}")
        place_name = entry.string("place", current.place if current else ...)
        if place_name not in house.places:
            raise entry.error(f"no place named '{place_name}'; known: {', '.join(house.places)}", "place")
        place = house.places[place_name]
        default_xy = tuple(current.position[:2]) if current and current.place == place_name else place.area.center
        xy = entry.vector("position", 2, default_xy, hint="[x, y] on the place's surface")
        yaw = math.radians(entry.number("yaw", math.degrees(current.yaw) if current else 0.0))
        spread = entry.vector("noise", 3, (0.0, 0.0, 0.0), hint="[dx, dy, dyaw_deg] uniform +- spread")
        xy = (xy[0] + rng.uniform(-spread[0], spread[0]), xy[1] + rng.uniform(-spread[1], spread[1]))
        yaw += math.radians(rng.uniform(-spread[2], spread[2]))
        otype = house.catalog[name]
        objects[name] = PlacedObject(name, otype, place_name, (xy[0], xy[1], place.height + otype.height / 2), yaw)
        where[name] = entry.where("position")
        entry.done()
    removed = top.raw("remove_objects", [])
    if not isinstance(removed, list) or any(r not in objects for r in removed):
        raise top.error(f"expected a list of object names from: {', '.join(objects)}", "remove_objects")
    for name in removed:
        objects.pop(name)

    furniture = list(house.furniture)
    for entry in top.sections("obstacles", None):
        box = Box(entry.vector("center", 2, hint="[x, y]"), entry.vector("size", 3, (0.4, 0.4, 0.5)),
                  math.radians(entry.number("yaw", 0.0)))
        if min(box.size) <= 0:
            raise entry.error("expected positive sizes", "size")
        if box.contains(np.array(true_start[:2]), ROBOT_HALF_WIDTH):
            raise entry.error("this obstacle covers the robot's start pose (robot.start); move one of them",
                              "center")
        for obj in objects.values():
            if box.contains(np.array(obj.position[:2])):
                raise entry.error(f"this obstacle covers object '{obj.name}'; move one of them", "center")
        furniture.append(Furniture(entry.string("name", "obstacle"), box, entry.vector("color", 3, (0.55, 0.35, 0.2)),
                                   movable=True))
        entry.done()

    person = house.person
    pentry = top.section("person", None)
    if pentry is not None:
        if person is None:
            person = Person((0.0, 0.0), 0.0, Path(""))
        image = pentry.string("image", None)
        image_path = person.image
        if image is not None:
            image_path = path.parent / image
            if not image_path.is_file():
                image_path = house.file.parent / image
            if not image_path.is_file():
                raise pentry.error(f"image '{image}' not found next to the scenario or under assets/", "image")
        person = Person(pentry.vector("position", 2, person.position), math.radians(pentry.number(
            "yaw", math.degrees(person.yaw))), image_path, pentry.number("height", person.height))
        pentry.done()

    noise = SensorNoise()
    nentry = top.section("sensor_noise", None)
    if nentry is not None:
        noise = SensorNoise(**{k: nentry.number(k, getattr(noise, k), minimum=0.0)
                               for k in ("lidar_sigma", "depth_sigma", "odom_translation", "odom_rotation")})
        nentry.done()

    mission = {key: top.raw(key) for key in MISSION_KEYS if top.has(key)}
    top.done()
    changed = replace(house, objects=tuple(objects.values()), furniture=tuple(furniture), person=person,
                      start=start)
    _check_geometry(changed, {n: where.get(n, str(path)) for n in objects},
                    {n: f"{house.file}: locations.{n}" for n in changed.locations})
    _check_start(changed, true_start, path)
    return Scenario(changed, seed, noise, path, true_start, mission)


def _check_start(house: House, start: tuple[float, float, float], path: Path) -> None:
    xy = np.array(start[:2])
    inside = 0 < xy[0] < house.size[0] and 0 < xy[1] < house.size[1]
    if not inside or any(box.contains(xy, ROBOT_HALF_WIDTH) for box in house.all_obstacles()):
        raise UserError(f"{path}: robot.start {_xy(xy)} is outside the house or against a wall or furniture; "
                        "move the start pose")
