"""The localizer: particle-filter tracking fed by wheel odometry and laser scans, with kidnap recovery.

The particle filter (:mod:`servicebot.skills.particle_filter`) is updated at the course's trigger: after
0.2 m or 0.2 rad of motion (and, standing still, every ``still_period_s`` so that a kidnapping is noticed
even then). Between updates, and for the time since the last scan, the estimate is the filter's pose
composed with the odometry increment - a dead-reckoning bridge, so the controller sees a fresh pose at
every tick.

Latency matters: a scan is taken at its ``stamp``, which may be up to one laser period (0.1 s) older than
the newest odometry; at 0.5 m/s that is 5 cm. The localizer keeps a short odometry history, moves the
particles by the odometry *up to the scan's stamp* (interpolated), weighs them with the scan, and then
adds the odometry from the stamp to now.

States: ``idle`` (no initial guess), ``tracking``, ``global`` (particles spread over the whole map, after
a uniform start or a detected kidnapping; the estimate is not trusted until the particle cloud has
collapsed: position std below ``converged_std_m`` and heading std below ``converged_std_rad`` with a
scan the best particle explains (mean beam error below ``global_converged_delta_m``) on
``global_converged_updates`` consecutive updates; a tracking start needs ``converged_updates``).
The filter's own kidnap test (the best particle's beam error stays high) switches tracking to global.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from servicebot.skills.gridmap import GridMap
from servicebot.skills.particle_filter import ParticleFilter, ParticleFilterConfig
from servicebot.skills.pose import PoseEstimate, wrap_angle

IDLE, TRACKING, GLOBAL = "idle", "tracking", "global"


def compose(pose: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Pose (x, y, theta) moved by ``delta`` given in its own frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([pose[0] + c * delta[0] - s * delta[1], pose[1] + s * delta[0] + c * delta[1],
                     wrap_angle(pose[2] + delta[2])])


def relative(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Increment from pose p to pose q, in p's frame (what odometry reports)."""
    c, s = math.cos(p[2]), math.sin(p[2])
    d = np.asarray(q[:2], dtype=float) - np.asarray(p[:2], dtype=float)
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], wrap_angle(q[2] - p[2])])


@dataclass
class LocalizerConfig:
    filter: ParticleFilterConfig = field(default_factory=ParticleFilterConfig)
    update_distance_m: float = 0.2  # the course's trigger
    update_angle_rad: float = 0.2
    still_period_s: float = 1.0  # also update this often when the robot stands still
    global_update_distance_m: float = 0.05  # global localization updates more often
    global_update_angle_rad: float = 0.1
    global_still_period_s: float = 0.3
    converged_std_m: float = 0.08
    converged_std_rad: float = 0.06
    converged_delta_m: float = 0.12  # best particle's mean beam error when converged
    converged_updates: int = 3
    # After a uniform start one wrong mode can look collapsed for a few updates: a global fix must hold
    # longer (the robot turns meanwhile, so the laser sees the rest of the room) and explain the scan better.
    global_converged_updates: int = 10
    global_converged_delta_m: float = 0.06
    history_s: float = 1.0


