"""The house as data: walls, rooms, furniture, places, objects, locations, the person, the robot's start.

One YAML file (``assets/house.yaml``, format in ``assets/README.md``) describes the house; the simulator
builds its bodies from a :class:`House` and the map is rasterized from the same :class:`House`, so
nothing about the house is repeated in code. Loading validates everything before anything is built:
unknown keys, missing fields, wrong types, objects inside walls, locations outside the house or inside
furniture each fail with one :class:`~servicebot.errors.UserError` naming the file, line and key.

This module imports no simulator: skills and the CLI may use it freely.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from servicebot.datafile import Section
from servicebot.errors import UserError, unknown_name
from servicebot.skills.gridmap import GridMap, rasterize_boxes

ASSETS = Path(__file__).resolve().parent.parent / "assets"
DEFAULT_HOUSE = ASSETS / "house.yaml"
MIN_DOOR_WIDTH = 0.9
#: Half the side of the robot's square base: a location closer than this to furniture is unreachable.
ROBOT_HALF_WIDTH = 0.21


@dataclass(frozen=True)
class Box:
    """An upright box: centre (x, y) on the floor plan, size (sx, sy, sz), bottom at ``z``, yaw in rad."""

    center: tuple[float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    z: float = 0.0

    @property
    def top(self) -> float:
        return self.z + self.size[2]

    def corners(self) -> np.ndarray:
        """The four floor-plan corners, counter-clockwise, shape (4, 2)."""
        hx, hy = self.size[0] / 2, self.size[1] / 2
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return local @ np.array([[c, s], [-s, c]]) + np.asarray(self.center)

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Which floor-plan points (..., 2) lie inside the footprint grown by ``margin``."""
        d = np.asarray(points, dtype=float) - np.asarray(self.center)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        lx = d[..., 0] * c + d[..., 1] * s
        ly = -d[..., 0] * s + d[..., 1] * c
        return (np.abs(lx) <= self.size[0] / 2 + margin) & (np.abs(ly) <= self.size[1] / 2 + margin)


@dataclass(frozen=True)
class ObjectType:
    """A catalog entry: shape, size, mass, friction, render colour and HSV ranges."""

    name: str
    shape: str  # cylinder | sphere | box
    size: tuple[float, float, float]  # bounding box (x, y, z)
    mass: float
    friction: float
    color: tuple[float, float, float]
    hsv_ranges: tuple[tuple[tuple[int, int, int], tuple[int, int, int]], ...]
    radius: float = 0.0

    @property
    def height(self) -> float:
        return self.size[2]


@dataclass(frozen=True)
class Furniture:
    name: str
    box: Box
    color: tuple[float, float, float]
    movable: bool = False  # extra obstacles from a scenario are not on the robot's map


@dataclass(frozen=True)
class Place:
    """A surface objects can be put on: its height and the rectangle of its usable area."""

    name: str
    furniture: str
    height: float
    area: Box  # z = height, size[2] = 0


@dataclass(frozen=True)
class PlacedObject:
    name: str
    type: ObjectType
    place: str
    position: tuple[float, float, float]  # the object's centre of mass
    yaw: float


@dataclass(frozen=True)
class Location:
    name: str
    pose: tuple[float, float, float]  # x, y, yaw (rad)
    place: str | None = None


@dataclass(frozen=True)
class Person:
    position: tuple[float, float]
    yaw: float
    image: Path
    height: float = 1.7


@dataclass(frozen=True)
class Room:
    name: str
    min: tuple[float, float]
    max: tuple[float, float]


