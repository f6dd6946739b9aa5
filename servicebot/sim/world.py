"""The simulated world: the house built from its file, the robot, its sensors, a fixed-step clock.

A small environment API in the spirit of gymnasium::

    world = SimWorld(house, seed=3)          # builds everything; the same seed gives the same run
    world.robot.set_base_velocity(0.3, 0.0)  # actuators
    world.step(seconds=1.0)                  # physics at 240 Hz; sensors update at their own rates
    scan = world.sensors.scan               # the latest readings (messages), never ground truth
    world.close()

Ground truth (true poses, contacts) is in :mod:`servicebot.sim.ground_truth`, for scoring and tests only.
"""
from __future__ import annotations

import math
import os
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p

from servicebot.errors import UserError
from servicebot.house import Box, House, PlacedObject
from servicebot.messages import Collision, JointState, LaserScan, Odometry, SensorNoise
from servicebot.sim.clock import SimClock
from servicebot.sim.quiet import quiet_c_output
from servicebot.sim.robot import Robot
from servicebot.sim.sensors import ROBOT_GROUP, WORLD_GROUP, EglRenderer, Lidar, RGBDCamera, WheelOdometry

FLOOR_COLOR = (0.78, 0.72, 0.62, 1.0)
WALL_COLOR = (0.93, 0.92, 0.88, 1.0)
SKIN = (0.85, 0.68, 0.55, 1.0)
PHOTO_PANEL = Path(__file__).resolve().parents[2] / "assets" / "people" / "photo_panel.obj"


def _display_available() -> bool:
    """Whether an X display is reachable; PyBullet's GUI would otherwise exit the whole process."""
    display = os.environ.get("DISPLAY", "")
    if not display:
        return False
    host, _, number = display.rpartition(":")
    if host not in ("", "unix"):
        return True  # a remote display: let PyBullet try
    return os.path.exists(f"/tmp/.X11-unix/X{number.split('.')[0]}")


def _disconnect(client: int) -> None:
    if p.isConnected(client):
        with quiet_c_output():
            p.disconnect(client)


@dataclass
class Readings:
    """The latest reading of every sensor (what the skills may see)."""

    scan: LaserScan | None = None
    odometry: Odometry | None = None
    joints: JointState | None = None


