"""goto over seeded runs: success rate, collisions, final errors, localization error.

Each run is `servicebot goto` (``localize`` then ``navigate_to`` through the mission runner): a start
location and a goal location (all ordered pairs of the house's named locations, in a seeded order), the
start pose perturbed by uniform +-0.1 m, +-5 deg, and in every third run a 0.4 x 0.4 x 0.5 m box the map
does not know, standing on the route the planner would take on the static map (nearest to the middle of its
length, within 20-80 %, where the way around it stays open). Success is the runner's ground-truth check: within 10 cm
and 5 deg of the goal, no wall collision. The issue's targets: >= 98 % success over 50 runs, zero wall
collisions, final error <= 10 cm and <= 5 deg.

Baseline in the same run: the course's position control stops within 0.2 m of the goal (its stated
epsilon, "too coarse for grasping"); ``median_error_vs_course_stop`` is our median final error over it.
"""
from __future__ import annotations

import itertools
import sys
import tempfile
from pathlib import Path

import numpy as np

from servicebot.commands.navigation import noisy_scenario, run_goto
from servicebot.house import Box, load_house, occupancy_map
from servicebot.skills.astar import AStarPlanner
from servicebot.skills.costmap import cost_map, inflate
from servicebot.skills.gridmap import OCCUPIED, GridMap
from servicebot.skills.navigator import NavigatorConfig

COURSE_STOP_M = 0.2
BOX_SIZE = (0.4, 0.4, 0.5)
INFLATION = NavigatorConfig().inflation_m


def box_on_route(house, start: str, goal: str) -> Box | None:
    """A box on the static-map route from start to goal that leaves a way around it, or None."""
    grid = occupancy_map(house)
    planner = AStarPlanner(inflate(grid, 0.25), cost_map(grid, 0.5))  # locations are free at 0.25 m
    a, b = house.location(start).pose, house.location(goal).pose
    route = planner.plan(a[:2], b[:2])
    if not route.success:
        return None
    path = route.path
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    for fraction in sorted(np.linspace(0.2, 0.8, 25), key=lambda f: abs(f - 0.5)):
        s = fraction * arc[-1]
        centre = np.array([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])])
        if min(np.hypot(*(centre - a[:2])), np.hypot(*(centre - b[:2]))) < 1.0:
            continue
        box = Box((float(centre[0]), float(centre[1])), BOX_SIZE)
        centres = grid.cell_centers()
        footprint = box.contains(centres, 0.1)
        if (grid.data[footprint] == OCCUPIED).any():  # touching walls or furniture: not a corridor box
            continue
        blocked = GridMap(grid.data.copy(), grid.resolution, grid.origin)
        blocked.data[box.contains(centres, grid.resolution / 2)] = OCCUPIED
        # The navigator plans with the arms' reach; check that from 1 m into the route on both ends.
        ends = [np.array([np.interp(d, arc, path[:, 0]), np.interp(d, arc, path[:, 1])]) for d in (1.0, arc[-1] - 1.0)]
        around = AStarPlanner(inflate(blocked, INFLATION), cost_map(blocked, 0.5)).plan(*ends)
        if around.success:
            return box
    return None


def run(quick: bool = False, runs: int | None = None, first: int = 0) -> dict:
    house = load_house()
    names = sorted(house.locations)
    pairs = list(itertools.permutations(names, 2))
    order = np.random.default_rng(2024).permutation(len(pairs))
    runs = runs or (2 if quick else 50)
    results = []
    with tempfile.TemporaryDirectory(prefix="bench-goto-") as tmp:
        for i in range(first, first + runs):
            start, goal = pairs[order[i % len(pairs)]]
            box = box_on_route(house, start, goal) if i % 3 == 2 or (quick and i == 1) else None
            scenario = noisy_scenario(house, seed=1000 + i, start=start, obstacles=[box] if box else [])
            outcome = run_goto(goal, scenario, time_limit=240.0, run_dir=Path(tmp) / f"run{i}", start=start)
            outcome.update(start=start, goal=goal, box=box is not None)
            results.append(outcome)
    ok = [r for r in results if r["success"]]
    errors = np.array([r["final_error_m"] for r in results])
    headings = np.array([r["final_heading_error_deg"] for r in results])
    rms = np.array([r["localization_rms_m"] for r in results])
    failures = [f"{r['start']} -> {r['goal']}{' (box)' if r['box'] else ''}: {r['failure']}"
                for r in results if not r["success"]]
    touched = [f"{r['start']} -> {r['goal']}: {', '.join(r['collided_with'])}" for r in results if r["collided_with"]]
    return {
        "runs": runs,
        "runs_with_box": int(sum(r["box"] for r in results)),
        "success_rate": round(len(ok) / runs, 4),
        "wall_collisions": int(sum(r["wall_collisions"] for r in results)),
        "collisions_total": int(sum(r["collisions"] for r in results)),
        "median_final_error_m": round(float(np.median(errors)), 4),
        "max_final_error_m": round(float(errors.max()), 4),
        "median_final_heading_error_deg": round(float(np.median(headings)), 3),
        "max_final_heading_error_deg": round(float(headings.max()), 3),
        "median_localization_rms_m": round(float(np.nanmedian(rms)), 4),
        "median_sim_time_s": round(float(np.median([r["sim_time_s"] for r in results])), 1),
        "median_wall_time_s": round(float(np.median([r["wall_time_s"] for r in results])), 1),
        "course_stop_radius_m": COURSE_STOP_M,
        "median_error_vs_course_stop": round(float(np.median(errors)) / COURSE_STOP_M, 3),
        "failures": failures,
        "touched": touched,
    }


if __name__ == "__main__":
    import json
    print(json.dumps(run(quick="--quick" in sys.argv)))