@dataclass(frozen=True)
class House:
    """Everything the house file says, with derived geometry (wall boxes with the doors cut out)."""

    name: str
    file: Path
    size: tuple[float, float]
    wall_height: float
    wall_thickness: float
    walls: tuple[Box, ...]
    doors: tuple[Box, ...]
    rooms: tuple[Room, ...]
    furniture: tuple[Furniture, ...]
    places: dict[str, Place]
    catalog: dict[str, ObjectType]
    objects: tuple[PlacedObject, ...]
    locations: dict[str, Location]
    person: Person | None
    start: tuple[float, float, float]  # where the robot is told it starts this run (a scenario may change it)
    home: tuple[float, float, float] | None = None  # the house file's start pose: where "go home" goes

    @property
    def home_pose(self) -> tuple[float, float, float]:
        return self.home if self.home is not None else self.start

    # --- lookups with one clear message for an unknown name --------------------------------------
    def location(self, name: str) -> Location:
        if name not in self.locations:
            raise unknown_name("location", name, list(self.locations))
        return self.locations[name]

    def place(self, name: str) -> Place:
        if name not in self.places:
            raise unknown_name("place", name, list(self.places))
        return self.places[name]

    def object(self, name: str) -> PlacedObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise unknown_name("object", name, [o.name for o in self.objects])

    def object_names(self) -> list[str]:
        return [o.name for o in self.objects]

    def location_names(self) -> list[str]:
        return list(self.locations)

    def room_of(self, x: float, y: float) -> str | None:
        for room in self.rooms:
            if room.min[0] <= x <= room.max[0] and room.min[1] <= y <= room.max[1]:
                return room.name
        return None

    def static_obstacles(self) -> list[Box]:
        """Walls and furniture that are on the map (not scenario extras)."""
        return list(self.walls) + [f.box for f in self.furniture if not f.movable]

    def all_obstacles(self) -> list[Box]:
        return list(self.walls) + [f.box for f in self.furniture]


# ------------------------------------------------------------------------------------------------
# Loading
# ------------------------------------------------------------------------------------------------

def load_catalog(path: str | Path) -> dict[str, ObjectType]:
    """Read the object catalog (``assets/objects.yaml``)."""
    top = Section.load(path)
    catalog: dict[str, ObjectType] = {}
    for name, entry in top.named_sections("objects"):
        shape = entry.string("shape", choices=["cylinder", "sphere", "box"])
        radius = 0.0
        if shape == "cylinder":
            radius = entry.number("radius", minimum=0.005)
            height = entry.number("height", minimum=0.005)
            size = (2 * radius, 2 * radius, height)
        elif shape == "sphere":
            radius = entry.number("radius", minimum=0.005)
            size = (2 * radius,) * 3
        else:
            size = entry.vector("size", 3, hint="[sx, sy, sz] in metres")
        ranges = entry.raw("hsv")
        if not (isinstance(ranges, list) and ranges and all(
                isinstance(r, list) and len(r) == 2 and all(isinstance(v, list) and len(v) == 3 for v in r)
                for r in ranges)):
            raise entry.error("expected a list of [[h, s, v], [h, s, v]] ranges (H 0-179, S and V 0-255)", "hsv")
        hsv = tuple((tuple(int(v) for v in lo), tuple(int(v) for v in hi)) for lo, hi in ranges)
        color = entry.vector("color", 3, hint="[r, g, b] from 0 to 1")
        catalog[name] = ObjectType(
            name=name, shape=shape, size=size, radius=radius,
            mass=entry.number("mass", minimum=0.001), friction=entry.number("friction", 1.0, minimum=0.0),
            color=color, hsv_ranges=hsv)
        entry.done()
    top.done()
    if not catalog:
        raise top.error("the catalog lists no objects", "objects")
    return catalog


def _wall_boxes(start: np.ndarray, end: np.ndarray, doors: list[tuple[float, float]], thickness: float,
                height: float) -> tuple[list[Box], list[Box]]:
    """Split one wall centre line into boxes around its doorways; also return the door openings."""
    length = float(np.linalg.norm(end - start))
    direction = (end - start) / length
    yaw = math.atan2(direction[1], direction[0])
    cuts = sorted((at - w / 2, at + w / 2) for at, w in doors)
    solid, openings = [], []
    cursor = -thickness / 2  # walls overlap at corners by half a thickness
    for lo, hi in cuts + [(length + thickness / 2, length + thickness / 2)]:
        if lo - cursor > 1e-6:
            mid = start + direction * (cursor + lo) / 2
            solid.append(Box((float(mid[0]), float(mid[1])), (lo - cursor, thickness, height), yaw))
        if hi > lo:
            mid = start + direction * (lo + hi) / 2
            openings.append(Box((float(mid[0]), float(mid[1])), (hi - lo, thickness, height), yaw))
        cursor = hi
    return solid, openings


