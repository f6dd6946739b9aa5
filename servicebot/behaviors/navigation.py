"""Navigation behaviours: ``localize``, ``navigate_to`` and ``go_home``, over two shared services.

Services (``context.services``), created on first use:

* ``localizer`` - a :class:`LocalizationService`: the particle filter of
  :mod:`servicebot.skills.localizer` on the robot's map, fed with odometry and scans at every 20 Hz tick
  (through a physics-step hook of the robot interface, so it keeps tracking while other behaviours run,
  e.g. during grasping). ``estimate`` is (x, y, yaw) in the map frame (None before ``localize``),
  ``particles`` the particle set, ``converged`` / ``lost`` its state. Perception and grasping read it.
* ``navigator`` - a :class:`servicebot.skills.navigator.Navigator` on the same map; it keeps its layer of
  obstacles the map does not know from one goal to the next.

``navigate_to`` adds the recoveries Nav2 has around its planner and controller: after a collision
(the bumper: ``robot.collisions_since``) it stops, backs up, marks what it hit and re-plans; when the
localizer detects a kidnapping it stops and turns in place until the particle filter has re-localized
globally, then re-plans; when the navigator fails it clears the obstacle layer and tries again; when
every try failed it asks aloud for the way to be cleared, waits (``ask_for_help`` seconds) and tries
once more. Every recovery is bounded (``attempts``) and a failure names its reason.

The robot's knowledge of where it starts is the house's ``start`` (a scenario's start noise is applied
to the simulated robot only, see :class:`servicebot.scenario.Scenario`): ``localize`` starts tracking around it, or around the
location ``near`` names, with a spread that covers the start noise.
"""
from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.basic import start_speaking
from servicebot.behaviors.registry import register
from servicebot.skills.localizer import GLOBAL, IDLE, Localizer, LocalizerConfig
from servicebot.skills.particle_filter import ParticleFilterConfig
from servicebot.skills.navigator import ARRIVED, FAILED, Navigator, NavigatorConfig

TICK_PERIOD = 0.05  # s: the localizer is fed at the mission's tick rate
START_STD = (0.25, 0.25, 0.2)  # m, m, rad: spread of the tracking start around the nominal start pose


def nominal_start(house) -> tuple[float, float, float]:
    """The start pose the robot is told (a scenario's start noise stays in the simulator)."""
    return tuple(house.start)


def localization_map(house, resolution: float = 0.025):
    """The particle filter's map: walls and furniture of the house file, cells occupied whose centre is inside.

    The planning map (:func:`servicebot.house.occupancy_map`) grows every box by half a cell, which is
    right for planning (conservative) but moves every surface up to a cell towards the robot; a
    localizer that matches ranges against it is pulled away from whatever it faces (5 cm in front of
    the kitchen counter at 0.05 m). Centre-inside cells at 0.025 m leave an unbiased error of at most
    half a cell on every surface.
    """
    from servicebot.house import MAP_MARGIN
    from servicebot.skills.gridmap import FREE, OCCUPIED, UNKNOWN, GridMap

    cols = int(math.ceil((house.size[0] + 2 * MAP_MARGIN) / resolution))
    rows = int(math.ceil((house.size[1] + 2 * MAP_MARGIN) / resolution))
    grid = GridMap(np.full((rows, cols), UNKNOWN, dtype=np.int8), resolution, (-MAP_MARGIN, -MAP_MARGIN))
    centres = grid.cell_centers()
    inside = (centres[..., 0] > 0) & (centres[..., 0] < house.size[0]) & (centres[..., 1] > 0) & (
        centres[..., 1] < house.size[1])
    grid.data[inside] = FREE
    for box in house.static_obstacles():
        corners = box.corners()
        (r0, c0), (r1, c1) = grid.world_to_cell(corners.min(axis=0)), grid.world_to_cell(corners.max(axis=0))
        r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1 + 1, rows), min(c1 + 1, cols)
        if r0 < r1 and c0 < c1:
            grid.data[r0:r1, c0:c1][box.contains(centres[r0:r1, c0:c1])] = OCCUPIED
    return grid


