"""Simulator speed with the full robot in the house: physics steps, laser scans and RGB-D frames per second.

`servicebot bench sim --json` prints {"physics_steps_per_s", "lidar_scans_per_s", "rgbd_fps_640x480",
"rgbd_fps_320x240", "renderer"}. For scale, in the same run: "realtime_factor"; "raw_physics_steps_per_s"
(bare stepSimulation, the baseline our per-step work adds to); "lidar_single_cast_scans_per_s" (one 10 m
cast per beam, the baseline of the two-leg cast). Laser figures are medians over every named location of
the house (ray cost depends on where the robot stands); the others are medians of repeats.
"""
from __future__ import annotations

import statistics
import time

import numpy as np


def _rate(fn, n: int, repeats: int) -> float:
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(n):
            fn()
        rates.append(n / (time.perf_counter() - start))
    return statistics.median(rates)


def run(quick: bool = False) -> dict:
    from servicebot.house import load_house
    from servicebot.sim.ground_truth import GroundTruth
    from servicebot.sim.world import SimWorld

    repeats = 1 if quick else 5
    steps = 240 if quick else 1200
    house = load_house()
    world = SimWorld(house, seed=0)
    try:
        world.robot.set_base_velocity(0.2, 0.3)  # turning in place-ish, arms at rest, sensors at their rates
        world.robot.set_head(0.3, -0.4)
        physics = _rate(lambda: world.step(), steps, repeats)
        world.robot.set_base_velocity(0.0, 0.0)
        world.step(seconds=1.0)  # stopped: bare steps must not keep the last motor targets driving
        raw = _rate(world.raw_step, steps, repeats)
        truth = GroundTruth(world)
        two_leg, one_cast = [], []
        for location in house.locations.values():
            truth.set_robot_pose(*location.pose)
            world.step(steps=2)
            n = 10 if quick else 100
            world.lidar.FIRST_LEG = 4.0
            two_leg.append(_rate(lambda: world.lidar.scan(world.time), n, 1))
            world.lidar.FIRST_LEG = world.lidar.range_max
            one_cast.append(_rate(lambda: world.lidar.scan(world.time), n, 1))
        world.lidar.FIRST_LEG = 4.0
        scans, single = statistics.median(two_leg), statistics.median(one_cast)
        frames = 3 if quick else 20
        fps_full = _rate(world.capture, frames, repeats)
        world.camera.set_resolution(320, 240)
        fps_small = _rate(world.capture, frames, repeats)
        return {
            "physics_steps_per_s": round(physics, 1),
            "lidar_scans_per_s": round(scans, 1),
            "rgbd_fps_640x480": round(fps_full, 2),
            "rgbd_fps_320x240": round(fps_small, 2),
            "renderer": world.renderer,
            "realtime_factor": round(physics * world.TIMESTEP, 2),
            "raw_physics_steps_per_s": round(raw, 1),
            "lidar_single_cast_scans_per_s": round(single, 1),
            "lidar_two_leg_speedup": round(scans / single, 2),
        }
    finally:
        world.close()