def load_house(path: str | Path = DEFAULT_HOUSE) -> House:
    """Read and validate a house file; raise one UserError naming the file, line and key on bad input."""
    path = Path(path)
    top = Section.load(path)
    name = top.string("name", "house")
    size = top.vector("size", 2, hint="[width_x, depth_y] in metres")
    if min(size) <= 1.0:
        raise top.error("expected a house larger than 1 x 1 m", "size")
    wall_height = top.number("wall_height", 2.0, minimum=0.5)
    thickness = top.number("wall_thickness", 0.1, minimum=0.02, maximum=0.5)
    catalog_file = path.parent / top.string("catalog", "objects.yaml")
    if not catalog_file.is_file():
        raise top.error(f"object catalog {catalog_file} not found; set 'catalog' to its path relative to the "
                        "house file (the project's is assets/objects.yaml)", "catalog")
    catalog = load_catalog(catalog_file)

    walls: list[Box] = []
    doors: list[Box] = []
    for wall in top.sections("walls"):
        a = np.array(wall.vector("from", 2, hint="[x, y]"))
        b = np.array(wall.vector("to", 2, hint="[x, y]"))
        length = float(np.linalg.norm(b - a))
        if length < 0.05:
            raise wall.error("a wall needs 'from' and 'to' at least 5 cm apart", "to")
        cut = []
        for door in wall.sections("doors", None):
            at = door.number("at")
            width = door.number("width", minimum=MIN_DOOR_WIDTH)
            if at - width / 2 < 0 or at + width / 2 > length:
                raise door.error(f"the doorway must lie within the wall (0 .. {length:.2f} m along it)", "at")
            door.done()
            cut.append((at, width))
        wall.done()
        solid, openings = _wall_boxes(a, b, cut, thickness, wall_height)
        walls += solid
        doors += openings

    rooms = []
    for room in top.sections("rooms", None):
        rooms.append(Room(room.string("name"), room.vector("min", 2), room.vector("max", 2)))
        room.done()

    furniture: list[Furniture] = []
    for item in top.sections("furniture"):
        box = Box(item.vector("center", 2, hint="[x, y]"), item.vector("size", 3, hint="[sx, sy, sz] in metres"),
                  math.radians(item.number("yaw", 0.0)))
        if min(box.size) <= 0:
            raise item.error("expected positive sizes", "size")
        furniture.append(Furniture(item.string("name"), box, item.vector("color", 3, (0.6, 0.5, 0.4))))
        item.done()
    furniture_by_name = {f.name: f for f in furniture}
    if len(furniture_by_name) != len(furniture):
        raise top.error("two pieces of furniture share a name", "furniture")

    places: dict[str, Place] = {}
    for entry in top.sections("places"):
        pname = entry.string("name")
        fname = entry.string("furniture")
        if fname not in furniture_by_name:
            raise entry.error(f"no furniture named '{fname}'; known: {', '.join(furniture_by_name)}", "furniture")
        margin = entry.number("margin", 0.05, minimum=0.0)
        fbox = furniture_by_name[fname].box
        area = (fbox.size[0] - 2 * margin, fbox.size[1] - 2 * margin)
        if min(area) <= 0.05:
            raise entry.error(f"margin {margin} leaves no usable area on '{fname}'", "margin")
        places[pname] = Place(pname, fname, fbox.top, Box(fbox.center, (*area, 0.0), fbox.yaw, fbox.top))
        entry.done()

    objects: list[PlacedObject] = []
    object_where: dict[str, str] = {}
    for entry in top.sections("objects"):
        oname = entry.string("name")
        if oname not in catalog:
            raise entry.error(f"'{oname}' is not in the catalog {catalog_file.name}; known: {', '.join(catalog)}",
                              "name")
        pname = entry.string("place")
        if pname not in places:
            raise entry.error(f"no place named '{pname}'; known: {', '.join(places)}", "place")
        xy = entry.vector("position", 2, hint="[x, y] on the place's surface")
        objects.append(PlacedObject(oname, catalog[oname], pname, (xy[0], xy[1], places[pname].height
                                                                   + catalog[oname].height / 2),
                                    math.radians(entry.number("yaw", 0.0))))
        object_where[oname] = entry.where("position")
        entry.done()

    locations: dict[str, Location] = {}
    location_where: dict[str, str] = {}
    for lname, entry in top.named_sections("locations"):
        pose = entry.vector("pose", 3, hint="[x, y, yaw_deg]")
        lplace = entry.string("place", None)
        if lplace is not None and lplace not in places:
            raise entry.error(f"no place named '{lplace}'; known: {', '.join(places)}", "place")
        locations[lname] = Location(lname, (pose[0], pose[1], math.radians(pose[2])), lplace)
        location_where[lname] = entry.where("pose")
        entry.done()
    if not locations:
        raise top.error("the house needs at least one named location", "locations")

    person = None
    pentry = top.section("person", None)
    if pentry is not None:
        image = path.parent / pentry.string("image")
        if not image.is_file():
            raise pentry.error(f"image file {image} not found; put the photo under assets/people/", "image")
        person = Person(pentry.vector("position", 2, hint="[x, y]"), math.radians(pentry.number("yaw", 0.0)),
                        image, pentry.number("height", 1.7, minimum=1.0, maximum=2.2))
        pentry.done()

    rentry = top.section("robot")
    start_value = rentry.raw("start")
    if isinstance(start_value, str):
        if start_value not in locations:
            raise rentry.error(f"no location named '{start_value}'; known: {', '.join(locations)}", "start")
        start = locations[start_value].pose
    else:
        xyyaw = rentry.vector("start", 3, hint="[x, y, yaw_deg] or a location name")
        start = (xyyaw[0], xyyaw[1], math.radians(xyyaw[2]))
    rentry.done()
    top.done()

    house = House(name, path, size, wall_height, thickness, tuple(walls), tuple(doors), tuple(rooms),
                  tuple(furniture), places, catalog, tuple(objects), locations, person, start, home=start)
    _check_geometry(house, object_where, location_where)
    return house