class LocalizationService:
    """The shared localizer of a mission: ``estimate``, ``particles``, ``converged``, ``lost``, ``tick()``."""

    def __init__(self, context, seed: int = 0, config: LocalizerConfig | None = None):
        from servicebot.house import occupancy_map

        self.context = context
        self.grid = occupancy_map(context.house)  # the planning map, shared with the navigator
        self.localization_grid = localization_map(context.house)
        scan = context.robot.scan
        self.localizer = Localizer(self.localization_grid, scan.angles, config or default_localizer_config(),
                                   rng=np.random.default_rng([seed, 77]))
        self._last_feed = -math.inf
        self.observers: list = []  # callables(service) after every feed (e.g. an error sampler in tests)
        hook = getattr(context.robot, "on_physics_step", None)
        self._remove_hook = hook(self._on_physics_step) if hook is not None else None

    # --- what others read ----------------------------------------------------------------------------
    @property
    def estimate(self) -> np.ndarray | None:
        return None if self.localizer.state == IDLE else self.localizer.estimate

    @property
    def particles(self) -> np.ndarray | None:
        return self.localizer.particles

    @property
    def converged(self) -> bool:
        return self.localizer.converged

    @property
    def lost(self) -> bool:
        return self.localizer.state == GLOBAL

    @property
    def state(self) -> str:
        return self.localizer.state

    # --- feeding -------------------------------------------------------------------------------------
    def _on_physics_step(self, dt: float) -> None:
        if self.context.robot.time - self._last_feed >= TICK_PERIOD - 1e-6:
            self.tick()

    def tick(self) -> None:
        """Feed the newest odometry and scan (at most once per sim instant)."""
        robot = self.context.robot
        now = robot.time
        if now <= self._last_feed:
            return
        self._last_feed = now
        odometry = robot.odometry
        self.localizer.feed(odometry.stamp, odometry.pose, robot.scan)
        for observer in self.observers:
            observer(self)

    def close(self) -> None:
        if self._remove_hook is not None:
            self._remove_hook()
            self._remove_hook = None


def default_localizer_config() -> LocalizerConfig:
    """The course's filter with a likelihood sharp enough for centimetre tracking."""
    return LocalizerConfig(filter=ParticleFilterConfig(n_particles=1000, beams=SIGMA_BEAMS[1], sigma=SIGMA_BEAMS[0]))


SIGMA_BEAMS = (0.05, 90)


def localization_service(context) -> LocalizationService:
    service = context.services.get("localizer")
    if service is None:
        seed = getattr(context, "seed", 0)
        service = context.services["localizer"] = LocalizationService(context, seed)
    return service


def navigator_service(context) -> Navigator:
    navigator = context.services.get("navigator")
    if navigator is None:
        localizer = localization_service(context)
        navigator = context.services["navigator"] = Navigator(localizer.grid, NavigatorConfig(
            sensor_offset=float(context.robot.scan.mount[0])))
    return navigator


@register
class Localize(MissionBehaviour):
    """Localize with the particle filter: around the start pose (tracking) or anywhere (global).

    Succeeds when the particle cloud has collapsed (see :mod:`servicebot.skills.localizer`). In global
    mode the robot turns slowly in place so the laser sees more of the house.
    """

    NAME = "localize"
    PARAMS = {"mode": Param(str, default="tracking", help="tracking | global"),
              "near": Param(str, default="", help="location to start tracking around (default: the house start)"),
              "timeout": Param(float, default=30.0, help="sim seconds")}

    def initialise(self) -> None:
        self.service = localization_service(self.context)
        self._deadline = self.context.now + self.params["timeout"]
        mode, near = self.params["mode"], self.params["near"]
        self._problem = None
        if mode not in ("tracking", "global"):
            self._problem = f"unknown localize mode '{mode}'; use tracking or global"
        elif near and near not in self.context.house.locations:
            self._problem = (f"unknown location '{near}' for near; known locations: "
                             f"{', '.join(sorted(self.context.house.locations))}")
        if self._problem:
            return
        if mode == "global":
            self.service.localizer.start_global()
        else:
            near = self.params["near"]
            pose = self.context.house.location(near).pose if near else nominal_start(self.context.house)
            self.service.localizer.start_tracking(pose, START_STD)
        self.event("localize", mode=mode)

    def update(self) -> Status:
        if self._problem:
            return self.fail(self._problem)
        self.service.tick()
        if self.service.converged:
            self.context.robot.stop()
            est = self.service.estimate
            self.event("localized", x=round(float(est[0]), 3), y=round(float(est[1]), 3),
                       yaw_deg=round(math.degrees(est[2]), 1), updates=self.service.localizer.updates)
            return Status.SUCCESS
        if self.context.now > self._deadline:
            self.context.robot.stop()
            return self.fail(f"the particle filter did not converge within {self.params['timeout']:g} s "
                             f"(position std {self.service.localizer.position_std:.2f} m)")
        if self.params["mode"] == "global":
            self.context.robot.drive(0.0, 0.5)
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.context.robot is not None:
            self.context.robot.stop()


