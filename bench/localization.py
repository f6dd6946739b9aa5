"""Particle-filter localization on the house: update time, tracking error, global convergence.

World: the house's static obstacles rasterized at 0.02 m are the ground truth the laser sees (480 beams
over +-120 deg, 0.17 m ahead of the base, Gaussian noise sigma 0.01 m); the filter localizes on the
0.05 m map, so map and world differ by the rasterization, as a real map would. The robot drives the A*
route between named locations; odometry is the true increment plus noise. The filter updates after
0.2 m or 0.2 rad of motion (the course's rule).

* Tracking: 1000 particles x 60 beams from a Gaussian start near the truth; RMS position and heading
  error over the drive, median time of one predict + update (wall clock, and this thread's CPU time
  as ``update_cpu_ms``: on a shared machine the gap is time spent waiting for a processor).
* Global: a uniform start (20,000 particles, back to 1,000 after the first resampling) over several
  seeds, each driving a different route; converged when the estimate is within 10 cm of the truth on the
  30th update (or on the last one, for a route shorter than 30 updates). The targets are the issue's:
  <= 5 ms per update, <= 5 cm and 2 deg RMS, >= 90 % converged.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from astar import house_planning_map  # noqa: E402

from servicebot.skills.astar import AStarPlanner  # noqa: E402
from servicebot.skills.gridmap import rasterize_boxes  # noqa: E402
from servicebot.skills.particle_filter import ParticleFilter, ParticleFilterConfig  # noqa: E402
from servicebot.skills.pose import wrap_angle  # noqa: E402
from servicebot.skills.raycast import RayCaster, laser_angles  # noqa: E402

LASER_SIGMA, SENSOR_OFFSET = 0.01, 0.17
ROUTES = [("living room", "desk"), ("kitchen", "shelf"), ("shelf", "entrance"), ("desk", "table"),
          ("home", "living room"), ("entrance", "shelf"), ("table", "kitchen"), ("desk", "living room"),
          ("kitchen", "home"), ("shelf", "kitchen")]


def drive(planner: AStarPlanner, house, route: tuple[str, str], step: float = 0.05) -> np.ndarray:
    """True poses (K, 3) every ``step`` metres along the A* route, heading along the path."""
    a, b = (house.locations[n].pose for n in route)
    path = planner.plan(a[:2], b[:2]).path
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    s = np.arange(0.0, arc[-1], step)
    xy = np.column_stack([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])])
    ahead = np.column_stack([np.interp(s + 0.3, arc, path[:, 0]), np.interp(s + 0.3, arc, path[:, 1])])
    heading = np.arctan2(ahead[:, 1] - xy[:, 1], ahead[:, 0] - xy[:, 0])
    heading[-1] = heading[-2]
    return np.column_stack([xy, np.unwrap(heading)])


def relative(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Increment from pose p to q in p's frame (what odometry reports)."""
    c, s = math.cos(p[2]), math.sin(p[2])
    d = q[:2] - p[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], wrap_angle(q[2] - p[2])])


def run_filter(pf: ParticleFilter, truth: np.ndarray, world: RayCaster, angles: np.ndarray,
               rng: np.random.Generator, max_updates: int | None = None):
    """Drive along ``truth``; returns (errors (U, 2) position m / heading rad, update times ms).

    The times are (wall, cpu) pairs: wall clock is what the issue's figure means, this thread's CPU
    time shows how much of it was the filter rather than waiting for a shared processor.
    """
    errors, times = [], []
    last = 0
    odom = np.zeros(3)
    for k in range(1, len(truth)):
        inc = relative(truth[k - 1], truth[k])
        noisy = inc + rng.normal(0, 1, 3) * np.array([0.02 * abs(inc[0]) + 1e-4, 0.02 * abs(inc[0]) + 1e-4,
                                                      0.02 * abs(inc[2]) + 0.01 * abs(inc[0]) + 1e-4])
        # Accumulate odometry (composition in the robot frame) until 0.2 m or 0.2 rad of motion.
        c, s = math.cos(odom[2]), math.sin(odom[2])
        odom = np.array([odom[0] + c * noisy[0] - s * noisy[1], odom[1] + s * noisy[0] + c * noisy[1],
                         odom[2] + noisy[2]])
        if math.hypot(odom[0], odom[1]) < 0.2 and abs(odom[2]) < 0.2 and k < len(truth) - 1:
            continue
        scan = world.cast(truth[k], angles, SENSOR_OFFSET)[0]
        scan = np.where(scan < world.max_range, scan + rng.normal(0, LASER_SIGMA, scan.shape), scan)
        t0, c0 = time.perf_counter(), time.thread_time()
        pf.predict(odom)
        estimate = pf.update(scan)
        times.append(((time.perf_counter() - t0) * 1e3, (time.thread_time() - c0) * 1e3))
        errors.append(estimate.error_to(truth[k]))
        odom = np.zeros(3)
        last += 1
        if max_updates and last >= max_updates:
            break
    return np.array(errors), times


def run(quick: bool = False) -> dict:
    house, grid, inflated, costs = house_planning_map()
    planner = AStarPlanner(inflated, costs)
    fine = rasterize_boxes(house.static_obstacles(), (-0.5, -0.5, house.size[0] + 0.5, house.size[1] + 0.5), 0.02)
    world = RayCaster(fine, 10.0)
    angles = laser_angles(480)
    config = ParticleFilterConfig()
    # Tracking.
    rng = np.random.default_rng(0)
    truth = drive(planner, house, ROUTES[0])
    if quick:
        truth = truth[:80]
    pf = ParticleFilter(grid, angles, config, rng=1)
    pf.init_gaussian(truth[0], (0.05, 0.05, 0.03))
    errors, times = run_filter(pf, truth, world, angles, rng)
    rms_m = float(np.sqrt(np.mean(errors[:, 0] ** 2)))
    rms_deg = float(np.degrees(np.sqrt(np.mean(errors[:, 1] ** 2))))
    # Global localization from a uniform start.
    seeds = 2 if quick else 10
    converged, first_below = 0, []
    for seed in range(seeds):
        rng = np.random.default_rng(100 + seed)
        truth = drive(planner, house, ROUTES[seed % len(ROUTES)])
        pf = ParticleFilter(grid, angles, config, rng=200 + seed)
        pf.init_uniform()
        errors, _ = run_filter(pf, truth, world, angles, rng, max_updates=30)
        converged += int(len(errors) > 0 and errors[-1, 0] < 0.10)
        below = np.flatnonzero(errors[:, 0] < 0.10)
        first_below.append(int(below[0]) + 1 if below.size else 31)
    wall_ms, cpu_ms = np.median(np.array(times), axis=0)
    return {"particles": config.n_particles, "beams": len(pf.beam_angles), "update_ms": round(float(wall_ms), 2),
            "rms_m": round(rms_m, 4), "rms_deg": round(rms_deg, 3), "global_converged_fraction": converged / seeds,
            "global_median_updates_to_10cm": float(np.median(first_below)), "update_cpu_ms": round(float(cpu_ms), 2)}


if __name__ == "__main__":
    import json
    print(json.dumps(run(quick="--quick" in sys.argv)))
