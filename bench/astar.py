"""A* speed on the house map: ours (servicebot.skills.astar) against a plain pure-Python heapq A*.

Map: the house's static obstacles rasterized at 0.05 m, inflated by 0.25 m (the course's square dilation;
0.3 m would swallow the named locations that stand 0.3 m from furniture), cost map radius 0.5 m, 8
neighbours with the Euclidean heuristic. Every ordered pair of named locations is planned by both
planners on identical costs; we report our median and 95th-percentile time per plan, the reference's
median, the ratio of medians, and whether every optimal cost agrees (relative 1e-9).
"""
from __future__ import annotations

import itertools
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import astar_reference  # noqa: E402

from servicebot.house import load_house  # noqa: E402
from servicebot.skills.astar import AStarPlanner  # noqa: E402
from servicebot.skills.costmap import cost_map, free_mask, inflate  # noqa: E402
from servicebot.skills.gridmap import rasterize_boxes  # noqa: E402

INFLATION_M, COST_RADIUS_M, RESOLUTION = 0.25, 0.5, 0.05


def house_planning_map(resolution: float = RESOLUTION):
    house = load_house()
    grid = rasterize_boxes(house.static_obstacles(), (-0.5, -0.5, house.size[0] + 0.5, house.size[1] + 0.5),
                           resolution)
    return house, grid, inflate(grid, INFLATION_M), cost_map(grid, COST_RADIUS_M)


def run(quick: bool = False) -> dict:
    house, _, inflated, costs = house_planning_map()
    planner = AStarPlanner(inflated, costs, connectivity=8, heuristic="euclidean")
    names = sorted(house.locations)
    pairs = list(itertools.permutations(names, 2))
    if quick:
        pairs = pairs[:4]
    free_list = free_mask(inflated).tolist()
    cost_list = planner.cost.tolist()
    ours_ms, reference_ms, equal = [], [], True
    repeats = 1 if quick else 5
    for a, b in pairs:
        start, goal = house.locations[a].pose[:2], house.locations[b].pose[:2]
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = planner.plan(start, goal)
            times.append((time.perf_counter() - t0) * 1e3)
        ours_ms.append(float(np.median(times)))
        s, g = tuple(inflated.world_to_cell(np.array(start))), tuple(inflated.world_to_cell(np.array(goal)))
        t0 = time.perf_counter()
        ref_cost, _ = astar_reference.astar(free_list, cost_list, (int(s[0]), int(s[1])), (int(g[0]), int(g[1])),
                                            8, "euclidean")
        reference_ms.append((time.perf_counter() - t0) * 1e3)
        if not result.success or not math.isclose(result.cost, ref_cost, rel_tol=1e-9):
            equal = False
    median, reference_median = float(np.median(ours_ms)), float(np.median(reference_ms))
    return {"pairs": len(pairs), "median_ms": round(median, 3), "p95_ms": round(float(np.percentile(ours_ms, 95)), 3),
            "reference_median_ms": round(reference_median, 2), "speedup": round(reference_median / median, 1),
            "costs_equal": equal}


if __name__ == "__main__":
    import json
    print(json.dumps(run(quick="--quick" in sys.argv)))
