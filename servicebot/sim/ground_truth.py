"""Ground truth of a running simulation: for scoring missions and for tests, never for the skills."""
from __future__ import annotations

import math

import numpy as np
import pybullet as p

from servicebot.sim.world import SimWorld


class GroundTruth:
    def __init__(self, world: SimWorld):
        self.world = world
        self.client = world.client

    def robot_pose(self) -> np.ndarray:
        """True base (x, y, yaw) in the map frame."""
        return self.world.robot.base_pose()

    def object_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """True position (3,) and orientation quaternion (x, y, z, w) of an object."""
        pos, orn = p.getBasePositionAndOrientation(self.world.object_ids[name], physicsClientId=self.client)
        return np.array(pos), np.array(orn)

    def object_velocity(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        lin, ang = p.getBaseVelocity(self.world.object_ids[name], physicsClientId=self.client)
        return np.array(lin), np.array(ang)

    def object_upright(self, name: str, tolerance_deg: float = 10.0) -> bool:
        _, orn = self.object_pose(name)
        z_axis = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        return math.degrees(math.acos(np.clip(z_axis[2], -1, 1))) <= tolerance_deg

    def object_contacts(self, name: str) -> list[str]:
        """Names of what the object touches: robot links ('robot:la_finger_a'), 'furniture:desk', ..."""
        body = self.world.object_ids[name]
        out = []
        for c in p.getContactPoints(bodyA=body, physicsClientId=self.client):
            if c[2] == self.world.robot.body:
                out.append(f"robot:{self.world.robot.link_names.get(c[4], c[4])}")
            else:
                out.append(self.world.body_names.get(c[2], str(c[2])))
        return sorted(set(out))

    def set_robot_pose(self, x: float, y: float, yaw: float) -> None:
        """Teleport the robot (a kidnapping scenario); its odometry does not notice."""
        robot = self.world.robot
        for name, value in zip(("base_x", "base_y", "base_yaw"), (x, y, yaw)):
            p.resetJointState(robot.body, robot.joint_index[name], value, physicsClientId=self.client)
        self.world.odometry._last_true = robot.base_pose()
