"""The 21-DoF robot in PyBullet: joints by name and group, and its actuators.

Actuators, as a real robot's drivers expose them:

- base: a differential drive taking (v, w) with velocity and acceleration limits. The URDF carries the
  base on three virtual joints (x, y, yaw); each physics step the drive turns (v, w) into joint
  velocities along the current heading, so the base cannot slide sideways (non-holonomic).
- head: pan/tilt position set-points.
- arms: joint torques (default motors disabled: the PID lives in the skills) or, for quick use,
  position set-points tracked by PyBullet's motors.
- grippers: one opening angle per gripper drives both mirrored fingers, with a force limit.
"""
from __future__ import annotations

import math

import numpy as np
import pybullet as p

from servicebot.messages import JointState
from servicebot.robot_spec import (ARM_JOINTS, DRIVE, GRIPPER_JOINT, GROUPS, MIMIC, REST_POSE, URDF,
                                   DriveLimits)


class Robot:
    """Joint bookkeeping and actuators of the robot body ``body_id`` in client ``client``."""

    def __init__(self, client: int, start: tuple[float, float, float], limits: DriveLimits = DRIVE):
        self.client = client
        self.limits = limits
        flags = p.URDF_USE_INERTIA_FROM_FILE
        self.body = p.loadURDF(str(URDF), useFixedBase=True, flags=flags, physicsClientId=client)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"world": -1}
        self.joint_limits: dict[str, tuple[float, float]] = {}
        self.joint_effort: dict[str, float] = {}
        for i in range(p.getNumJoints(self.body, physicsClientId=client)):
            info = p.getJointInfo(self.body, i, physicsClientId=client)
            name, link = info[1].decode(), info[12].decode()
            self.link_index[link] = i
            if info[2] != p.JOINT_FIXED:
                self.joint_index[name] = i
                self.joint_limits[name] = (info[8], info[9])
                self.joint_effort[name] = info[10]
        self.link_names = {i: n for n, i in self.link_index.items()}
        self.dof_names = [n for g in GROUPS.values() for n in g]
        self.movable = [n for n in self.joint_index]  # incl. mimic fingers
        self._movable_indices = [self.joint_index[n] for n in self.movable]
        self._arm_model_index = {side: [self.movable.index(n) for n in ARM_JOINTS[side]] for side in ARM_JOINTS}
        self._arm_mode = {"left": "position", "right": "position"}
        self._arm_torque = {"left": np.zeros(7), "right": np.zeros(7)}
        self._cmd = np.zeros(2)  # commanded (v, w)
        self._vel = np.zeros(2)  # rate-limited (v, w) being applied
        self._base_idle = False
        # Start pose and arms at rest.
        for name, value in zip(GROUPS["base"], start):
            p.resetJointState(self.body, self.joint_index[name], value, physicsClientId=client)
        for side in ("left", "right"):
            for name, value in zip(ARM_JOINTS[side], REST_POSE[side]):
                p.resetJointState(self.body, self.joint_index[name], value, physicsClientId=client)
        # Hold the base still from the first step (the arms' reaction would otherwise turn it).
        p.setJointMotorControlArray(self.body, [self.joint_index[n] for n in GROUPS["base"]], p.VELOCITY_CONTROL,
                                    targetVelocities=[0.0] * 3, forces=[800.0, 800.0, 300.0], physicsClientId=client)
        self.set_arm_positions("left", REST_POSE["left"])
        self.set_arm_positions("right", REST_POSE["right"])
        self.set_head(0.0, 0.0)
        self.set_gripper("left", 0.0)
        self.set_gripper("right", 0.0)

    # --- state --------------------------------------------------------------------------------------
    def joint_state(self, stamp: float, names: list[str] | None = None) -> JointState:
        names = names or self.dof_names
        idx = [self.joint_index[n] for n in names]
        states = p.getJointStates(self.body, idx, physicsClientId=self.client)
        return JointState(stamp, list(names), np.array([s[0] for s in states]), np.array([s[1] for s in states]),
                          np.array([s[3] for s in states]))

    def base_pose(self) -> np.ndarray:
        """True (x, y, yaw): for the simulator's own use (odometry, scoring), never given to skills."""
        idx = [self.joint_index[n] for n in GROUPS["base"]]
        x, y, yaw = (s[0] for s in p.getJointStates(self.body, idx, physicsClientId=self.client))
        return np.array([x, y, math.atan2(math.sin(yaw), math.cos(yaw))])

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and 3x3 rotation of a link frame."""
        state = p.getLinkState(self.body, self.link_index[link], computeForwardKinematics=True,
                               physicsClientId=self.client)
        rot = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.array(state[4]), rot

    def base_from_link(self, link: str) -> np.ndarray:
        """4x4 transform link -> base_link from the current joint states (the robot's own kinematics)."""
        bp, br = self.link_pose("base_link")
        lp, lr = self.link_pose(link)
        out = np.eye(4)
        out[:3, :3] = br.T @ lr
        out[:3, 3] = br.T @ (lp - bp)
        return out

    # --- base ---------------------------------------------------------------------------------------
    def set_base_velocity(self, v: float, w: float) -> None:
        """Command forward speed v (m/s) and turn rate w (rad/s); clipped to the drive's limits."""
        self._cmd = np.array([np.clip(v, -self.limits.v_max, self.limits.v_max),
                              np.clip(w, -self.limits.w_max, self.limits.w_max)])

    def apply_base(self, dt: float) -> None:
        """Called every physics step: ramp towards the command, then drive along the heading."""
        if not self._cmd.any() and not self._vel.any():
            if self._base_idle:
                return  # already told the motors to hold still
            self._base_idle = True
        else:
            self._base_idle = False
        step = np.array([self.limits.a_max, self.limits.alpha_max]) * dt
        self._vel = self._vel + np.clip(self._cmd - self._vel, -step, step)
        yaw = p.getJointState(self.body, self.joint_index["base_yaw"], physicsClientId=self.client)[0]
        v, w = self._vel
        idx = [self.joint_index[n] for n in GROUPS["base"]]
        p.setJointMotorControlArray(self.body, idx, p.VELOCITY_CONTROL,
                                    targetVelocities=[v * math.cos(yaw), v * math.sin(yaw), w],
                                    forces=[800.0, 800.0, 300.0], physicsClientId=self.client)

    @property
    def base_command(self) -> np.ndarray:
        return self._vel.copy()

    # --- head ---------------------------------------------------------------------------------------
    def set_head(self, pan: float, tilt: float) -> None:
        names = GROUPS["head"]
        targets = [float(np.clip(v, *self.joint_limits[n])) for n, v in zip(names, (pan, tilt))]
        p.setJointMotorControlArray(self.body, [self.joint_index[n] for n in names], p.POSITION_CONTROL,
                                    targetPositions=targets, forces=[5.0, 5.0], positionGains=[0.3, 0.3],
                                    physicsClientId=self.client)

    # --- arms ---------------------------------------------------------------------------------------
    def _arm_indices(self, side: str) -> list[int]:
        if side not in ARM_JOINTS:
            raise ValueError(f"unknown arm '{side}'; use 'left' or 'right'")
        return [self.joint_index[n] for n in ARM_JOINTS[side]]

    def set_arm_positions(self, side: str, q: list[float] | np.ndarray) -> None:
        """Position set-points tracked by PyBullet's joint motors (quick use; no PID of ours)."""
        self._arm_mode[side] = "position"
        names = ARM_JOINTS[side]
        q = [float(np.clip(v, *self.joint_limits[n])) for n, v in zip(names, q)]
        p.setJointMotorControlArray(self.body, self._arm_indices(side), p.POSITION_CONTROL, targetPositions=q,
                                    forces=[self.joint_effort[n] for n in names], positionGains=[0.2] * 7,
                                    physicsClientId=self.client)

    def set_arm_torques(self, side: str, tau: list[float] | np.ndarray) -> None:
        """Joint torques (N m), clipped to each joint's effort; applied every step until changed.

        The first call disables the default motors, which otherwise act as a velocity brake.
        """
        if self._arm_mode[side] != "torque":
            p.setJointMotorControlArray(self.body, self._arm_indices(side), p.VELOCITY_CONTROL,
                                        forces=[0.0] * 7, physicsClientId=self.client)
            self._arm_mode[side] = "torque"
        effort = np.array([self.joint_effort[n] for n in ARM_JOINTS[side]])
        self._arm_torque[side] = np.clip(np.asarray(tau, dtype=float), -effort, effort)

    def apply_arm_torques(self) -> None:
        for side, mode in self._arm_mode.items():
            if mode == "torque":
                p.setJointMotorControlArray(self.body, self._arm_indices(side), p.TORQUE_CONTROL,
                                            forces=self._arm_torque[side].tolist(), physicsClientId=self.client)

    def arm_mode(self, side: str) -> str:
        return self._arm_mode[side]

    def arm_dynamics(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """(G(q), M(q)) of one arm from one read of the joint states: the gravity torques (7,) that hold it
        still (PyBullet inverse dynamics at zero velocity and acceleration) and its (7, 7) block of the
        joint-space mass matrix. Both come from the robot's own model (its URDF), not from the world."""
        return self.arms_dynamics((side,))[side]

    def arms_dynamics(self, sides) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """:meth:`arm_dynamics` of several arms from one read and one model evaluation (both arms of the
        240 Hz control loop cost one inverse dynamics and one mass matrix, not two)."""
        q = [s[0] for s in p.getJointStates(self.body, self._movable_indices, physicsClientId=self.client)]
        zeros = [0.0] * len(q)
        tau = np.array(p.calculateInverseDynamics(self.body, q, zeros, zeros, physicsClientId=self.client))
        mass = np.array(p.calculateMassMatrix(self.body, q, physicsClientId=self.client))
        out = {}
        for side in sides:
            idx = self._arm_model_index[side]
            out[side] = (tau[idx], mass[np.ix_(idx, idx)])
        return out

    def gravity_torques(self, side: str) -> np.ndarray:
        """Torques that hold the arm still against gravity at its current pose."""
        return self.arm_dynamics(side)[0]

    def arm_inertia(self, side: str) -> np.ndarray:
        """Diagonal of the arm's joint-space mass matrix, M_ii(q)."""
        return np.diag(self.arm_dynamics(side)[1]).copy()

    # --- grippers -----------------------------------------------------------------------------------
    def set_gripper(self, side: str, opening: float, force: float = 2.0) -> None:
        """Both fingers to ``opening`` rad (open 0.7, closed -0.3), each with at most ``force`` N m."""
        name = GRIPPER_JOINT[side]
        opening = float(np.clip(opening, *self.joint_limits[name]))
        idx = [self.joint_index[name], self.joint_index[MIMIC[name]]]
        p.setJointMotorControlArray(self.body, idx, p.POSITION_CONTROL, targetPositions=[opening, opening],
                                    forces=[force, force], positionGains=[0.3, 0.3], physicsClientId=self.client)
