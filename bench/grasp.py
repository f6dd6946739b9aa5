"""Grasp benchmark: seeded trials of grasp + lift + place for the drink and the pringles on the desk.

Each trial moves the object by uniform noise of +-3 cm in x and y and +-30 deg in yaw from where the house
puts it (dataclasses.replace on the House), starts the robot at the desk location, writes the object's
true centre as the detection find_object would (this measures grasping, not perception), runs ``grasp``
then ``place_on: {place: desk}``. Judged by ground truth (Scorer): grasp success = lifted >= 5 cm and held
>= 2 s by both fingers of one gripper; place success = at rest, upright, on the desk, released.

Baseline in the same run: a *blind* grasp that aims at the object's nominal house pose (ignoring the
noise), i.e. what a grasp without perception would do on the same perturbed scenes.

Issue 4's target is >= 95 % over 50 trials per object (``run(trials=50)``); the default run is smaller
to stay within a couple of minutes on this machine.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import py_trees
from py_trees.common import Access, Status

TRIALS = 6            # per object (full run); quick: 1 per object
BASELINE_TRIALS = 3   # per object, blind grasps
OBJECTS = ("drink", "pringles")
XY_NOISE = 0.03
YAW_NOISE = math.radians(30.0)


def _perturbed_house(house, name: str, rng: np.random.Generator):
    objects = []
    for placed in house.objects:
        if placed.name == name:
            dx, dy = rng.uniform(-XY_NOISE, XY_NOISE, 2)
            placed = replace(placed, position=(placed.position[0] + dx, placed.position[1] + dy, placed.position[2]),
                             yaw=placed.yaw + rng.uniform(-YAW_NOISE, YAW_NOISE))
        objects.append(placed)
    return replace(house, objects=tuple(objects), start=house.location("desk").pose)


def _tick(world, scorer, root, limit: float) -> Status:
    root.setup_with_descendants()
    end = world.time + limit
    while world.time < end:
        root.tick_once()
        scorer.observe()
        if root.status in (Status.SUCCESS, Status.FAILURE):
            return root.status
        world.step(seconds=0.05)
    return root.status


def trial(house, name: str, seed: int, blind: bool = False) -> dict:
    from servicebot.behaviors.context import MissionContext
    from servicebot.behaviors.manipulation import Grasp, PlaceOn
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.interface import RobotInterface
    from servicebot.sim.scoring import Scorer
    from servicebot.sim.world import SimWorld

    rng = np.random.default_rng([seed, OBJECTS.index(name)])
    scene = _perturbed_house(house, name, rng)
    py_trees.blackboard.Blackboard.clear()
    world = SimWorld(scene, seed=seed)
    try:
        robot = RobotInterface(world)
        context = MissionContext(scene, clock=lambda: world.time, robot=robot)
        truth, scorer = GroundTruth(world), Scorer(world, scene)
        if blind:
            nominal = house.object(name).position
            pos = np.array(nominal)
        else:
            pos, _ = truth.object_pose(name)
        x, y, yaw = truth.robot_pose()
        c, s = math.cos(yaw), math.sin(yaw)
        d = np.asarray(pos[:2]) - np.array([x, y])
        client = py_trees.blackboard.Client(name="bench_detection")
        client.register_key(key=f"detections/{name}", access=Access.WRITE)
        client.set(f"detections/{name}", {"base": [c * d[0] + s * d[1], -s * d[0] + c * d[1], float(pos[2])],
                                           "odom_pose": list(robot.odometry.pose), "standing": True})
        wall = time.perf_counter()
        grasp = Grasp(context, object=name)
        grasped = _tick(world, scorer, grasp, 45.0) == Status.SUCCESS
        lifted = scorer.check({"object_lifted": {"object": name}})[0]
        out = {"grasp": bool(grasped and lifted), "grasp_time_s": world.time, "failure": grasp.feedback_message or None}
        if out["grasp"] and not blind:
            place = PlaceOn(context, place="desk")
            placed = _tick(world, scorer, place, 45.0) == Status.SUCCESS
            world.step(seconds=1.0)
            ok, detail = scorer.check({"object_on": {"object": name, "place": "desk"}})
            out["place"] = bool(placed and ok)
            if not out["place"]:
                out["failure"] = place.feedback_message or detail
        out["wall_s"] = time.perf_counter() - wall
        return out
    finally:
        world.close()


def run(quick: bool = False, trials: int | None = None) -> dict:
    from servicebot.house import load_house

    house = load_house()
    n = trials if trials is not None else (1 if quick else TRIALS)
    n_blind = 0 if quick else BASELINE_TRIALS
    out: dict = {"trials_per_object": n, "xy_noise_m": XY_NOISE, "yaw_noise_deg": math.degrees(YAW_NOISE)}
    failures = []
    for name in OBJECTS:
        results = [trial(house, name, seed) for seed in range(n)]
        grasped = [r for r in results if r["grasp"]]
        out[name] = {
            "grasp_success_rate": len(grasped) / n,
            "place_success_rate": (sum(r.get("place", False) for r in grasped) / len(grasped)) if grasped else 0.0,
            "median_grasp_sim_s": float(np.median([r["grasp_time_s"] for r in results])),
            "median_wall_s": float(np.median([r["wall_s"] for r in results])),
        }
        failures += [f"{name} seed {i}: {r['failure']}" for i, r in enumerate(results)
                     if not r["grasp"] or not r.get("place", True)]
        if n_blind:
            blind = [trial(house, name, seed, blind=True) for seed in range(n_blind)]
            out[name]["blind_baseline_grasp_success_rate"] = sum(r["grasp"] for r in blind) / n_blind
    out["failures"] = failures[:10]
    return out


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run(quick="--quick" in sys.argv), indent=1))
