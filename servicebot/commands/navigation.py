"""`servicebot goto LOCATION` and `servicebot map --from-scans`: navigation in the simulated house.

``goto`` runs the task ``tasks/goto.yaml`` (``localize`` then ``navigate_to``) through the mission runner
and judges it by the simulator's ground truth: final position and heading error, wall and furniture
collisions, and the localization error (estimate against truth, sampled at every 20 Hz tick once the
filter has converged). Without ``--scenario`` the start pose gets the default start noise (uniform
+-0.1 m, +-5 deg) drawn from ``--seed``.

``map --from-scans`` drives the robot along a route through every named location, steering by its true
pose (mapping with known poses), integrates every laser scan into a log-odds occupancy grid and writes it
as map_server PGM + YAML; it prints the agreement with the house's ground-truth map.
"""
from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from servicebot.errors import UserError, unknown_name
from servicebot.house import DEFAULT_HOUSE, Box, Furniture, load_house

TASK_FILE = Path(__file__).resolve().parents[2] / "tasks" / "goto.yaml"
DEFAULT_START_NOISE = (0.1, 0.1, 5.0)  # m, m, deg: uniform +- spread of the start pose
GOTO_KEYS = ("success", "final_error_m", "final_heading_error_deg", "sim_time_s", "wall_time_s", "collisions",
             "localization_rms_m")
MAPPING_ROUTE = ("home", "living room", "kitchen", "entrance", "desk", "shelf", "table", "home")


def noisy_scenario(house, seed: int, start: str | None = None, noise=DEFAULT_START_NOISE,
                   obstacles: list[Box] = ()):
    """A scenario: the robot at ``start`` (default the house start) plus uniform noise, extra boxes."""
    from servicebot.scenario import Scenario

    rng = np.random.default_rng(seed)
    told = house.location(start).pose if start else house.start
    x, y, yaw = told
    pose = (x + rng.uniform(-noise[0], noise[0]), y + rng.uniform(-noise[1], noise[1]),
            yaw + math.radians(rng.uniform(-noise[2], noise[2])))
    extra = tuple(Furniture(f"box {i}", box, (0.55, 0.35, 0.2), movable=True) for i, box in enumerate(obstacles))
    # The robot is told ``told``; it really stands at ``pose``.
    return Scenario(replace(house, start=told, furniture=house.furniture + extra), seed, true_start=pose)


class TruthProbe:
    """Samples, at the mission's tick rate, the true pose and the localizer's estimate (for scoring only)."""

    def __init__(self, world, context, period: float = 0.05):
        from servicebot.sim.ground_truth import GroundTruth

        self.world, self.context, self.period = world, context, period
        self.truth = GroundTruth(world)
        self.errors: list[float] = []
        self.final_pose = self.truth.robot_pose()
        self._next = 0.0
        self._converged_once = False
        context.robot.on_physics_step(self._sample)

    def _sample(self, dt: float) -> None:
        if self.world.time + 1e-9 < self._next:
            return
        self._next = self.world.time + self.period
        self.final_pose = self.truth.robot_pose()
        localizer = self.context.services.get("localizer")
        if localizer is None or getattr(localizer, "estimate", None) is None:
            return
        self._converged_once = self._converged_once or bool(getattr(localizer, "converged", True))
        if self._converged_once and getattr(localizer, "state", "tracking") == "tracking":
            est = np.asarray(localizer.estimate, dtype=float)
            self.errors.append(math.hypot(est[0] - self.final_pose[0], est[1] - self.final_pose[1]))

    def collisions(self) -> int:
        return sum(1 for c in self.world.collision_log if c.other == "wall" or c.other.startswith("furniture:"))

    def wall_collisions(self) -> int:
        return sum(1 for c in self.world.collision_log if c.other == "wall")

    def rms(self) -> float:
        return float(np.sqrt(np.mean(np.square(self.errors)))) if self.errors else float("nan")


def run_goto(location: str, scenario, gui: bool = False, time_limit: float = 240.0, run_dir: Path | None = None,
             status_line: bool = False, start: str = "") -> dict:
    """One goto mission through the runner; the figures `servicebot goto --json` prints.

    ``start`` names the location the robot is told it starts at (default: the house file's start).
    """
    import servicebot.behaviors.navigation  # noqa: F401 - registers localize / navigate_to / go_home
    from servicebot.behaviors.runner import MissionRunner, RunOptions
    from servicebot.behaviors.task_file import load_task

    house = scenario.house
    if location not in house.locations:
        raise unknown_name("location", location, list(house.locations))
    task = load_task(TASK_FILE, house, {"location": location, "start": start})
    probes: list[TruthProbe] = []
    options = RunOptions(gui=gui, run_dir=run_dir, time_limit=time_limit, status_line=status_line, speak=False,
                         observers=[lambda world, context: probes.append(TruthProbe(world, context))])
    report = MissionRunner(task, scenario, options, task.expect).run()
    probe = probes[0]
    goal = house.location(location).pose
    pose = probe.final_pose
    heading = math.degrees(math.atan2(math.sin(pose[2] - goal[2]), math.cos(pose[2] - goal[2])))
    return {"success": bool(report.success), "final_error_m": round(math.hypot(pose[0] - goal[0], pose[1] - goal[1]), 4),
            "final_heading_error_deg": round(abs(heading), 3), "sim_time_s": round(report.sim_time_s, 2),
            "wall_time_s": round(report.wall_time_s, 2), "collisions": probe.collisions(),
            "localization_rms_m": round(probe.rms(), 4), "failure": report.failure,
            "wall_collisions": probe.wall_collisions(),
            "collided_with": sorted({c.other for c in probe.world.collision_log})}