def _xy(point) -> str:
    return f"({point[0]:.2f}, {point[1]:.2f})"


def _check_geometry(house: House, object_where: dict[str, str], location_where: dict[str, str]) -> None:
    """Objects on their place and clear of walls; locations inside the house and clear of the walls and
    furniture of the house file (scenario obstacles are checked by the scenario)."""
    for obj in house.objects:
        place = house.places[obj.place]
        xy = np.array(obj.position[:2])
        r = max(obj.type.size[:2]) / 2
        if any(wall.contains(xy, r) for wall in house.walls):
            raise UserError(f"{object_where[obj.name]}: object '{obj.name}' at {_xy(xy)} is inside a wall; "
                            f"move it onto the '{obj.place}' surface")
        if not place.area.contains(xy):
            raise UserError(f"{object_where[obj.name]}: object '{obj.name}' at {_xy(xy)} is not on the usable "
                            f"area of '{obj.place}' (centre {place.area.center}, size {place.area.size[:2]})")
    for name, loc in house.locations.items():
        xy = np.array(loc.pose[:2])
        inside = 0 < xy[0] < house.size[0] and 0 < xy[1] < house.size[1]
        if not inside:
            raise UserError(f"{location_where[name]}: location '{name}' at {_xy(xy)} is outside the house "
                            f"(0..{house.size[0]} x 0..{house.size[1]} m)")
        for f in house.furniture:
            if not f.movable and f.box.contains(xy, ROBOT_HALF_WIDTH):
                raise UserError(f"{location_where[name]}: location '{name}' at {_xy(xy)} is inside or against "
                                f"'{f.name}'; the robot needs {ROBOT_HALF_WIDTH} m clearance")
        if any(w.contains(xy, ROBOT_HALF_WIDTH) for w in house.walls):
            raise UserError(f"{location_where[name]}: location '{name}' at {_xy(xy)} is inside or against a "
                            f"wall; move it {ROBOT_HALF_WIDTH} m clear")


MAP_MARGIN = 0.5  # metres of unknown border around the house on the map


def occupancy_map(house: House, resolution: float = 0.05, include_movable: bool = False) -> GridMap:
    """The house's occupancy grid: walls and furniture occupied, the inside free, outside unknown.

    Scenario extras (``movable`` furniture, e.g. a box in a corridor) are left out by default: the robot's
    map does not know them.
    """
    obstacles = house.all_obstacles() if include_movable else house.static_obstacles()
    extent = (-MAP_MARGIN, -MAP_MARGIN, house.size[0] + MAP_MARGIN, house.size[1] + MAP_MARGIN)
    outline = Box((house.size[0] / 2, house.size[1] / 2), (house.size[0], house.size[1], 0.0))
    return rasterize_boxes(obstacles, extent, resolution, known_area=outline)