# Phases of navigate_to.
DRIVE, BACK_UP, RELOCALIZE, WAIT_FOR_HELP = "drive", "back_up", "relocalize", "wait_for_help"


@register
class NavigateTo(MissionBehaviour):
    """Drive to a named location: plan, follow, avoid, with Nav2-like bounded recoveries."""

    NAME = "navigate_to"
    PARAMS = {"location": Param(str, kind="location", help="where to go"),
              "attempts": Param(int, default=3, help="recoveries of each kind before failing"),
              "timeout": Param(float, default=240.0, help="sim seconds"),
              "ask_for_help": Param(float, default=15.0, help="when stuck, ask aloud for the way to be cleared and "
                                                              "wait this long (s) before the last try; 0: never")}

    def goal_pose(self) -> tuple[float, float, float]:
        return self.context.house.location(self.params["location"]).pose

    def goal_label(self) -> str:
        return self.params["location"]

    def setup(self, **kwargs) -> None:
        """Before the mission: build the localizer and the navigator (the map, its inflation, the compiled
        planner), so that the first tick of the drive does not stall for it (~0.3 s)."""
        if self.context.robot is not None and hasattr(self.context.robot, "scan"):
            navigator_service(self.context)

    def initialise(self) -> None:
        ctx = self.context
        self.service = localization_service(ctx)
        # Nobody localized: track around the house's start pose, and wait for the filter to settle first.
        self._settle_until = ctx.now
        if self.service.state == IDLE:
            self.service.localizer.start_tracking(nominal_start(ctx.house), START_STD)
            self._settle_until = ctx.now + 10.0
        self.navigator = navigator_service(ctx)
        self.goal = self.goal_pose()
        self.navigator.set_goal(self.goal)
        self._deadline = ctx.now + self.params["timeout"]
        self._phase = DRIVE
        self._last_tick = ctx.now
        self._collision_check = ctx.now
        self.collisions = self.relocalizations = self.retries = 0
        self._asked_for_help = False
        self._back_start: np.ndarray | None = None
        self._phase_deadline = math.inf
        self.event("navigate", goal=self.goal_label())

    # --- the tick -------------------------------------------------------------------------------------
    def update(self) -> Status:
        ctx, robot = self.context, self.context.robot
        now = ctx.now
        dt = max(now - self._last_tick, 1e-3)
        self._last_tick = now
        self.service.tick()
        if now > self._deadline:
            robot.stop()
            return self.fail(f"did not reach {self.goal_label()} within {self.params['timeout']:g} s "
                             f"({self.navigator.status}: {self.navigator.reason or 'still on the way'})")
        hits = [c for c in robot.collisions_since(self._collision_check)
                if c.other == "wall" or c.other.startswith("furniture:") or c.other == "person"]
        self._collision_check = now + 1e-6
        if hits and self._phase == DRIVE:
            return self._start_back_up(hits[0])
        if self.service.lost and self._phase != RELOCALIZE:
            self.relocalizations += 1
            if self.relocalizations > self.params["attempts"]:
                robot.stop()
                return self.fail(f"lost its position {self.relocalizations} times")
            self.event("recovery", action="relocalize", reason="the laser no longer matches the map where the "
                                                            "robot thought it was (kidnapped?)")
            self._phase, self._phase_deadline = RELOCALIZE, now + 60.0
        if now < self._settle_until and not self.service.converged:
            robot.stop()
            return Status.RUNNING
        if self._phase == BACK_UP:
            return self._back_up_step(now)
        if self._phase == RELOCALIZE:
            return self._relocalize_step(now)
        if self._phase == WAIT_FOR_HELP:
            return self._wait_for_help_step(now)
        step = self.navigator.step(self.service.estimate, robot.scan, dt, now)
        self._forward_events()
        if step.status == ARRIVED:
            robot.stop()
            self.event("arrived", goal=self.goal_label(), detail=step.reason)
            return Status.SUCCESS
        if step.status == FAILED:
            robot.stop()
            self.retries += 1
            if self.retries > self.params["attempts"]:
                if self.params["ask_for_help"] > 0 and not self._asked_for_help:
                    return self._ask_for_help(step.reason, now)
                return self.fail(f"cannot reach {self.goal_label()}: {step.reason}")
            self.event("recovery", action="clear_and_retry", reason=step.reason)
            self.navigator.clear_marks()  # Nav2's "clear costmap" recovery
            self.navigator.set_goal(self.goal)
            return Status.RUNNING
        robot.drive(step.v, step.w)
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.context.robot is not None:
            self.context.robot.stop()

    # --- recoveries -----------------------------------------------------------------------------------
    def _start_back_up(self, collision) -> Status:
        self.collisions += 1
        self.context.robot.stop()
        if self.collisions > self.params["attempts"]:
            return self.fail(f"collided {self.collisions} times (last with {collision.other})")
        self.event("recovery", action="back_up", reason=f"touched {collision.other}")
        estimate = self.service.estimate
        if estimate is not None:
            self.navigator.mark_ahead(estimate, now=self.context.now)
        self._phase = BACK_UP
        self._back_start = np.asarray(self.context.robot.odometry.pose, dtype=float).copy()
        self._phase_deadline = self.context.now + 4.0
        return Status.RUNNING

    def _ask_for_help(self, reason: str, now: float) -> Status:
        """Stuck after every recovery: say so, ask for the way to be cleared, wait, then try once more."""
        self._asked_for_help = True
        wait = self.params["ask_for_help"]
        text = (f"I cannot get to the {self.goal_label()}: the way seems blocked. Could someone please clear the "
                f"way? I will try again in {wait:g} seconds.")
        self.event("asked_for_help", goal=self.goal_label(), reason=reason)
        start_speaking(self, text)
        self._phase, self._phase_deadline = WAIT_FOR_HELP, now + wait
        self._deadline = max(self._deadline, self._phase_deadline + 60.0)  # the wait does not eat the last try
        return Status.RUNNING

    def _wait_for_help_step(self, now: float) -> Status:
        self.context.robot.stop()
        if now < self._phase_deadline:
            return Status.RUNNING
        self._phase = DRIVE
        self.retries = self.params["attempts"]  # one more try, then fail
        self.navigator.clear_marks()  # what blocked the way may be gone: look again
        self.navigator.set_goal(self.goal)
        return Status.RUNNING

    def _back_up_step(self, now: float) -> Status:
        pose = self.context.robot.odometry.pose
        travelled = math.hypot(pose[0] - self._back_start[0], pose[1] - self._back_start[1])
        if travelled >= 0.3 or now > self._phase_deadline:
            self.context.robot.stop()
            self._phase = DRIVE
            self.navigator.request_replan("backed up after a collision")
            return Status.RUNNING
        self.context.robot.drive(-0.2, 0.0)
        return Status.RUNNING

    def _relocalize_step(self, now: float) -> Status:
        if self.service.converged:
            self.context.robot.stop()
            self._phase = DRIVE
            # Marks made while the estimate was wrong are wrong too.
            self.navigator.clear_marks()
            est = self.service.estimate
            self.event("relocalized", x=round(float(est[0]), 3), y=round(float(est[1]), 3))
            self.navigator.set_goal(self.goal)
            return Status.RUNNING
        if now > self._phase_deadline:
            self.context.robot.stop()
            return self.fail("could not re-localize within 60 s after losing its position")
        self.context.robot.drive(0.0, 0.5)  # turn in place: the laser sees the whole room
        return Status.RUNNING

    def _forward_events(self) -> None:
        recorder = self.context.services.get("recorder")
        for kind, detail in self.navigator.drain_events():
            if kind in ("plan", "replan", "avoid", "approach", "back_out", "failed"):
                self.event(f"nav_{kind}", detail=detail)
            if kind in ("plan", "replan") and recorder is not None and len(self.navigator.path) >= 2:
                recorder.log_path("planned", self.navigator.planned_path, [150, 150, 230])
                recorder.log_path("smoothed", self.navigator.path, [40, 120, 230])


@register
class GoHome(NavigateTo):
    """Drive back home: the house file's ``robot.start`` (wherever a scenario made this run start)."""

    NAME = "go_home"
    PARAMS = {"attempts": Param(int, default=3), "timeout": Param(float, default=240.0)}

    def goal_pose(self) -> tuple[float, float, float]:
        return tuple(self.context.house.home_pose)

    def goal_label(self) -> str:
        return "home"

