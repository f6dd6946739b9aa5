"""Seeded camera views of the simulated house for training and scoring perception (tooling, like the scorer).

The recognizer must learn from the pictures the robot's camera really takes, and the perception benchmark
must score on them. :class:`ViewStager` builds one :class:`~servicebot.sim.world.SimWorld` with the house's
objects plus *clutter* (catalog colours on things that are none of the target objects: an orange ball, a red
box, a yellow box) and then, view after view, without running physics:

1. picks a surface the house names a location for (desk, dining table, kitchen counter, low table, shelf);
2. puts a random subset of the objects on it at free random spots (the pringles lying now and then), and
   parks the others far outside the house;
3. stands the robot in front of it, facing it as from its location, the near edge 0.3-0.8 m ahead
   (objects 0.6-1.5 m from the camera), sideways +-0.3 m, turned +-20 deg; aims the head at a random point of the surface (a little off, so objects are cut by the image
   border too) and draws a random light direction;
4. renders the head camera with PyBullet's segmentation mask.

Each :class:`StagedView` carries the frame, the per-pixel body ids and the ground truth (true object
centres in the map and base frames, the true robot pose). Same seed, same views. Ground truth here is for
training labels and scoring only; the robot's skills never see it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pybullet as p

from servicebot.house import House, ObjectType, PlacedObject
from servicebot.messages import RGBDImage
from servicebot.sim.world import SimWorld
from servicebot.skills.head_control import HeadController
from servicebot.skills.kinematics import load_robot

#: Furniture edge beyond a place's usable area (the house's place margins are 0.06-0.1 m).
EDGE_MARGIN = 0.08
#: Where unused objects wait: far outside the house (the camera sees at most 10 m).
PARK_ORIGIN = (-60.0, -60.0)


@dataclass(frozen=True)
class StagedView:
    image: RGBDImage
    segmentation: np.ndarray  # (H, W) int32 body ids, -1 where nothing
    place: str
    robot_pose: np.ndarray  # true (x, y, yaw) in the map frame
    centres_map: dict[str, np.ndarray]  # true centre of every object staged on the surface (targets and clutter)
    lying: dict[str, bool]
    names_by_id: dict[int, str]  # body id -> object name, for every object in the world

    def centre_in_base(self, name: str) -> np.ndarray:
        """An object's true centre in base_link at the moment of the view."""
        x, y, yaw = self.robot_pose
        d = self.centres_map[name] - np.array([x, y, 0.0])
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])

    def visible_pixels(self, name: str, world_ids: dict[str, int]) -> int:
        return int((self.segmentation == world_ids[name]).sum())


