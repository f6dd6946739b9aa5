"""PID benchmark: per-joint step responses of the arm joints in PyBullet under gravity, and on a numpy model.

Simulator (``run``). The robot stands at home; both arms are brought to the course's prepare pose by the
controller, then every arm joint in turn gets a set-point step of +0.2 rad (the others hold) for 3 s at
240 Hz: overshoot, settling time (2 % band, at least 2 mm... 0.002 rad), steady-state error (mean |e| over
the last 0.5 s) and the largest motion the step caused in the other joints of that arm. Ours is the
computed-torque PID of servicebot.skills.arm_control (what the manipulation behaviours run); the baseline
in the same run is the per-joint torque PID below (gains file, G(q), M_ii caps) in the same simulator.

Numpy model (``numpy_model``), kept for comparison: per-joint step response of the arm joints on a numpy
model of each joint's load.

Plant. For every arm joint, everything beyond it turns as one rigid body about its axis (the other joints
held): the inertia and gravity torque come from the URDF's masses (servicebot.skills.joint_load), plus the
URDF's joint damping and the effort limit, integrated at 240 Hz by semi-implicit Euler like PyBullet.
The coupled dynamics of the whole arm (and contacts) need the simulator; ``step_response`` in
servicebot.skills.pid runs on any plant with ``q``, ``qd`` and ``step(tau, dt)``.

Test. From the course's prepare pose, each joint steps +0.2 rad with the gains of
assets/robot/pid_gains.yaml, gravity feed-forward G(q) (what the simulator's inverse dynamics gives) and
the joint's inertia M_ii(q) for the stability caps (what the simulator's mass matrix gives).
Baselines in the same run: the same PID without the gravity feed-forward (the integral alone fights
gravity), and without the inertia (the file's safe fallback gains). A sweep over random arm poses (the hanging pose among them, where la_3 carries 50 times less
inertia than in the prepare pose) reports how many joint/pose cases meet the targets with the fixed gains
and with the inertia-aware caps of JointPID (the caller passes M_ii(q)).

Targets (issue 4): overshoot <= 10 %, settling <= 1 s, steady-state error <= 0.005 rad. A settling time
of null means the joint had not settled by the end of the 3 s run.

``write_gains()`` regenerates the YAML from the design rule (run ``python bench/pid.py --write-gains``).
"""
from __future__ import annotations

import numpy as np

from servicebot.skills.joint_load import rigid_joint_load
from servicebot.skills.kinematics import GROUPS, arm_chain, load_robot
from servicebot.skills.pid import DEFAULT_GAINS, JointPID, PendulumJoint, design_gains, load_gains, step_response

DT = 1.0 / 240.0
STEP = 0.2                     # rad
DURATION = 3.0                 # s
DESIGN_POSE = [-0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 0.0]   # course prepare pose (left arm)
BANDWIDTH = 25.0               # rad/s, closed-loop poles of the PD at the design pose
TARGETS = {"overshoot": 0.10, "settling_time_s": 1.0, "steady_state_error_rad": 0.005}


def _plant(tree, joint: str, q: dict) -> tuple[PendulumJoint, object]:
    load = rigid_joint_load(tree, joint, q)
    plant = PendulumJoint(load.inertia, load.damping, q=q[joint], gravity_function=load.gravity_torque)
    return plant, load


def _one(tree, gains, joint: str, q: dict, feedforward: bool, inertia_aware: bool = False) -> dict:
    plant, load = _plant(tree, joint, q)
    controller = JointPID([joint], gains, [load.effort], DT)
    target = q[joint] + STEP
    response = step_response(controller, plant, target, DURATION,
                             feedforward=load.gravity_torque if feedforward else None,
                             inertia=[load.inertia] if inertia_aware else None)
    return {"overshoot": response.overshoot, "settling_time_s": response.settling_time,
            "steady_state_error_rad": response.steady_state_error, "max_torque_nm": response.max_torque}


def _meets(result: dict) -> bool:
    return all(result[k] <= v for k, v in TARGETS.items())