def scenario_start_location(path: Path) -> str:
    """The location name a scenario's ``robot.start`` gives (what the robot is told), or ''."""
    from servicebot.datafile import load_yaml

    robot = (load_yaml(path) or {}).get("robot") or {}
    start = robot.get("start") if isinstance(robot, dict) else None
    return start if isinstance(start, str) else ""


def handle_goto(args: argparse.Namespace) -> int:
    from servicebot.scenario import load_scenario

    start = ""
    if args.scenario:
        scenario = load_scenario(args.scenario, seed=args.seed)
        start = scenario_start_location(args.scenario)
    else:
        scenario = noisy_scenario(load_house(args.house), 0 if args.seed is None else args.seed)
    house = scenario.house
    if args.location not in house.locations:
        raise unknown_name("location", args.location, list(house.locations))
    run_dir = Path(tempfile.mkdtemp(prefix="servicebot-goto-")) if args.json else None
    result = run_goto(args.location, scenario, gui=args.gui, time_limit=args.time_limit, run_dir=run_dir,
                      status_line=not args.json, start=start)
    if args.json:
        print(json.dumps({k: result[k] for k in GOTO_KEYS}))
    else:
        for key, value in result.items():
            print(f"{key:<24} {value}")
    return 0 if result["success"] else 1


# --- mapping from scans -----------------------------------------------------------------------------

def map_from_scans(house, out: Path, seed: int = 0, route=MAPPING_ROUTE, name: str = "map") -> dict:
    """Drive ``route`` steering by the true pose, integrate every scan (log-odds), write PGM + YAML."""
    from servicebot.house import occupancy_map
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.world import SimWorld
    from servicebot.skills.navigator import ARRIVED, FAILED, Navigator
    from servicebot.skills.occupancy_mapping import OccupancyGridMapper, agreement

    for stop in route:
        if stop not in house.locations:
            raise unknown_name("location", stop, list(house.locations))
    truth_map = occupancy_map(house)
    start = house.location(route[0]).pose
    world = SimWorld(replace(house, start=start), seed=seed)
    wall = time.perf_counter()
    try:
        truth = GroundTruth(world)
        mapper = OccupancyGridMapper.like(truth_map, sensor_offset=float(world.sensors.scan.mount[0]))
        navigator = Navigator(truth_map)
        scans, last_stamp, reached = 0, None, []
        for stop in route[1:]:
            navigator.set_goal(house.location(stop).pose)
            deadline = world.time + 120.0
            while world.time < deadline:
                scan = world.sensors.scan
                pose = truth.robot_pose()
                if scan.stamp != last_stamp and abs(scan.stamp - world.time) < 1e-9:
                    last_stamp = scan.stamp
                    mapper.integrate(pose, scan.ranges, scan.angles)
                    scans += 1
                step = navigator.step(pose, scan, 0.05, world.time)
                if step.status in (ARRIVED, FAILED):
                    break
                world.robot.set_base_velocity(step.v, step.w)
                world.step(seconds=0.05)
            world.robot.set_base_velocity(0.0, 0.0)
            reached.append(navigator.status == ARRIVED)
        built = mapper.to_gridmap()
        pgm, meta = built.save(out, name)
        fraction, cells = agreement(built, truth_map)
        collisions = sum(1 for c in world.collision_log if c.other == "wall" or c.other.startswith("furniture:"))
        return {"pgm": str(pgm), "yaml": str(meta), "scans": scans, "agreement": round(fraction, 4),
                "cells_compared": cells, "route": list(route), "legs_reached": int(sum(reached)),
                "sim_time_s": round(world.time, 1), "wall_time_s": round(time.perf_counter() - wall, 1),
                "collisions": collisions}
    finally:
        world.close()


def handle_map_from_scans(args: argparse.Namespace) -> int:
    """Also the handler `servicebot map --from-scans` can delegate to (it reads out, house, seed, name)."""
    if args.out is None:
        raise UserError("map --from-scans needs --out DIR: the folder for map.pgm and map.yaml")
    result = map_from_scans(load_house(getattr(args, "house", DEFAULT_HOUSE)), Path(args.out),
                            seed=getattr(args, "seed", 0) or 0, name=getattr(args, "name", "map"))
    if getattr(args, "json", False):
        print(json.dumps(result))
    else:
        print(f"wrote {result['pgm']} and {result['yaml']} from {result['scans']} scans; agreement with the "
              f"ground-truth map: {100 * result['agreement']:.1f} % of {result['cells_compared']} cells")
    return 0


def register(subparsers) -> None:
    goto = subparsers.add_parser("goto", help="localize and drive to a named location in the simulated house",
                                 description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    goto.add_argument("location", help="a named location of the house (e.g. kitchen)")
    goto.add_argument("--seed", type=int, default=None, help="random seed (start noise, sensors); default 0")
    goto.add_argument("--gui", action="store_true", help="open PyBullet's window (needs a display)")
    goto.add_argument("--json", action="store_true", help="print one JSON object")
    goto.add_argument("--scenario", type=Path, help="scenario file (start pose and noise, unknown obstacles)")
    goto.add_argument("--house", type=Path, default=DEFAULT_HOUSE, help="house file (default: assets/house.yaml)")
    goto.add_argument("--time-limit", type=float, default=240.0, help="sim seconds (default 240)")
    goto.set_defaults(handler=handle_goto)
