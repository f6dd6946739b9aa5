"""`servicebot grasp OBJECT [--arm left|right] [--seed N] [--gui] [--json]`: grasp and lift one object.

The robot starts at the house location that faces the object's surface (the location whose place is the
object's place), finds the object (``find_object``) and grasps and lifts it (``grasp``), as a two-node
mission run by the MissionRunner. Until ``find_object`` is registered (or with ``--known-pose``) the
object's pose comes from the house file instead, which is where the simulator put it: the JSON says so in
``pose_source``. Success is judged by the simulator's ground truth: lifted >= 5 cm and held >= 2 s with
both fingers of one gripper touching it.
"""
from __future__ import annotations

import argparse
import json
import re
from dataclasses import replace
from pathlib import Path

from servicebot.commands.sim import add_world_arguments, load_world_input
from servicebot.errors import UserError

LIFTED = re.compile(r"lifted (-?[0-9.]+) m, held ([0-9.]+) s by (\w+)")


def start_location(house, name: str) -> str:
    """The location facing the surface the object stands on."""
    placed = house.object(name)
    for location in house.locations.values():
        if location.place == placed.place:
            return location.name
    raise UserError(f"no house location faces the {placed.place} where the {name} stands; add one with "
                    f"'place: {placed.place}' under locations in {house.file}")


def grasp_task(house, name: str, arm: str, use_perception: bool):
    from servicebot.behaviors.task_file import Node, Task

    finder = (Node("find_object", {"object": name, "place": house.object(name).place}) if use_perception
              else Node("known_object_pose", {"object": name}))
    root = Node("sequence", children=[finder, Node("grasp", {"object": name, "arm": arm})], name=f"grasp {name}")
    return Task(f"grasp_{name}", Path("<servicebot grasp>"), {"object": name, "arm": arm}, root)


def handle_grasp(args: argparse.Namespace) -> int:
    from servicebot.behaviors.registry import behaviours
    from servicebot.behaviors.runner import MissionRunner, RunOptions

    scenario = load_world_input(args)
    house = scenario.house
    if args.object not in house.object_names():
        raise UserError(f"no object '{args.object}' in the house; known: {', '.join(house.object_names())}")
    location = start_location(house, args.object)
    scenario = replace(scenario, house=replace(house, start=house.location(location).pose))
    use_perception = "find_object" in behaviours() and not args.known_pose
    task = grasp_task(scenario.house, args.object, args.arm or "auto", use_perception)
    expect = [{"object_lifted": {"object": args.object, "height_m": 0.05, "held_s": 2.0}}]
    options = RunOptions(gui=args.gui, time_limit=args.time_limit, status_line=not args.json, speak=False)
    report = MissionRunner(task, scenario, options, expect).run()
    detail = next(iter(report.checks.values()))["detail"] if report.checks else ""
    match = LIFTED.search(detail)
    lift, held, side = (float(match.group(1)), float(match.group(2)), match.group(3)) if match else (0.0, 0.0, "nothing")
    planned = next((e.get("arm") for e in report.events if e["kind"] == "grasp_plan"), None)
    result = {"success": bool(report.success), "arm": side if side != "nothing" else (planned or args.arm or "auto"),
              "lift_m": round(lift, 4), "held_s": round(held, 2), "sim_time_s": round(report.sim_time_s, 2),
              "pose_source": "find_object (perception)" if use_perception else
              "ground truth: the house file's object pose (no perception)",
              "start": location, "failure": report.failure, "recording": report.recording}
    if args.json:
        print(json.dumps(result))
    else:
        verdict = "lifted and held" if result["success"] else f"failed: {report.failure}"
        print(f"grasp {args.object} with the {result['arm']} arm: {verdict}; lift {lift:.3f} m, held {held:.1f} s, "
              f"{report.sim_time_s:.1f} s sim time (pose from {result['pose_source']})")
    return 0 if result["success"] else 1


def register(subparsers) -> None:
    parser = subparsers.add_parser("grasp", help="grasp and lift an object from its surface",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("object", help="an object of the house, e.g. drink or pringles")
    parser.add_argument("--arm", choices=("left", "right"), help="the arm to use (default: chosen by reach)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--known-pose", action="store_true",
                        help="take the object's pose from the house file instead of find_object")
    parser.add_argument("--time-limit", type=float, default=180.0, help="sim seconds before giving up")
    add_world_arguments(parser)
    parser.set_defaults(handler=handle_grasp)