def _design_inertias(tree, side: str = "left") -> tuple[np.ndarray, np.ndarray]:
    """Per arm joint: a heavy inertia to design for (the prepare pose or the 95th percentile over random
    poses, whichever is larger) and the lightest one seen (random poses and the hanging pose)."""
    chain = arm_chain(tree, side)
    names = chain.joint_names
    rng = np.random.default_rng(0)
    samples = [[rigid_joint_load(tree, n, dict(zip(names, q))).inertia for n in names]
               for q in [np.zeros(chain.n), np.array(DESIGN_POSE)] + [chain.random_configuration(rng) for _ in range(300)]]
    samples = np.array(samples)
    return np.maximum(samples[1], np.percentile(samples, 95, axis=0)), samples.min(axis=0)


def write_gains(path=DEFAULT_GAINS) -> None:
    tree = load_robot()
    design, light = _design_inertias(tree)
    chain = arm_chain(tree, "left")
    lines = ["# PID gains per joint: tau = G(q) + Kp e + Ki sum(e) dt + Kd de/dt, |Ki sum(e) dt| <= i_limit (N m).",
             "# Generated by `python bench/pid.py --write-gains` from the URDF's masses: PD poles at -25 rad/s",
             "# (critical damping) for a heavy load of each joint (the prepare pose or the 95th percentile of random",
             "# poses); Ki = Kp omega / 10 (integrating near the set point only); i_limit half the joint effort.",
             "# min_inertia / design_inertia: the lightest load and the design load (kg m^2). JointPID caps Kp, Kd",
             "# for the inertia the caller passes (M_ii(q)) to stay stable at the 240 Hz step, or, without it, falls",
             "# back to gains stable at min_inertia and damped at design_inertia. Right arm = left arm (mirror).",
             f"control_period_s: {DT:.6f}", "joints:"]
    arm = {}
    for i, name in enumerate(chain.joint_names):
        joint = tree.joints[name]
        g = design_gains(design[i], DT, BANDWIDTH, damping=joint.damping, i_limit=0.5 * joint.effort)
        arm[i + 1] = (g, light[i])
    for prefix in ("la", "ra"):
        for i, (g, m) in arm.items():
            lines.append(f"  {prefix}_{i}: {{kp: {g.kp:.4g}, ki: {g.ki:.4g}, kd: {g.kd:.4g}, i_limit: {g.i_limit:.4g}, "
                         f"min_inertia: {m:.4g}, design_inertia: {design[i - 1]:.4g}}}")
    for name in GROUPS["head"]:
        load = rigid_joint_load(tree, name, {})
        g = design_gains(load.inertia, DT, 20.0, damping=tree.joints[name].damping, i_limit=0.5 * tree.joints[name].effort)
        lines.append(f"  {name}: {{kp: {g.kp:.4g}, ki: {g.ki:.4g}, kd: {g.kd:.4g}, i_limit: {g.i_limit:.4g}, "
                     f"min_inertia: {load.inertia:.4g}, design_inertia: {load.inertia:.4g}}}")
    path.write_text("\n".join(lines) + "\n")


