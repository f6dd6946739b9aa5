"""The robot as behaviours see it: the latest sensor readings and the actuators, nothing else.

This is the boundary a real robot's driver would draw: no ground truth crosses it. A mission runner
creates one over a :class:`~servicebot.sim.world.SimWorld`; tests may replace it with a fake.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from servicebot.messages import JointState, LaserScan, Odometry, RGBDImage
from servicebot.sim.world import SimWorld


class RobotInterface:
    def __init__(self, world: SimWorld):
        self._world = world

    # --- readings -----------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self._world.time

    @property
    def scan(self) -> LaserScan:
        return self._world.sensors.scan

    @property
    def odometry(self) -> Odometry:
        return self._world.sensors.odometry

    @property
    def joints(self) -> JointState:
        return self._world.robot.joint_state(self._world.time)

    def capture(self) -> RGBDImage:
        return self._world.capture()

    def collisions_since(self, t: float) -> list:
        return [c for c in self._world.collision_log if c.stamp >= t]

    # --- actuators ----------------------------------------------------------------------------------
    def drive(self, v: float, w: float) -> None:
        self._world.robot.set_base_velocity(v, w)

    def stop(self) -> None:
        self._world.robot.set_base_velocity(0.0, 0.0)

    def head(self, pan: float, tilt: float) -> None:
        self._world.robot.set_head(pan, tilt)

    def arm_positions(self, side: str, q) -> None:
        self._world.robot.set_arm_positions(side, q)

    def arm_torques(self, side: str, tau) -> None:
        self._world.robot.set_arm_torques(side, tau)

    def gravity_torques(self, side: str) -> np.ndarray:
        """The arm's gravity load from the robot's own dynamic model (its URDF), not from the world."""
        return self._world.robot.gravity_torques(side)

    def arm_inertia(self, side: str) -> np.ndarray:
        """M_ii(q) of the arm's joints from the robot's own dynamic model (for PID gain scheduling)."""
        return self._world.robot.arm_inertia(side)

    def arm_mass_matrix(self, side: str) -> np.ndarray:
        """The arm's block M(q) (7 x 7) of the joint-space mass matrix from the robot's own model (URDF).

        Added for the computed-torque arm controller (servicebot.skills.arm_control): the arm's roll joints
        are coupled, so the diagonal alone does not give the inertia a joint really sees.
        """
        return self.arm_dynamics(side)[1]

    def arm_dynamics(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """(G(q), M(q)) of one arm: gravity torques (7,) and mass-matrix block (7, 7) from the robot's model."""
        return self._world.robot.arm_dynamics(side)

    def arms_dynamics(self, sides) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """:meth:`arm_dynamics` of several arms at once (one model evaluation)."""
        return self._world.robot.arms_dynamics(sides)

    def gripper(self, side: str, opening: float, force: float = 2.0) -> None:
        self._world.robot.set_gripper(side, opening, force)

    def on_physics_step(self, callback: Callable[[float], None]) -> Callable[[], None]:
        """Run ``callback(dt)`` before every physics step (a 240 Hz controller); returns a remover."""
        return self._world.add_step_hook(callback)
