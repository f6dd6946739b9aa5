"""`servicebot find OBJECT` and `servicebot train-recognizer`: perception in the simulated house.

``find`` puts the robot at the location facing the object's surface (or ``--location``; when a
``navigate_to`` behaviour exists the robot starts at the house's start and drives there), runs the
``find_object`` behaviour, and reports where the object is in the map frame; ``error_m`` compares with the
simulator's ground truth, for evaluation only (the robot never sees it).

``train-recognizer`` renders its own seeded views in the simulator (clutter, random light), trains the
recognizer network, and writes ``assets/recognizer.npz`` and ``assets/recognizer.json`` (command, seed,
views, accuracy on fresh renders).
"""
from __future__ import annotations

import argparse
import json
import shlex
from pathlib import Path
from typing import Any

from servicebot.commands.sim import add_world_arguments, load_world_input
from servicebot.errors import UserError, unknown_name

FIND_TIME_LIMIT = 180.0  # s of sim time
TICK = 0.05  # s of sim time between ticks (the mission runner's 20 Hz)


def location_for(house, name: str) -> str:
    """A location name for a location or a place name (the location that faces that place)."""
    if name in house.locations:
        return name
    if name in house.places:
        for location in house.locations.values():
            if location.place == name:
                return location.name
        raise UserError(f"no location faces the place '{name}'; give a location: {', '.join(house.locations)}")
    raise UserError(f"unknown location or place '{name}'; locations: {', '.join(house.locations)}; "
                    f"places: {', '.join(house.places)}")


def check_object(house, name: str) -> None:
    from servicebot.perception import load_recognizer, target_names

    known = target_names(house.catalog, load_recognizer())
    if name not in known:
        raise unknown_name("object", name, known)


def run_find(scenario, object_name: str, location: str | None = None, gui: bool = False,
             time_limit: float = FIND_TIME_LIMIT) -> dict[str, Any]:
    """Search for ``object_name`` in the scenario's house; the --json answer plus a few details."""
    import numpy as np
    import py_trees
    from py_trees.common import Status

    from servicebot.behaviors.context import MissionContext
    from servicebot.behaviors.registry import behaviours
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.interface import RobotInterface
    from servicebot.sim.world import SimWorld

    house = scenario.house
    check_object(house, object_name)
    if location is None:
        placed = {o.name: o for o in house.objects}
        if object_name not in placed:
            raise UserError(f"the house puts no {object_name} anywhere, so there is no surface to search; "
                            f"give --location ({', '.join(house.locations)})")
        location = location_for(house, placed[object_name].place)
    else:
        location = location_for(house, location)
    library = behaviours()
    navigate = "navigate_to" in library
    start = None if navigate else house.locations[location].pose
    world = SimWorld(house, seed=scenario.seed, gui=gui, noise=scenario.noise, start=start)
    try:
        robot = RobotInterface(world)
        context = MissionContext(house, clock=lambda: world.time, robot=robot)
        children = [library["navigate_to"](context, location=location)] if navigate else []
        children.append(library["find_object"](context, object=object_name, place=location))
        root = py_trees.composites.Sequence("find", memory=True, children=children)
        root.setup_with_descendants()
        while world.time < time_limit:
            root.tick_once()
            if root.status in (Status.SUCCESS, Status.FAILURE):
                break
            world.step(seconds=TICK)
        if root.status == Status.RUNNING:
            root.stop(Status.INVALID)
        reader = py_trees.blackboard.Client(name="find command")
        key = f"detections/{object_name}"
        reader.register_key(key=key, access=py_trees.common.Access.READ)
        record = reader.get(key) if root.status == Status.SUCCESS and reader.exists(key) else None
        out: dict[str, Any] = {"found": record is not None, "position": None, "frame": "map", "error_m": None}
        if record is not None:
            out["position"] = [round(v, 4) for v in record["map"]]
            if object_name in world.object_ids:
                truth, _ = GroundTruth(world).object_pose(object_name)
                out["error_m"] = round(float(np.linalg.norm(np.array(record["map"]) - truth)), 4)
            out.update(map_source=record["map_source"], confidence=round(record["confidence"], 3),
                       views=record["views"], place=record["place"])
        else:
            out["reason"] = context.last_failure or f"search did not finish within {time_limit:g} s sim time"
        out.update(location=location, sim_time_s=round(world.time, 2))
        return out
    finally:
        # The blackboard is process-wide: do not leave this run's detection for the next one.
        py_trees.blackboard.Blackboard.storage.pop(f"/detections/{object_name}", None)
        world.close()


