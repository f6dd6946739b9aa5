"""The navigation loop: plan, smooth, follow, avoid and re-plan, as a state machine over the skills.

One :class:`Navigator` drives the base to one goal pose at a time, from the localizer's *estimate* (never
the ground truth) and the laser scan. Each call of :meth:`Navigator.step` returns ``(v, w)`` and a status:

* **BACK_OUT** - a robot that starts too close to furniture to turn (at a location facing it) first
  backs straight out along the way it came in (checked on the map with the base's half width).
* **PLAN** - A* on the inflated cost map of the static map *plus* the obstacle layer (below), from the
  estimate to the goal; the cell path is smoothed by gradient descent (checked against the inflated map),
  resampled into waypoints, and given to the course's position controller. If no path exists, the robot
  tries the potential field towards the goal instead (a few times, then it fails with the planner's reason).
* **FOLLOW** - the position controller (control law + velocity profile) along the waypoints; a path
  that starts far off the robot's heading begins with a turn in place, and the last stretch runs straight
  along the goal heading (the hanging arms reach 0.31 m sideways: turning in place next to furniture
  would sweep them into it). Every new scan updates the obstacle layer; if the path ahead now passes
  within ``blocked_inflation_m`` of a marked cell, re-plan (at most once per ``min_replan_period_s``).
* **AVOID** - an obstacle the map does not know is right in front (closer than ``avoid_distance_m``):
  potential fields on the laser (goal attraction + mean beam repulsion) towards a point further down the
  path. When the way is clear again, re-plan from where the robot is; when the field is stuck in a local
  minimum (no progress), the blocking returns are already marked, so re-planning routes around them.
* **TURN** - the controller's final turn to the goal heading; then the estimate is checked against the
  goal and, if the robot stopped too far off, it approaches again (bounded).
* **ARRIVED** / **FAILED** (with ``reason``).

**Obstacle layer.** Laser returns are projected into the map with the estimate. A return that falls on a
cell the static map calls free *and* farther than ``map_margin_m`` from any mapped obstacle cannot be the
map's (the margin absorbs localization error), so its cell is marked. A mark is cleared when a later
beam passes clearly through the cell (the obstacle moved away) or when it was not seen for
``clear_after_s``. Marked cells enter planning like walls: inflated and with the cost-map term.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from servicebot.skills.astar import AStarPlanner
from servicebot.skills.costmap import cost_map, free_mask, inflate, obstacle_mask
from servicebot.skills.gridmap import OCCUPIED, GridMap
from servicebot.skills.path_smoothing import resample_path, smooth_path_safe
from servicebot.skills.pose import Pose2D, wrap_angle
from servicebot.skills.position_control import ControllerConfig, PositionController, control_law
from servicebot.skills.potential_fields import PotentialFieldConfig, PotentialFieldNavigator, obstacle_points

PLAN, FOLLOW, AVOID, BACK_OUT, ARRIVED, FAILED, IDLE = ("plan", "follow", "avoid", "back_out", "arrived", "failed",
                                                         "idle")


NEIGHBOURHOOD = np.array([(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)])


def default_controller() -> ControllerConfig:
    return ControllerConfig(v_max=0.5, w_max=0.8, alpha=0.6, beta=0.3, acceleration=0.5, v_min=0.04,
                            waypoint_radius=0.3, decel_radius=0.7, epsilon=0.03,
                            heading_tolerance=math.radians(1.5))


@dataclass
class NavigatorConfig:
    # The base is 0.42 m square but the hanging arms reach 0.31 m to the sides: plan with the arms' reach.
    # That blocks the locations facing furniture (0.35 m from it), so the last stretch to a goal and the
    # first one away from it are straight lines checked with the base's own half width instead.
    inflation_m: float = 0.37  # fingers at (0.19, 0.31) m: 0.36 m from the centre when turning in place
    approach_inflation_m: float = 0.22
    cost_radius_m: float = 0.5
    waypoint_spacing_m: float = 0.25
    controller: ControllerConfig = field(default_factory=default_controller)
    fields: PotentialFieldConfig = field(default_factory=lambda: PotentialFieldConfig(
        zeta=1.5, eta=5.0, d0=0.8, eps=0.5, stuck_steps=40, stuck_distance=0.1))
    sensor_offset: float = 0.17  # laser ahead of the base centre
    # Obstacle layer.
    map_margin_m: float = 0.15  # returns this close to a mapped obstacle belong to the map
    mark_range_m: float = 4.0  # farther returns carry too much heading error to mark
    clear_margin_m: float = 0.25  # a beam must pass this far beyond a mark to clear it
    clear_after_s: float = 40.0
    blocked_lookahead_m: float = 3.0
    # A path is blocked when it passes closer than this to a marked cell: less than the planning
    # inflation, so that a fresh plan has a margin and the jitter of a mark does not re-plan every scan.
    blocked_inflation_m: float = 0.3
    min_replan_period_s: float = 1.0
    # Avoidance and recovery.
    avoid_distance_m: float = 0.35  # unmapped return this close (from the base centre), ahead: avoid
    avoid_speed: float = 0.2
    avoid_clear_s: float = 1.0  # seconds without a close return before re-planning
    field_lookahead_m: float = 1.0
    max_replans: int = 12  # recoveries per goal (re-plans because the layer grew are not counted)
    max_field_attempts: int = 4
    approach_m: float = 0.6  # the last stretch is straight along the goal heading
    back_out_m: float = 0.45  # leaving a spot blocked on the planning map: straight back first
    back_out_speed: float = 0.15
    rotate_first_rad: float = math.radians(35)  # a new path this far off the heading: turn in place first
    rotate_until_rad: float = math.radians(10)
    arrive_tolerance_m: float = 0.06  # estimate farther than this from the goal after the turn: approach again
    max_approaches: int = 3


@dataclass
class NavStep:
    v: float
    w: float
    status: str
    reason: str = ""


def relative_cells(radius_m: float, resolution: float) -> np.ndarray:
    n = int(math.ceil(radius_m / resolution))
    k1, k2 = np.mgrid[-n:n + 1, -n:n + 1]
    keep = np.hypot(k1, k2) * resolution <= radius_m
    return np.column_stack([k1[keep], k2[keep]])


class Navigator:
    """Drives to one goal pose at a time; ``step(estimate, scan, dt, now) -> NavStep``.

    ``grid`` is the static map the robot knows (not inflated). ``scan`` is any object with ``ranges``,
    ``angles`` and ``stamp`` (a :class:`servicebot.messages.LaserScan`), or None when there is none yet.
    """

    def __init__(self, grid: GridMap, config: NavigatorConfig | None = None):
        self.grid = grid
        self.config = cfg = config or NavigatorConfig()
        static = obstacle_mask(grid, unknown_is_obstacle=True)
        clearance = ndimage.distance_transform_edt(~static) * grid.resolution
        #: Cells where a laser return means an obstacle the map does not know.
        self.markable = free_mask(grid) & (clearance > cfg.map_margin_m)
        self.marked = np.zeros(grid.shape, dtype=bool)
        self.last_seen = np.full(grid.shape, -np.inf)
        self.goal: Pose2D | None = None
        self.status, self.reason = IDLE, ""
        self.path = np.zeros((0, 2))
        self.planned_path = np.zeros((0, 2))
        self.controller: PositionController | None = None
        self.field: PotentialFieldNavigator | None = None
        self.replans = 0  # every re-plan for the current goal
        self.recoveries = 0  # re-plans after avoiding, a local minimum or a failed plan (bounded)
        self.plans = 0
        self.field_attempts = 0
        self.approaches = 0
        self._blocked_inflated: np.ndarray | None = None  # blocked cells of the last planning map
        self._last_scan_stamp: float | None = None
        self._clear_since: float | None = None
        self._plan_map_dirty = True
        self._planner: AStarPlanner | None = None
        self._inflated: GridMap | None = None
        self._approach_free: np.ndarray | None = None
        self._back_out_from: np.ndarray | None = None
        self._backed_out = False
        self._rotating = False
        self._last_plan_time = -math.inf
        self._near_marks: np.ndarray | None = None
        self.events: list[tuple[str, str]] = []  # (kind, detail) since the caller last drained them

    # --- goals --------------------------------------------------------------------------------------
    def set_goal(self, goal) -> None:
        self.goal = Pose2D.of(goal)
        self.status, self.reason = PLAN, ""
        self.replans = self.recoveries = self.field_attempts = self.approaches = 0
        self.controller = self.field = None
        self._backed_out = False
        self.path = np.zeros((0, 2))

    def request_replan(self, why: str) -> None:
        """Make the next step plan again (after a recovery, a re-localization, ...)."""
        if self.status not in (ARRIVED, FAILED, IDLE):
            self._note("replan", why)
            self.status = PLAN

    def drain_events(self) -> list[tuple[str, str]]:
        events, self.events = self.events, []
        return events

    # --- obstacle layer -----------------------------------------------------------------------------
    def observe(self, estimate, scan, now: float) -> bool:
        """Update the obstacle layer from one scan; returns whether a new cell got marked."""
        cfg = self.config
        pose = Pose2D.of(estimate)
        ranges, angles = np.asarray(scan.ranges, dtype=float), np.asarray(scan.angles, dtype=float)
        points, _ = obstacle_points(pose, ranges, angles, cfg.sensor_offset, max_range=cfg.mark_range_m)
        cells = self.grid.world_to_cell(points)
        inside = self.grid.in_bounds(cells)
        cells = cells[inside]
        hit = self.markable[cells[:, 0], cells[:, 1]]
        cells = cells[hit]
        if len(cells):  # with the 8 neighbours: a surface seen at a glancing angle is continuous at once
            cells = (cells[:, None, :] + NEIGHBOURHOOD[None]).reshape(-1, 2)
            cells = cells[self.grid.in_bounds(cells)]
            cells = cells[self.markable[cells[:, 0], cells[:, 1]]]
        new = bool((~self.marked[cells[:, 0], cells[:, 1]]).any()) if len(cells) else False
        self.marked[cells[:, 0], cells[:, 1]] = True
        self.last_seen[cells[:, 0], cells[:, 1]] = now
        cleared = self._clear(pose, ranges, angles, now)
        if new or cleared:
            self._plan_map_dirty = True
        return new

    def mark_ahead(self, estimate, distance: float = 0.35, width: float = 0.3, now: float = 0.0) -> None:
        """Mark the cells in front of the robot (a bumper hit the laser did not explain)."""
        pose = Pose2D.of(estimate)
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        along = np.arange(distance - 0.05, distance + 0.1, self.grid.resolution / 2)
        across = np.arange(-width / 2, width / 2 + 1e-9, self.grid.resolution / 2)
        a, b = np.meshgrid(along, across)
        xy = np.column_stack([pose.x + a.ravel() * c - b.ravel() * s, pose.y + a.ravel() * s + b.ravel() * c])
        cells = self.grid.world_to_cell(xy)
        cells = cells[self.grid.in_bounds(cells)]
        ok = self.markable[cells[:, 0], cells[:, 1]]  # a mapped obstacle is on the map already
        self.marked[cells[ok, 0], cells[ok, 1]] = True
        self.last_seen[cells[ok, 0], cells[ok, 1]] = now
        self._plan_map_dirty = True

    def clear_marks(self) -> None:
        """Forget every mark (Nav2's 'clear costmap' recovery, or after a re-localization)."""
        self.marked[:] = False
        self._plan_map_dirty = True

    def _clear(self, pose: Pose2D, ranges: np.ndarray, angles: np.ndarray, now: float) -> bool:
        cfg = self.config
        marked = np.argwhere(self.marked)
        if len(marked) == 0:
            return False
        stale = now - self.last_seen[marked[:, 0], marked[:, 1]] > cfg.clear_after_s
        xy = self.grid.cell_to_world(marked)
        sx, sy = pose.x + cfg.sensor_offset * math.cos(pose.theta), pose.y + cfg.sensor_offset * math.sin(pose.theta)
        distance = np.hypot(xy[:, 0] - sx, xy[:, 1] - sy)
        bearing = wrap_angle(np.arctan2(xy[:, 1] - sy, xy[:, 0] - sx) - pose.theta)
        in_view = (bearing >= angles[0]) & (bearing <= angles[-1]) & (distance < cfg.mark_range_m)
        index = np.clip(np.searchsorted(angles, bearing), 1, len(angles) - 1)
        # The neighbouring beams on both sides must all pass beyond the cell.
        lo, hi = np.clip(index - 2, 0, len(angles) - 1), np.clip(index + 1, 0, len(angles) - 1)
        beyond = np.minimum.reduce([ranges[np.clip(index + k, 0, len(angles) - 1)] for k in (-2, -1, 0, 1)])
        seen_through = in_view & (beyond > distance + cfg.clear_margin_m) & (lo < hi)
        clear = stale | seen_through
        if clear.any():
            self.marked[marked[clear, 0], marked[clear, 1]] = False
            return True
        return False

    # --- planning -----------------------------------------------------------------------------------
    def combined_map(self) -> GridMap:
        """The static map with the marked obstacles occupied."""
        combined = GridMap(self.grid.data.copy(), self.grid.resolution, self.grid.origin)
        combined.data[self.marked] = OCCUPIED
        return combined

    def planning_map(self) -> tuple[GridMap, np.ndarray]:
        """(inflated grid, cost map) of the static map plus the marked obstacles."""
        combined = self.combined_map()
        return inflate(combined, self.config.inflation_m), cost_map(combined, self.config.cost_radius_m)

    def _planner_now(self) -> AStarPlanner:
        if self._plan_map_dirty or self._planner is None:
            combined = self.combined_map()
            self._approach_free = free_mask(inflate(combined, self.config.approach_inflation_m))
            marks_only = GridMap(np.where(self.marked, OCCUPIED, 0).astype(np.int8), self.grid.resolution,
                                 self.grid.origin)
            self._near_marks = ~free_mask(inflate(marks_only, self.config.blocked_inflation_m))
            self._inflated, costs = self.planning_map()
            self._planner = AStarPlanner(self._inflated, costs, connectivity=8)
            self._blocked_inflated = ~free_mask(self._inflated)
            self._plan_map_dirty = False
        return self._planner

    def _plan(self, pose: Pose2D, now: float = 0.0) -> tuple[bool, str]:
        cfg = self.config
        self._last_plan_time = now
        planner = self._planner_now()
        start = self._nearest_free(np.array([pose.x, pose.y]))
        if start is None:
            return False, f"the robot at ({pose.x:.2f}, {pose.y:.2f}) is boxed in by obstacles"
        goal = np.array([self.goal.x, self.goal.y])
        staging = self._staging_point(pose, goal)
        target = goal if staging is None else staging
        result = planner.plan((float(start[0]), float(start[1])), (round(float(target[0]), 3),
                                                                    round(float(target[1]), 3)))
        self.plans += 1
        if not result.success:
            return False, result.reason
        path = result.path.copy()
        path[-1] = target  # the exact point, not its cell centre (it lies in that free cell)
        path = np.vstack([[pose.x, pose.y], path]) if np.hypot(*(path[0] - [pose.x, pose.y])) > 1e-3 else path
        self.planned_path = path  # the planner's cells, kept for display next to the smoothed path
        smoothed, _ = smooth_path_safe(path, self._inflated)
        if staging is not None:  # the last stretch straight along the goal heading
            smoothed = np.vstack([smoothed, goal])
        self.path = smoothed
        waypoints = resample_path(smoothed, cfg.waypoint_spacing_m)
        previous = self.controller
        self.controller = PositionController(waypoints, self.goal.theta, cfg.controller)
        if previous is not None:  # a re-plan while driving keeps the speed it had reached
            self.controller.ramp = previous.ramp
        # Turning in place is safe on the planning map (it keeps the arms' reach); driving off while
        # turning sweeps forward, so a path that starts far off the heading starts with a turn in place.
        self._rotating = abs(self._heading_error(pose, waypoints)) > cfg.rotate_first_rad
        self._note("plan", f"{result.length_m:.2f} m, {len(waypoints)} waypoints")
        return True, ""

    def _staging_point(self, pose: Pose2D, goal: np.ndarray) -> np.ndarray | None:
        """A point ``approach_m`` behind the goal along its heading, if the straight way from it is free.

        The arms reach 0.3 m to the sides: turning in place next to furniture would sweep them into it,
        so the robot arrives already facing the goal heading and only corrects a little at the end.
        """
        heading = np.array([math.cos(self.goal.theta), math.sin(self.goal.theta)])
        if math.hypot(goal[0] - pose.x, goal[1] - pose.y) < self.config.approach_m:
            return None
        free = ~self._blocked_inflated
        for back in (1.0, 1.3, 0.75, 1.6):
            back *= self.config.approach_m
            line = goal - heading * np.linspace(back, 0.0, max(int(back / (self.grid.resolution / 2)), 2))[:, None]
            cells = self.grid.world_to_cell(line)
            if not self.grid.in_bounds(cells).all():
                continue
            if free[cells[0, 0], cells[0, 1]] and self._approach_free[cells[:, 0], cells[:, 1]].all():
                return line[0]
        return None

    def _back_out_line_free(self, pose: Pose2D) -> bool:
        heading = np.array([math.cos(pose.theta), math.sin(pose.theta)])
        back = self.config.back_out_m
        line = np.array([pose.x, pose.y]) - heading * np.linspace(0.05, back, 12)[:, None]
        cells = self.grid.world_to_cell(line)
        return bool(self.grid.in_bounds(cells).all() and self._approach_free[cells[:, 0], cells[:, 1]].all())

    @staticmethod
    def _heading_error(pose: Pose2D, waypoints: np.ndarray, ahead: float = 0.4) -> float:
        d = np.hypot(waypoints[:, 0] - pose.x, waypoints[:, 1] - pose.y)
        far = np.flatnonzero(d >= ahead)
        target = waypoints[far[0]] if len(far) else waypoints[-1]
        return wrap_angle(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.theta)

    def _nearest_free(self, xy: np.ndarray) -> np.ndarray | None:
        """The robot's cell, or the nearest free one within 0.6 m if it stands in an inflated zone."""
        free = ~self._blocked_inflated
        rc = self.grid.world_to_cell(xy)
        if self.grid.in_bounds(rc) and free[rc[0], rc[1]]:
            return xy
        offsets = relative_cells(0.6, self.grid.resolution)
        cand = rc + offsets
        ok = self.grid.in_bounds(cand)
        cand = cand[ok]
        cand = cand[free[cand[:, 0], cand[:, 1]]]
        if len(cand) == 0:
            return None
        best = cand[np.argmin(np.hypot(*(cand - rc).T))]
        return self.grid.cell_to_world(best)

    def path_blocked(self, pose: Pose2D) -> bool:
        """Whether the path ahead (``blocked_lookahead_m``) crosses an inflated obstacle of the current map."""
        if self.controller is None or len(self.path) < 2:
            return False
        self._planner_now()
        waypoints = self.controller.waypoints[max(self.controller.index - 1, 0):]
        ahead = np.vstack([[pose.x, pose.y], waypoints])
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ahead, axis=0), axis=1))])
        s = np.arange(0.3, min(arc[-1], self.config.blocked_lookahead_m), self.grid.resolution / 2)
        if len(s) == 0:
            return False
        pts = np.column_stack([np.interp(s, arc, ahead[:, 0]), np.interp(s, arc, ahead[:, 1])])
        cells = self.grid.world_to_cell(pts)
        cells = cells[self.grid.in_bounds(cells)]
        # Only marked obstacles can newly block a path planned on the static map.
        return bool(self._near_marks[cells[:, 0], cells[:, 1]].any())

    # --- the loop -----------------------------------------------------------------------------------
    def step(self, estimate, scan, dt: float, now: float) -> NavStep:
        cfg = self.config
        if self.goal is None or self.status in (IDLE, ARRIVED, FAILED):
            return NavStep(0.0, 0.0, self.status, self.reason)
        pose = Pose2D.of(estimate)
        close_ahead = False
        if scan is not None and scan.stamp != self._last_scan_stamp:
            self._last_scan_stamp = scan.stamp
            new_marks = self.observe(pose, scan, now)
            close_ahead = self._unmapped_close_ahead(pose, scan)
            if self.status == FOLLOW and close_ahead:
                self._enter_avoid(pose, now, "an obstacle the map does not know is right ahead")
            elif (self.status == FOLLOW and new_marks and now - self._last_plan_time >= cfg.min_replan_period_s
                  and self.path_blocked(pose)):
                # Routine: the layer grew as more of an obstacle came into view (not a recovery).
                self._replan_or_fail("the path is blocked by an obstacle the map does not know", counted=False)
        if self.status == PLAN and not self._backed_out:
            self._backed_out = True
            self._planner_now()
            rc = self.grid.world_to_cell(np.array([pose.x, pose.y]))
            inside = bool(self.grid.in_bounds(rc))
            if inside and self._blocked_inflated[rc[0], rc[1]] and self._back_out_line_free(pose):
                self._note("back_out", "too close to an obstacle to turn: backing out first")
                self.status, self._back_out_from = BACK_OUT, np.array([pose.x, pose.y])
        if self.status == BACK_OUT:
            if math.hypot(pose.x - self._back_out_from[0], pose.y - self._back_out_from[1]) >= cfg.back_out_m:
                self.status = PLAN
            else:
                return NavStep(-cfg.back_out_speed, 0.0, BACK_OUT, "")
        if self.status == PLAN:
            ok, why = self._plan(pose, now)
            if ok:
                self.status = FOLLOW
            elif why.startswith("no path") and self.field_attempts < cfg.max_field_attempts:
                self.field_attempts += 1
                self._enter_avoid(pose, now, f"no plan ({why}); trying the potential field")
            else:
                return self._fail(f"no path to the goal: {why}")
        if self.status == AVOID:
            return self._avoid_step(pose, scan, now, close_ahead)
        if self.status == FOLLOW and self._rotating:
            error = self._heading_error(pose, self.controller.waypoints)
            if abs(error) > cfg.rotate_until_rad:
                c = cfg.controller
                return NavStep(0.0, c.w_max * (2.0 / (1.0 + math.exp(-error / c.beta)) - 1.0), FOLLOW, "turning")
            self._rotating = False
        if self.status == FOLLOW:
            v, w = self.controller.step(pose, dt)
            if self.controller.done:
                error = math.hypot(self.goal.x - pose.x, self.goal.y - pose.y)
                if error > cfg.arrive_tolerance_m and self.approaches < cfg.max_approaches:
                    self.approaches += 1
                    self._note("approach", f"stopped {error:.3f} m from the goal; approaching again")
                    self.controller = PositionController(np.array([[self.goal.x, self.goal.y]]), self.goal.theta,
                                                         cfg.controller)
                    return NavStep(0.0, 0.0, FOLLOW, "approaching again")
                self.status, self.reason = ARRIVED, f"{error:.3f} m from the goal (estimate)"
                return NavStep(0.0, 0.0, ARRIVED, self.reason)
            return NavStep(v, w, self.controller.state if self.controller.state == "turn" else FOLLOW)
        return NavStep(0.0, 0.0, self.status, self.reason)

    def _unmapped_close_ahead(self, pose: Pose2D, scan) -> bool:
        cfg = self.config
        points, distance = obstacle_points(pose, scan.ranges, scan.angles, cfg.sensor_offset, max_range=1.5)
        if len(points) == 0:
            return False
        cells = self.grid.world_to_cell(points)
        inside = self.grid.in_bounds(cells)
        unmapped = np.zeros(len(points), dtype=bool)
        unmapped[inside] = self.markable[cells[inside, 0], cells[inside, 1]]
        bearing = wrap_angle(np.arctan2(points[:, 1] - pose.y, points[:, 0] - pose.x) - pose.theta)
        return bool((unmapped & (distance < cfg.avoid_distance_m) & (np.abs(bearing) < math.radians(70))).sum() >= 3)

    def _enter_avoid(self, pose: Pose2D, now: float, why: str) -> None:
        self._note("avoid", why)
        self.status = AVOID
        self._clear_since = None
        target = self._field_goal(pose)
        self.field = PotentialFieldNavigator(target, self.config.fields)

    def _field_goal(self, pose: Pose2D) -> np.ndarray:
        """A point ``field_lookahead_m`` down the current path (or the goal)."""
        if self.controller is not None and len(self.path) >= 2:
            wp = self.controller.waypoints
            d = np.hypot(wp[:, 0] - pose.x, wp[:, 1] - pose.y)
            nearest = int(np.argmin(d))
            ahead = np.flatnonzero((np.arange(len(wp)) >= nearest) & (d >= self.config.field_lookahead_m))
            return wp[ahead[0]] if len(ahead) else wp[-1]
        return np.array([self.goal.x, self.goal.y])

    def _avoid_step(self, pose: Pose2D, scan, now: float, close_ahead: bool) -> NavStep:
        cfg = self.config
        if scan is None:
            return NavStep(0.0, 0.0, AVOID, "waiting for a scan")
        if not close_ahead:
            self._clear_since = now if self._clear_since is None else self._clear_since
            if now - self._clear_since >= cfg.avoid_clear_s:
                self._note("replan", "the way is clear again")
                self._replan_or_fail("re-planning after avoiding")
                return NavStep(0.0, 0.0, self.status, self.reason)
        else:
            self._clear_since = None
        step = self.field.step(pose, scan.ranges, scan.angles)
        if step.arrived:
            self._replan_or_fail("reached the avoidance target")
            return NavStep(0.0, 0.0, self.status, self.reason)
        if step.stuck:
            # Local minimum: what blocks us is already in the obstacle layer; plan around it.
            self._replan_or_fail("stuck in a local minimum of the potential field")
            return NavStep(0.0, 0.0, self.status, self.reason)
        v, w = control_law(pose, step.target, cfg.avoid_speed, cfg.controller.w_max, cfg.controller.alpha,
                           cfg.controller.beta)
        return NavStep(v, w, AVOID, "")

    def _replan_or_fail(self, why: str, counted: bool = True) -> None:
        self.replans += 1
        self.recoveries += int(counted)
        if self.recoveries > self.config.max_replans:
            self._fail(f"gave up after {self.config.max_replans} re-plans ({why})")
            return
        self._note("replan", why)
        self.status = PLAN

    def _fail(self, reason: str) -> NavStep:
        self.status, self.reason = FAILED, reason
        self._note("failed", reason)
        return NavStep(0.0, 0.0, FAILED, reason)

    def _note(self, kind: str, detail: str) -> None:
        self.events.append((kind, detail))


__all__ = ["Navigator", "NavigatorConfig", "NavStep", "PLAN", "FOLLOW", "AVOID", "BACK_OUT", "ARRIVED", "FAILED",
           "IDLE"]