class SimWorld:
    """PyBullet house + robot. One instance per physics client; several may coexist in one process."""

    TIMESTEP = 1.0 / 240.0

    def __init__(self, house: House, seed: int = 0, gui: bool = False, noise: SensorNoise | None = None,
                 renderer: str = "auto", start: tuple[float, float, float] | None = None,
                 solver_iterations: int = 20, odometry_origin: tuple[float, float, float] | None = None):
        self.house = house
        self.seed = seed
        self.noise = noise or SensorNoise()
        self.rng = np.random.default_rng(seed)
        self.client = self._connect(gui)
        # Disconnect when closed or collected, exactly once (client ids are reused: never disconnect twice).
        self._finalizer = weakref.finalize(self, _disconnect, self.client)
        self.renderer = "tiny"
        with quiet_c_output():
            egl = renderer in ("auto", "egl") and not gui and EglRenderer.load(self.client) is not None
        if egl:
            self.renderer = "egl"
        elif renderer == "egl" and not gui:
            raise UserError("the EGL renderer did not load here; use --renderer tiny")
        p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        p.setTimeStep(self.TIMESTEP, physicsClientId=self.client)
        p.setPhysicsEngineParameter(numSolverIterations=solver_iterations, deterministicOverlappingPairs=1,
                                    physicsClientId=self.client)
        self.clock = SimClock(self.TIMESTEP)
        self.body_names: dict[int, str] = {}
        self.object_ids: dict[str, int] = {}
        self._build_house()
        # The robot really stands at ``start``. Its odometry frame is laid on the map at ``odometry_origin``,
        # the start pose it is told (by default where it really starts); a scenario passes its nominal start
        # there, so the scenario's start noise is an error the robot has to localize away.
        start = start if start is not None else house.start
        self.robot = Robot(self.client, start)
        self._set_robot_collision_group()
        self.lidar = Lidar(self.client, self.robot, self.noise, np.random.default_rng([seed, 1]))
        self.camera = RGBDCamera(self.client, self.robot, self.noise, np.random.default_rng([seed, 2]),
                                 renderer=self.renderer)
        self.odometry = WheelOdometry(self.robot, self.noise, np.random.default_rng([seed, 3]),
                                      origin=odometry_origin if odometry_origin is not None else start)
        self.sensors = Readings()
        self._lidar_every = max(1, round(1.0 / (self.lidar.rate_hz * self.TIMESTEP)))
        self._odom_every = max(1, round(1.0 / (self.odometry.rate_hz * self.TIMESTEP)))
        self._contact_every = max(1, round(1.0 / (30.0 * self.TIMESTEP)))
        self._touching: set[tuple[int, int]] = set()
        self.collision_log: list[Collision] = []
        self._step_hooks: list = []
        # Let objects settle on their surfaces before time starts.
        for _ in range(60):
            p.stepSimulation(physicsClientId=self.client)
        self._update_sensors(force=True)

    # --- construction -------------------------------------------------------------------------------
    @staticmethod
    def _connect(gui: bool) -> int:
        if gui:
            if not _display_available():
                raise UserError("--gui needs a display (DISPLAY is unset or its X server is not running); run "
                                "without --gui for headless rendering, or start one, e.g. `xvfb-run servicebot ...`")
            try:
                with quiet_c_output():
                    client = p.connect(p.GUI)
            except p.error:
                client = -1
            if client < 0:
                raise UserError("--gui needs a display (none found: is DISPLAY set?); run without --gui for "
                                "headless rendering")
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=client)
            return client
        return p.connect(p.DIRECT)

    def _static_box(self, box: Box, color, name: str) -> int:
        half = [box.size[0] / 2, box.size[1] / 2, box.size[2] / 2]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(color), physicsClientId=self.client)
        orn = p.getQuaternionFromEuler([0, 0, box.yaw])
        body = p.createMultiBody(0, col, vis, [box.center[0], box.center[1], box.z + half[2]], orn,
                                 physicsClientId=self.client)
        p.setCollisionFilterGroupMask(body, -1, WORLD_GROUP, 0xFF, physicsClientId=self.client)
        self.body_names[body] = name
        return body

    def _build_house(self) -> None:
        h = self.house
        floor = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=self.client)
        floor_vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[h.size[0] / 2 + 0.5, h.size[1] / 2 + 0.5, 0.001],
                                        rgbaColor=list(FLOOR_COLOR), physicsClientId=self.client)
        self.floor = p.createMultiBody(0, floor, floor_vis, [h.size[0] / 2, h.size[1] / 2, 0],
                                       physicsClientId=self.client)
        p.setCollisionFilterGroupMask(self.floor, -1, WORLD_GROUP, 0xFF, physicsClientId=self.client)
        self.body_names[self.floor] = "floor"
        for wall in h.walls:
            self._static_box(wall, WALL_COLOR, "wall")
        for item in h.furniture:
            self._static_box(item.box, (*item.color, 1.0), f"furniture:{item.name}")
        for obj in h.objects:
            self.object_ids[obj.name] = self._add_object(obj)
        if h.person is not None:
            self._add_person()

    def _add_object(self, obj: PlacedObject) -> int:
        t = obj.type
        rgba = [*t.color, 1.0]
        c = self.client
        if t.shape == "cylinder":
            col = p.createCollisionShape(p.GEOM_CYLINDER, radius=t.radius, height=t.height, physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_CYLINDER, radius=t.radius, length=t.height, rgbaColor=rgba,
                                      physicsClientId=c)
        elif t.shape == "sphere":
            col = p.createCollisionShape(p.GEOM_SPHERE, radius=t.radius, physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_SPHERE, radius=t.radius, rgbaColor=rgba, physicsClientId=c)
        else:
            half = [s / 2 for s in t.size]
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c)
        body = p.createMultiBody(t.mass, col, vis, list(obj.position), p.getQuaternionFromEuler([0, 0, obj.yaw]),
                                 physicsClientId=c)
        p.changeDynamics(body, -1, lateralFriction=t.friction, spinningFriction=0.002, rollingFriction=0.0005,
                         restitution=0.0, physicsClientId=c)
        # Mostly matte: strong highlights would wash the colour out of the object's HSV range.
        p.changeVisualShape(body, -1, specularColor=[0.15, 0.15, 0.15], physicsClientId=c)
        p.setCollisionFilterGroupMask(body, -1, WORLD_GROUP, 0xFF, physicsClientId=c)
        self.body_names[body] = f"object:{obj.name}"
        return body

    def _add_person(self) -> None:
        """A standing figure (legs, torso, arms, head) holding up its photo at chest height, facing its yaw."""
        person = self.house.person
        c = self.client
        yaw = person.yaw
        fwd = np.array([math.cos(yaw), math.sin(yaw)])
        side = np.array([-math.sin(yaw), math.cos(yaw)])
        base = np.array(person.position)
        hgt = person.height
        orn = p.getQuaternionFromEuler([0, 0, yaw])
        parts = [  # (offset forward, offset side, z centre, half extents)
            (0.0, 0.09, hgt * 0.24, (0.07, 0.07, hgt * 0.24)),
            (0.0, -0.09, hgt * 0.24, (0.07, 0.07, hgt * 0.24)),
            (0.0, 0.0, hgt * 0.64, (0.11, 0.2, hgt * 0.16)),
        ]
        links = []
        for f, s, z, half in parts:
            xy = base + f * fwd + s * side
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.25, 0.3, 0.45, 1],
                                      physicsClientId=c)
            links.append(p.createMultiBody(0, col, vis, [xy[0], xy[1], z], orn, physicsClientId=c))
        head = p.createVisualShape(p.GEOM_SPHERE, radius=0.11, rgbaColor=list(SKIN), physicsClientId=c)
        head_col = p.createCollisionShape(p.GEOM_SPHERE, radius=0.11, physicsClientId=c)
        links.append(p.createMultiBody(0, head_col, head, [base[0], base[1], hgt * 0.8 + 0.12], orn,
                                       physicsClientId=c))
        # The photo: a thin panel in front of the chest whose front face carries the image.
        import cv2  # local: only the person needs image decoding here

        image = cv2.imread(str(person.image))
        if image is None:
            raise UserError(f"{person.image}: not a readable image; give a JPEG or PNG photo")
        aspect = image.shape[1] / image.shape[0]
        panel_h = 0.5
        panel_w = panel_h * aspect
        center = base + 0.16 * fwd
        # A textured quad facing the person's front (a box would spread the texture over all its faces).
        vis = p.createVisualShape(p.GEOM_MESH, fileName=str(PHOTO_PANEL), meshScale=[1, panel_w, panel_h],
                                  rgbaColor=[1, 1, 1, 1], physicsClientId=c)
        panel = p.createMultiBody(0, -1, vis, [center[0], center[1], hgt * 0.62], orn, physicsClientId=c)
        texture = p.loadTexture(str(person.image), physicsClientId=c)
        p.changeVisualShape(panel, -1, textureUniqueId=texture, physicsClientId=c)
        for body in links:
            p.setCollisionFilterGroupMask(body, -1, WORLD_GROUP, 0xFF, physicsClientId=c)
            self.body_names[body] = "person"
        self.body_names[panel] = "person"
        self.person_ids = links + [panel]

    def _set_robot_collision_group(self) -> None:
        for link in range(-1, p.getNumJoints(self.robot.body, physicsClientId=self.client)):
            p.setCollisionFilterGroupMask(self.robot.body, link, ROBOT_GROUP, WORLD_GROUP,
                                          physicsClientId=self.client)

    # --- running ------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.clock.time

    def step(self, steps: int | None = None, seconds: float | None = None) -> Readings:
        """Advance physics by ``steps`` (default 1) or ``seconds``; sensors refresh at their own rates."""
        n = steps if steps is not None else (round(seconds / self.TIMESTEP) if seconds is not None else 1)
        for _ in range(n):
            for hook in self._step_hooks:
                hook(self.TIMESTEP)
            self.robot.apply_base(self.TIMESTEP)
            self.robot.apply_arm_torques()
            p.stepSimulation(physicsClientId=self.client)
            self.clock.tick()
            self._update_sensors()
        return self.sensors

    def add_step_hook(self, hook):
        """Call ``hook(dt)`` before every physics step (controllers that must run at 240 Hz)."""
        self._step_hooks.append(hook)
        return lambda: self._step_hooks.remove(hook) if hook in self._step_hooks else None

    def raw_step(self) -> None:
        """One bare stepSimulation with no actuators or sensors (the benchmark's baseline)."""
        p.stepSimulation(physicsClientId=self.client)

    def _update_sensors(self, force: bool = False) -> None:
        tick, t = self.clock.ticks, self.clock.time
        if force or tick % self._odom_every == 0:
            self.sensors.odometry = self.odometry.update(t, self._odom_every * self.TIMESTEP)
        if force or tick % self._lidar_every == 0:
            self.sensors.scan = self.lidar.scan(t)
            self.sensors.joints = self.robot.joint_state(t)
        if force or tick % self._contact_every == 0:
            self._check_collisions(t)

    def _check_collisions(self, stamp: float) -> None:
        """Record a Collision event when a robot link starts touching a wall or furniture."""
        touching = set()
        for contact in p.getContactPoints(bodyA=self.robot.body, physicsClientId=self.client):
            if contact[8] > 0.0 and contact[9] <= 0.0:
                continue  # within the contact margin but not touching: no force, no collision
            other = self.body_names.get(contact[2], "")
            if other == "wall" or other.startswith("furniture:") or other == "person":
                key = (contact[3], contact[2])
                touching.add(key)
                if key not in self._touching:
                    event = Collision(stamp, self.robot.link_names.get(contact[3], str(contact[3])), other,
                                      tuple(contact[5]), contact[9])
                    self.collision_log.append(event)
        self._touching = touching

    def gripper_contacts(self) -> dict[str, list[str]]:
        """What each gripper's fingers touch now ({"left": ["object:drink"], "right": []}), for the recording."""
        out: dict[str, set[str]] = {"left": set(), "right": set()}
        for contact in p.getContactPoints(bodyA=self.robot.body, physicsClientId=self.client):
            link = self.robot.link_names.get(contact[3], "")
            if "_finger_" in link and contact[9] > 0.0:
                out["left" if link.startswith("la_") else "right"].add(self.body_names.get(contact[2], "robot"))
        return {side: sorted(names) for side, names in out.items()}

    def capture(self, segmentation: bool = False):
        """Render the head camera now (rendering is costly: callers choose when)."""
        with quiet_c_output():  # the EGL context reports itself on some frames
            return self.camera.capture(self.time, segmentation)

    def close(self) -> None:
        self._finalizer()

    def __enter__(self) -> "SimWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