def handle_find(args: argparse.Namespace) -> int:
    scenario = load_world_input(args)
    check_object(scenario.house, args.object)  # before the world is built: one line, exit 2
    result = run_find(scenario, args.object, args.location, gui=args.gui)
    if args.json:
        print(json.dumps(result))
    elif result["found"]:
        x, y, z = result["position"]
        error = f", {1000 * result['error_m']:.1f} mm from the true centre" if result["error_m"] is not None else ""
        print(f"found the {args.object} at ({x:.3f}, {y:.3f}, {z:.3f}) m in the map frame on the "
              f"{result['place']} after {result['views']} views{error}")
    else:
        print(f"did not find the {args.object}: {result['reason']}")
    return 0 if result["found"] else 1


def handle_train(args: argparse.Namespace) -> int:
    from servicebot.house import load_house
    from servicebot.perception import RECOGNIZER_INFO, RECOGNIZER_PATH, save_recognizer, train_from_sim

    if args.folds == 1 or args.folds < 0 or args.folds > args.views:
        raise UserError(f"--folds {args.folds}: use 0 (no operating-point choice) or 2..--views")
    if args.views < 10 or args.test_views < 1:
        raise UserError(f"--views {args.views} / --test-views {args.test_views}: need at least 10 and 1 views")
    house = load_house(args.house) if args.house else load_house()
    recognizer, info = train_from_sim(house, seed=args.seed, views=args.views, test_views=args.test_views,
                                      hidden=args.hidden, epochs=args.epochs, folds=args.folds)
    out = Path(args.out) if args.out else RECOGNIZER_PATH
    info_path = out.with_suffix(".json") if args.out else RECOGNIZER_INFO
    command = ["servicebot", "train-recognizer", "--seed", str(args.seed), "--views", str(args.views),
               "--test-views", str(args.test_views), "--hidden", str(args.hidden), "--epochs", str(args.epochs),
               "--folds", str(args.folds)]
    info = {"command": shlex.join(command), "made_by": "servicebot/perception.py:train_from_sim",
            "house": str(Path(house.file).name), **info}
    save_recognizer(recognizer, info, out, info_path)
    if args.json:
        print(json.dumps(info))
    else:
        print(f"recognizer {', '.join(info['classes'])}: {info['training_regions']} training regions from "
              f"{args.views} views, accuracy {info['test_accuracy']:.4f} on {info['test_regions']} regions of "
              f"{args.test_views} fresh views; operating point {recognizer.min_confidence}; saved {out} and {info_path}")
    return 0


def register(subparsers) -> None:
    find = subparsers.add_parser("find", help="search a surface for an object and say where it is",
                                 description=handle_find.__doc__ or __doc__)
    find.add_argument("object", help="catalog object to find (drink, pringles, apple)")
    find.add_argument("--location", help="location (or place) to search; default where the house puts the object")
    add_world_arguments(find)
    find.add_argument("--json", action="store_true", help='print {"found", "position", "frame", "error_m", ...}')
    find.set_defaults(handler=handle_find)

    train = subparsers.add_parser("train-recognizer", help="render sim views, train the object recognizer, save it",
                                  description=__doc__)
    train.add_argument("--seed", type=int, default=0, help="seed of the training views (fresh test views: seed + 1)")
    train.add_argument("--views", type=int, default=1200, help="training views to render")
    train.add_argument("--test-views", type=int, default=100, help="fresh views to measure accuracy on")
    train.add_argument("--hidden", type=int, default=48, help="hidden units")
    train.add_argument("--epochs", type=int, default=300)
    train.add_argument("--folds", type=int, default=5,
                       help="cross-validation folds over the training views that choose the operating point "
                            "(0: keep the default 0.6)")
    train.add_argument("--house", type=Path, default=None, help="house file (default: assets/house.yaml)")
    train.add_argument("--out", type=Path, help="weights file (default assets/recognizer.npz, info beside it)")
    train.add_argument("--json", action="store_true")
    train.set_defaults(handler=handle_train)