class Localizer:
    """``feed(stamp, odometry_pose, scan)`` every tick; read ``estimate`` (x, y, yaw) and ``state``."""

    def __init__(self, grid: GridMap, scan_angles: np.ndarray, config: LocalizerConfig | None = None,
                 rng: np.random.Generator | int | None = None):
        self.config = config or LocalizerConfig()
        self.filter = ParticleFilter(grid, scan_angles, self.config.filter, rng)
        self.state = IDLE
        self.filter_estimate: PoseEstimate | None = None
        self._filter_odom: np.ndarray | None = None  # odometry pose the filter's particles correspond to
        self._odom_history: deque[tuple[float, np.ndarray]] = deque()
        self._last_scan_stamp: float | None = None
        self._last_update_time = -math.inf
        self._good_updates = 0
        self.updates = 0
        self.kidnaps = 0
        self.estimate: np.ndarray | None = None  # (x, y, yaw) in the map frame, every tick

    # --- starting -----------------------------------------------------------------------------------
    def start_tracking(self, pose, std=(0.15, 0.15, 0.1)) -> None:
        """Particles around an initial guess (the start pose as the house file says it)."""
        self.filter.init_gaussian(np.asarray(pose, dtype=float), std)
        self.state = TRACKING
        self._restart()
        self.filter_estimate = self.filter.estimate()
        self.estimate = self.filter_estimate.mean.copy()

    def start_global(self) -> None:
        """Particles uniform over the free map: the robot does not know where it is."""
        self.filter.init_uniform()
        self.state = GLOBAL
        self._restart()
        self.filter_estimate = self.filter.estimate()
        self.estimate = self.filter_estimate.mean.copy()

    def _restart(self) -> None:
        self._good_updates = 0
        self._filter_odom = self._odom_history[-1][1] if self._odom_history else None
        self._last_update_time = -math.inf

    # --- status -------------------------------------------------------------------------------------
    @property
    def particles(self) -> np.ndarray | None:
        return None if self.state == IDLE else self.filter.particles

    @property
    def converged(self) -> bool:
        """Whether the estimate can be trusted (tracking with a collapsed cloud)."""
        return self.state == TRACKING and self._good_updates >= self.config.converged_updates

    @property
    def lost(self) -> bool:
        return self.state == GLOBAL

    @property
    def position_std(self) -> float:
        return math.inf if self.filter_estimate is None else self.filter_estimate.position_std

    # --- the tick -----------------------------------------------------------------------------------
    def feed(self, stamp: float, odometry_pose, scan=None) -> bool:
        """Take the newest odometry pose (odometry frame) and scan (``ranges``, ``stamp``).

        Returns whether the particle filter was updated on this call.
        """
        odom = np.asarray(odometry_pose, dtype=float)[:3].copy()
        self._odom_history.append((float(stamp), odom))
        while len(self._odom_history) > 2 and self._odom_history[0][0] < stamp - self.config.history_s:
            self._odom_history.popleft()
        if self.state == IDLE:
            return False
        if self._filter_odom is None:
            self._filter_odom = odom
        updated = False
        if scan is not None and scan.stamp != self._last_scan_stamp:
            self._last_scan_stamp = scan.stamp
            odom_at_scan = self._odometry_at(scan.stamp)
            moved = relative(self._filter_odom, odom_at_scan)
            if self._due(moved, scan.stamp):
                self._update(moved, odom_at_scan, np.asarray(scan.ranges, dtype=float), scan.stamp)
                updated = True
        # Dead-reckoning bridge from the filter's pose to now.
        self.estimate = compose(self.filter_estimate.mean, relative(self._filter_odom, odom))
        return updated

    def _due(self, moved: np.ndarray, stamp: float) -> bool:
        cfg = self.config
        if self.state == GLOBAL:
            dist, angle, period = cfg.global_update_distance_m, cfg.global_update_angle_rad, cfg.global_still_period_s
        else:
            dist, angle, period = cfg.update_distance_m, cfg.update_angle_rad, cfg.still_period_s
        return (math.hypot(moved[0], moved[1]) >= dist or abs(moved[2]) >= angle
                or stamp - self._last_update_time >= period)

    def _update(self, moved: np.ndarray, odom_at_scan: np.ndarray, ranges: np.ndarray, stamp: float) -> None:
        cfg = self.config
        self.filter.predict(moved)
        estimate = self.filter.update(ranges)
        self._filter_odom = odom_at_scan
        self._last_update_time = stamp
        self.updates += 1
        if self.filter.kidnapped:
            self.kidnaps += 1
            self.state = GLOBAL
            self._good_updates = 0
        delta_limit = cfg.global_converged_delta_m if self.state == GLOBAL else cfg.converged_delta_m
        good = (estimate.position_std < cfg.converged_std_m and estimate.heading_std < cfg.converged_std_rad
                and self.filter.best_delta < delta_limit)
        self._good_updates = self._good_updates + 1 if good else 0
        if self.state == GLOBAL and self._good_updates >= cfg.global_converged_updates:
            self.state = TRACKING
            self._good_updates = cfg.converged_updates  # converged as a tracking filter too
        # The estimate of the resampled set (the weighted one is for this scan; both agree when converged).
        self.filter_estimate = estimate

    def _odometry_at(self, stamp: float) -> np.ndarray:
        """Odometry pose at ``stamp``, interpolated in the history (clamped to its ends)."""
        history = self._odom_history
        if stamp <= history[0][0]:
            return history[0][1]
        for (t0, p0), (t1, p1) in zip(list(history)[:-1], list(history)[1:]):
            if t0 <= stamp <= t1:
                f = 0.0 if t1 == t0 else (stamp - t0) / (t1 - t0)
                d = relative(p0, p1)
                return compose(p0, d * f)
        return history[-1][1]


__all__ = ["Localizer", "LocalizerConfig", "IDLE", "TRACKING", "GLOBAL", "compose", "relative"]
