"""Simulator speed with the full robot in the house: physics steps, laser scans and RGB-D frames per second.

`servicebot bench sim --json` prints {"physics_steps_per_s", "lidar_scans_per_s", "rgbd_fps_640x480",
"rgbd_fps_320x240", "renderer"}; "realtime_factor" and "raw_physics_steps_per_s" (bare stepSimulation,
the baseline our per-step work adds to) are there for scale. Each figure is the median of repeats.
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
    from servicebot.sim.world import SimWorld

    repeats = 1 if quick else 5
    steps = 240 if quick else 1200
    world = SimWorld(load_house(), seed=0)
    try:
        world.robot.set_base_velocity(0.2, 0.3)  # turning in place-ish, arms at rest, sensors at their rates
        world.robot.set_head(0.3, -0.4)
        physics = _rate(lambda: world.step(), steps, repeats)
        raw = _rate(world.raw_step, steps, repeats)
        scans = _rate(lambda: world.lidar.scan(world.time), 20 if quick else 200, repeats)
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
        }
    finally:
        world.close()