class ViewStager:
    """One world with the house's objects and ``clutter`` placed for seeded views (``view(rng)``)."""

    def __init__(self, house: House, clutter: tuple[str, ...], seed: int = 0, renderer: str = "auto"):
        missing = [n for n in clutter if n not in house.catalog]
        if missing:
            raise ValueError(f"clutter {missing} is not in the object catalog")
        present = {o.name for o in house.objects}
        targets_absent = [n for n in house.catalog if n not in present and n not in clutter]
        extra = [self._parked(house.catalog[n], i) for i, n in enumerate(list(clutter) + targets_absent)
                 if n not in present]
        self.house = replace(house, objects=tuple(house.objects) + tuple(extra))
        self.world = SimWorld(self.house, seed=seed, renderer=renderer)
        self.clutter = tuple(clutter)
        self.names = [str(n) for n in self.world.object_ids]
        self.types: dict[str, ObjectType] = {n: self.house.catalog[n] for n in self.names}
        self.head = HeadController(load_robot())
        lower, upper = self.head.chain.lower, self.head.chain.upper
        self._head_limits = (np.asarray(lower, dtype=float), np.asarray(upper, dtype=float))
        self.surfaces = [(loc, house.places[loc.place]) for loc in house.locations.values() if loc.place]
        if not self.surfaces:
            raise ValueError("the house has no location facing a surface to stage views on")

    @staticmethod
    def _parked(otype: ObjectType, index: int) -> PlacedObject:
        return PlacedObject(otype.name, otype, "", (PARK_ORIGIN[0] + index, PARK_ORIGIN[1], otype.height / 2), 0.0)

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> "ViewStager":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- moving things without physics ------------------------------------------------------------
    def _put(self, name: str, position, yaw: float, lying: bool = False) -> None:
        roll = math.pi / 2 if lying else 0.0
        p.resetBasePositionAndOrientation(self.world.object_ids[name], list(position),
                                          p.getQuaternionFromEuler([roll, 0.0, yaw]),
                                          physicsClientId=self.world.client)

    def _set_joint(self, name: str, value: float) -> None:
        robot = self.world.robot
        p.resetJointState(robot.body, robot.joint_index[name], value, physicsClientId=self.world.client)

    def set_robot(self, x: float, y: float, yaw: float, pan: float, tilt: float) -> None:
        for name, value in (("base_x", x), ("base_y", y), ("base_yaw", yaw), ("head_pan", pan), ("head_tilt", tilt)):
            self._set_joint(name, value)
        self.world.robot.set_head(pan, tilt)  # hold the head there should physics run

    def park_all(self) -> None:
        for i, name in enumerate(self.names):
            t = self.types[name]
            self._put(name, (PARK_ORIGIN[0] + 2 * i, PARK_ORIGIN[1], t.height / 2), 0.0)

    # --- one view ---------------------------------------------------------------------------------
    def stage(self, rng: np.random.Generator, place_index: int | None = None, target_probability: float = 0.85,
              clutter_count: tuple[int, int] = (1, 3), lying_probability: float = 0.15,
              standoff: tuple[float, float] = (0.3, 0.8)) -> tuple[str, dict, dict]:
        """Arrange objects on a random surface; returns (place, centres_map, lying)."""
        location, place = self.surfaces[rng.integers(len(self.surfaces))] if place_index is None else \
            self.surfaces[place_index]
        self.park_all()
        targets = [n for n in self.names if n not in self.clutter]
        chosen = [n for n in targets if rng.uniform() < target_probability]
        count = int(rng.integers(clutter_count[0], clutter_count[1] + 1))
        chosen += [str(n) for n in rng.choice(list(self.clutter), size=min(count, len(self.clutter)), replace=False)]
        order = [str(n) for n in rng.permutation(chosen)]
        area = place.area
        c, s = math.cos(area.yaw), math.sin(area.yaw)
        placed: list[tuple[float, float, float]] = []
        centres, lying = {}, {}
        for name in order:
            t = self.types[name]
            lie = t.shape == "cylinder" and name == "pringles" and rng.uniform() < lying_probability
            footprint = t.height / 2 if lie else max(t.size[0], t.size[1]) / 2
            for _ in range(60):
                lx = rng.uniform(-area.size[0] / 2 + footprint, area.size[0] / 2 - footprint)
                ly = rng.uniform(-area.size[1] / 2 + footprint, area.size[1] / 2 - footprint)
                x, y = area.center[0] + c * lx - s * ly, area.center[1] + s * lx + c * ly
                if all(math.hypot(x - px, y - py) > footprint + pr + 0.02 for px, py, pr in placed):
                    break
            else:
                continue  # no room left on this surface
            placed.append((x, y, footprint))
            z = area.z + (t.radius if lie else t.height / 2)
            yaw = float(rng.uniform(-math.pi, math.pi))
            self._put(name, (x, y, z), yaw, lie)
            centres[name] = np.array([x, y, z])
            lying[name] = lie
        # The robot: facing the surface as from its location, its near edge 0.3-0.8 m ahead (so the objects
        # are 0.6-1.5 m from the camera), sideways +-0.3 m, turned +-20 deg.
        lx, ly, lyaw = location.pose
        heading = np.array([math.cos(lyaw), math.sin(lyaw)])
        extent = float(np.max(np.abs((area.corners() - np.asarray(area.center)) @ heading)))
        back = extent + EDGE_MARGIN + rng.uniform(*standoff)
        side = rng.uniform(-0.3, 0.3)
        x = area.center[0] - back * heading[0] - side * heading[1]
        y = area.center[1] - back * heading[1] + side * heading[0]
        yaw = lyaw + math.radians(rng.uniform(-20, 20))
        aim = np.array([area.center[0] + c * rng.uniform(-0.5, 0.5) * area.size[0]
                        - s * rng.uniform(-0.5, 0.5) * area.size[1],
                        area.center[1] + s * rng.uniform(-0.5, 0.5) * area.size[0]
                        + c * rng.uniform(-0.5, 0.5) * area.size[1], area.z + 0.06])
        d = aim - np.array([x, y, 0.0])
        in_base = np.array([math.cos(yaw) * d[0] + math.sin(yaw) * d[1], -math.sin(yaw) * d[0] + math.cos(yaw) * d[1],
                            d[2]])
        command = self.head.look_at(in_base)
        pan = float(np.clip(command.pan + rng.uniform(-0.12, 0.12), *(v[0] for v in self._head_limits)))
        tilt = float(np.clip(command.tilt + rng.uniform(-0.1, 0.1), *(v[1] for v in self._head_limits)))
        self.set_robot(x, y, yaw, pan, tilt)
        # Light from anywhere above the horizon.
        self.world.camera.light_direction = [float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)),
                                             float(rng.uniform(0.2, 1.0))]
        return place.name, centres, lying

    def view(self, rng: np.random.Generator, **options) -> StagedView:
        """Stage a random arrangement and render it (with the segmentation mask)."""
        place, centres, lying = self.stage(rng, **options)
        image, segmentation = self.world.capture(segmentation=True)
        names_by_id = {body: name for name, body in self.world.object_ids.items()}
        return StagedView(image, segmentation, place, self.world.robot.base_pose(), centres, lying, names_by_id)


def seeded_views(stager: ViewStager, seed: int, count: int, **options):
    """``count`` views, each from its own generator ``default_rng([seed, i])`` (any prefix is reproducible)."""
    for i in range(count):
        yield stager.view(np.random.default_rng([seed, i]), **options)
