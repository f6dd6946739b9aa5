"""`servicebot info`, `servicebot sim` and `servicebot map`: the robot, the simulated house and its map."""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from servicebot.errors import UserError
from servicebot.house import DEFAULT_HOUSE, load_house, occupancy_map
from servicebot.robot_spec import GROUPS, sensors_summary


def add_world_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every command that builds the simulated house shares."""
    parser.add_argument("--seed", type=int, default=0, help="random seed (same seed, same run)")
    parser.add_argument("--gui", action="store_true", help="open PyBullet's window (needs a display)")
    parser.add_argument("--house", type=Path, default=DEFAULT_HOUSE, help="house file (default: assets/house.yaml)")
    parser.add_argument("--scenario", type=Path, help="scenario file that changes the house for this run")


def load_world_input(args: argparse.Namespace):
    """The scenario (house + seed + noise) the arguments ask for."""
    from servicebot.scenario import Scenario, load_scenario

    if getattr(args, "scenario", None):
        return load_scenario(args.scenario, seed=args.seed)
    return Scenario(load_house(args.house), args.seed)


# --- info ---------------------------------------------------------------------------------------------
def handle_info(args: argparse.Namespace) -> int:
    house = load_house(args.house)
    info = {
        "dof": sum(len(v) for v in GROUPS.values()),
        "groups": GROUPS,
        "sensors": sensors_summary(),
        "locations": house.location_names(),
        "objects": house.object_names(),
        "places": list(house.places),
        "house": {"name": house.name, "file": str(house.file), "size_m": list(house.size),
                  "rooms": [r.name for r in house.rooms]},
    }
    if args.json:
        print(json.dumps(info))
        return 0
    print(f"servicebot: {info['dof']} DoF")
    for group, joints in GROUPS.items():
        print(f"  {group:<14} {len(joints)}  {', '.join(joints)}")
    print("sensors:")
    for name, spec in info["sensors"].items():
        print(f"  {name:<12} " + ", ".join(f"{k}={v}" for k, v in spec.items() if not isinstance(v, dict)))
    print(f"house: {house.name} ({house.size[0]} x {house.size[1]} m), rooms: {', '.join(info['house']['rooms'])}")
    print(f"locations: {', '.join(info['locations'])}")
    print(f"objects: {', '.join(info['objects'])}")
    print(f"places: {', '.join(info['places'])}")
    return 0


# --- sim demo -----------------------------------------------------------------------------------------
def sensor_summary(world, image=None) -> dict:
    """What the robot's sensors see right now, as plain numbers."""
    s = world.sensors
    scan = s.scan
    nearest = int(scan.ranges.argmin())
    out = {
        "sim_time_s": round(world.time, 3),
        "laser": {"beams": len(scan.ranges), "hits": int((scan.ranges < scan.range_max).sum()),
                  "nearest_m": round(float(scan.ranges[nearest]), 3),
                  "nearest_bearing_deg": round(math.degrees(scan.angles[nearest]), 1)},
        "odometry": {"pose": [round(float(v), 3) for v in s.odometry.pose], "distance_m": round(s.odometry.distance, 3)},
        "joints": {n: round(float(q), 3) for n, q in zip(s.joints.names, s.joints.position)
                   if not n.startswith("base")},
        "collisions": len(world.collision_log),
    }
    if image is not None:
        h, w = image.depth.shape
        valid = image.depth > 0
        out["camera"] = {"size": [w, h], "renderer": world.renderer,
                         "depth_centre_m": round(float(image.depth[h // 2, w // 2]), 3),
                         "valid_depth_fraction": round(float(valid.mean()), 3),
                         "mean_rgb": [round(float(v), 1) for v in image.rgb.reshape(-1, 3).mean(axis=0)]}
    return out


def run_demo(args: argparse.Namespace, seconds: float, title: str) -> dict:
    """Build the house, drive a short pattern (forward, turn, look around, raise an arm) and report."""
    from servicebot.robot_spec import PREPARE_POSE
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.world import SimWorld

    scenario = load_world_input(args)
    wall = time.perf_counter()
    world = SimWorld(scenario.house, seed=scenario.seed, gui=args.gui, noise=scenario.noise,
                     start=scenario.true_start, odometry_origin=scenario.house.start)
    try:
        truth = GroundTruth(world)
        pattern = [  # (seconds, v, w, head pan, head tilt, left arm pose)
            (0.25, 0.3, 0.0, 0.0, 0.0, None),
            (0.25, 0.0, 0.6, 0.6, -0.3, None),
            (0.25, 0.2, -0.3, -0.6, -0.5, PREPARE_POSE["left"]),
            (0.25, 0.0, 0.0, 0.0, -0.2, None),
        ]
        if not args.json:
            print(f"{title}: house '{scenario.house.name}', seed {scenario.seed}, renderer {world.renderer}")
        for fraction, v, w, pan, tilt, arm in pattern:
            world.robot.set_base_velocity(v, w)
            world.robot.set_head(pan, tilt)
            if arm is not None:
                world.robot.set_arm_positions("left", arm)
            world.step(seconds=seconds * fraction)
            if not args.json:
                print(f"  t={world.time:5.2f} s  cmd v={v:+.2f} w={w:+.2f}  odometry "
                      f"({world.sensors.odometry.pose[0]:.2f}, {world.sensors.odometry.pose[1]:.2f}, "
                      f"{math.degrees(world.sensors.odometry.pose[2]):+.0f} deg)  nearest obstacle "
                      f"{world.sensors.scan.ranges.min():.2f} m")
        world.robot.set_base_velocity(0.0, 0.0)
        world.step(seconds=0.5)
        image = world.capture()
        summary = sensor_summary(world, image)
        true_pose = truth.robot_pose()
        summary["true_pose"] = [round(float(v), 3) for v in true_pose]
        summary["wall_time_s"] = round(time.perf_counter() - wall, 3)
        out_dir = Path("runs") / time.strftime("%Y%m%d-%H%M%S")
        out_dir.mkdir(parents=True, exist_ok=True)
        import cv2

        cv2.imwrite(str(out_dir / "camera.png"), image.bgr)
        summary["camera_image"] = str(out_dir / "camera.png")
        return summary
    finally:
        world.close()


def handle_sim(args: argparse.Namespace) -> int:
    if args.seconds <= 0:
        raise UserError(f"--seconds must be positive, got {args.seconds}")
    summary = run_demo(args, args.seconds, "servicebot sim")
    print_summary(summary, args.json)
    return 0


def print_summary(summary: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(summary))
        return
    laser, odom = summary["laser"], summary["odometry"]
    print(f"after {summary['sim_time_s']} s of sim time ({summary['wall_time_s']} s wall):")
    print(f"  laser     {laser['hits']}/{laser['beams']} beams hit; nearest {laser['nearest_m']} m at "
          f"{laser['nearest_bearing_deg']} deg")
    print(f"  odometry  pose {odom['pose']} after {odom['distance_m']} m (true pose {summary['true_pose']})")
    cam = summary["camera"]
    print(f"  camera    {cam['size'][0]}x{cam['size'][1]} ({cam['renderer']}), depth at centre "
          f"{cam['depth_centre_m']} m, mean RGB {cam['mean_rgb']} -> {summary['camera_image']}")
    print("  joints    " + ", ".join(f"{k}={v}" for k, v in summary["joints"].items()
                                      if k.startswith(("head", "la_")) and not k.endswith("grip")))
    print(f"  collisions {summary['collisions']}")


# --- map ----------------------------------------------------------------------------------------------
def handle_map(args: argparse.Namespace) -> int:
    if args.from_scans:
        from servicebot.commands.navigation import handle_map_from_scans

        return handle_map_from_scans(args)
    if args.resolution <= 0:
        raise UserError(f"--resolution must be positive, got {args.resolution}")
    house = load_house(args.house)
    grid = occupancy_map(house, args.resolution)
    pgm, meta = grid.save(args.out, args.name)
    print(f"wrote {pgm} and {meta}: {grid.shape[1]} x {grid.shape[0]} cells at {args.resolution} m")
    return 0


def register(subparsers) -> None:
    info = subparsers.add_parser("info", help="the robot's DoF by group, sensors, locations and objects")
    info.add_argument("--json", action="store_true", help="print one JSON object")
    info.add_argument("--house", type=Path, default=DEFAULT_HOUSE, help="house file")
    info.set_defaults(handler=handle_info)

    sim = subparsers.add_parser("sim", help="build the house, drive a short pattern, print what the sensors see")
    sim.add_argument("--seconds", type=float, default=4.0, help="sim time to drive (default 4)")
    sim.add_argument("--json", action="store_true", help="print the sensor summary as JSON")
    add_world_arguments(sim)
    sim.set_defaults(handler=handle_sim)

    mapping = subparsers.add_parser("map", help="write the house's occupancy grid (map_server PGM + YAML)")
    mapping.add_argument("--out", type=Path, required=True, help="output folder")
    mapping.add_argument("--name", default="map", help="file name stem (default 'map')")
    mapping.add_argument("--resolution", type=float, default=0.05, help="metres per cell (default 0.05)")
    mapping.add_argument("--house", type=Path, default=DEFAULT_HOUSE, help="house file")
    mapping.add_argument("--from-scans", action="store_true",
                         help="build the map from laser scans along a route through the house (log-odds)")
    mapping.add_argument("--seed", type=int, default=0, help="random seed for --from-scans")
    mapping.add_argument("--json", action="store_true", help="with --from-scans: print the result as JSON")
    mapping.set_defaults(handler=handle_map)