def numpy_model(quick: bool = False) -> dict:
    """Step responses on the numpy rigid-joint model (the comparison for the simulator runs)."""
    tree = load_robot()
    gains = load_gains()
    design, _ = _design_inertias(tree)
    out: dict = {"step_rad": STEP, "control_hz": round(1 / DT), "targets": TARGETS}
    per_joint, baseline, fixed = {}, {}, {}
    for side in ("left", "right"):
        chain = arm_chain(tree, side)
        pose = dict(zip(chain.joint_names, DESIGN_POSE))
        for name in chain.joint_names:
            per_joint[name] = _one(tree, gains, name, pose, feedforward=True, inertia_aware=True)
            baseline[name] = _one(tree, gains, name, pose, feedforward=False, inertia_aware=True)
            fixed[name] = _one(tree, gains, name, pose, feedforward=True, inertia_aware=False)
    out["joints"] = per_joint
    out["all_joints_meet_targets"] = all(_meets(r) for r in per_joint.values())
    out["worst_overshoot"] = max(r["overshoot"] for r in per_joint.values())
    out["worst_settling_time_s"] = max(r["settling_time_s"] for r in per_joint.values())
    out["worst_steady_state_error_rad"] = max(r["steady_state_error_rad"] for r in per_joint.values())
    out["baseline_no_gravity_ff"] = {
        "meets_targets": sum(_meets(r) for r in baseline.values()),
        "worst_settling_time_s": max(r["settling_time_s"] for r in baseline.values()),
        "worst_steady_state_error_rad": max(r["steady_state_error_rad"] for r in baseline.values()),
        "worst_overshoot": max(r["overshoot"] for r in baseline.values()),
    }
    out["fallback_without_inertia"] = {
        "meets_targets": sum(_meets(r) for r in fixed.values()),
        "worst_overshoot": max(r["overshoot"] for r in fixed.values()),
        "worst_settling_time_s": max(r["settling_time_s"] for r in fixed.values()),
    }
    # Robustness over random poses of the left arm (the inertia beyond a joint changes with the pose).
    chain = arm_chain(tree, "left")
    rng = np.random.default_rng(1)
    poses = 5 if quick else 40
    fixed_ok = aware_ok = cases = 0
    for k in range(poses):
        q = np.zeros(chain.n) if k == 0 else chain.random_configuration(rng, margin=STEP + 0.05)
        pose = dict(zip(chain.joint_names, q))
        for i, name in enumerate(chain.joint_names):
            cases += 1
            fixed_ok += _meets(_one(tree, gains, name, pose, feedforward=True))
            aware_ok += _meets(_one(tree, gains, name, pose, feedforward=True, inertia_aware=True))
    out["random_poses"] = {"cases": cases, "fallback_without_inertia_meet_targets": fixed_ok / cases,
                           "inertia_aware_meet_targets": aware_ok / cases}
    out["joint_count"] = len(per_joint)
    return _json_safe(out)


# ------------------------------------------------------------------------------------------ simulator
SIM_SETTLE = 1.0      # s at the prepare pose before each step


def _sim_steps(controller: str, sides, duration: float) -> dict:
    """Step every arm joint by STEP from the prepare pose in PyBullet under gravity.

    ``controller``: "computed_torque" (servicebot.skills.arm_control with the full mass matrix, G(q) and
    damping cancellation: what the behaviours use) or "joint_pid" (JointPID in torque units with the gains
    file, G(q) feed-forward and M_ii(q) caps: the per-joint design of the numpy model).
    """
    from dataclasses import replace

    from servicebot.house import load_house
    from servicebot.robot_spec import ARM_JOINTS, PREPARE_POSE
    from servicebot.sim.interface import RobotInterface
    from servicebot.sim.world import SimWorld
    from servicebot.skills.arm_control import ArmController, ComputedTorqueGains

    house = load_house()
    house = replace(house, start=house.location("home").pose)
    world = SimWorld(house, seed=0)
    try:
        robot = RobotInterface(world)
        tree = load_robot()
        gains = load_gains()
        ctrls = {}
        for side in sides:
            chain = arm_chain(tree, side)
            damping = [tree.joints[n].damping for n in ARM_JOINTS[side]]
            ctrls[side] = ArmController(ARM_JOINTS[side], chain.effort, DT, gains=gains,
                                        computed=ComputedTorqueGains.from_yaml(), damping=damping)
        log: dict = {}

        def hook(dt):
            state = robot.joints
            index = {n: i for i, n in enumerate(state.names)}
            for side, ctrl in ctrls.items():
                idx = [index[n] for n in ARM_JOINTS[side]]
                q, qd = state.position[idx], state.velocity[idx]
                if controller == "computed_torque":
                    gravity, mass = robot.arm_dynamics(side)
                    tau = ctrl.update(world.time, q, qd, gravity, mass)
                else:
                    tau = ctrl.update(world.time, q, qd, robot.gravity_torques(side), robot.arm_inertia(side))
                robot.arm_torques(side, tau)
                log.setdefault(side, []).append(q.copy())

        from servicebot.skills.trajectory import plan_joint_trajectory

        joints = robot.joints.as_dict()
        for side, ctrl in ctrls.items():
            rest = [joints[n] for n in ARM_JOINTS[side]]
            ctrl.follow(plan_joint_trajectory(rest, PREPARE_POSE[side], 1.0, 2.0), world.time)
        robot.on_physics_step(hook)
        world.step(seconds=2.5)
        out = {}
        for side in sides:
            for j, name in enumerate(ARM_JOINTS[side]):
                base = np.array(PREPARE_POSE[side], dtype=float)
                for s2, ctrl in ctrls.items():
                    ctrl.hold(PREPARE_POSE[s2])
                world.step(seconds=SIM_SETTLE)
                target = base.copy()
                target[j] += STEP
                log.clear()
                ctrls[side].hold(target)
                world.step(seconds=duration)
                q = np.array(log[side])
                error = target[j] - q[:, j]
                times = np.arange(1, len(q) + 1) * DT
                band = max(0.02 * STEP, 0.002)
                outside = np.nonzero(np.abs(error) > band)[0]
                settling = 0.0 if len(outside) == 0 else float(times[min(outside[-1] + 1, len(q) - 1)])
                if len(outside) and outside[-1] == len(q) - 1:
                    settling = float("inf")
                others = np.delete(q - base, j, axis=1)
                out[name] = {"overshoot": max(0.0, float(np.max(-error))) / STEP, "settling_time_s": settling,
                             "steady_state_error_rad": float(np.mean(np.abs(error[times >= times[-1] - 0.5]))),
                             "max_coupling_rad": float(np.max(np.abs(others)))}
        return out
    finally:
        world.close()


def _summary(per_joint: dict) -> dict:
    finite = [r["settling_time_s"] for r in per_joint.values()]
    return {"joint_count": len(per_joint), "meet_targets": sum(_meets(r) for r in per_joint.values()),
            "worst_overshoot": max(r["overshoot"] for r in per_joint.values()),
            "worst_settling_time_s": max(finite),
            "worst_steady_state_error_rad": max(r["steady_state_error_rad"] for r in per_joint.values())}


def run(quick: bool = False) -> dict:
    """PyBullet step responses of every arm joint (ours, and the per-joint torque PID as the baseline), and
    the numpy model's figures for comparison."""
    sides = ("left",) if quick else ("left", "right")
    duration = 1.5 if quick else 3.0
    ours = _sim_steps("computed_torque", sides, duration)
    out: dict = {"step_rad": STEP, "control_hz": round(1 / DT), "targets": TARGETS, "simulator": {
        "controller": "computed-torque PID: tau = G(q) + M(q) (qdd_d + PID) + B qd (servicebot.skills.arm_control)",
        "joints": ours, **_summary(ours), "all_joints_meet_targets": all(_meets(r) for r in ours.values())}}
    if not quick:
        baseline = _sim_steps("joint_pid", sides, duration)
        out["simulator_baseline_joint_pid"] = {
            "controller": "per-joint torque PID, gains file, G(q) feed-forward, M_ii(q) caps (servicebot.skills.pid)",
            **_summary(baseline)}
    model = numpy_model(quick=True)
    out["numpy_model"] = {k: model[k] for k in ("all_joints_meet_targets", "worst_overshoot", "worst_settling_time_s",
                                                 "worst_steady_state_error_rad")}
    return _json_safe(out)


def _json_safe(value):
    """Infinity (never settled within the run) becomes null so the output is strict JSON."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, (np.floating,)):
        return _json_safe(float(value))
    return value


if __name__ == "__main__":
    import json
    import sys

    if "--write-gains" in sys.argv:
        write_gains()
        print(f"wrote {DEFAULT_GAINS}")
    else:
        print(json.dumps(run(quick="--quick" in sys.argv), indent=1))
