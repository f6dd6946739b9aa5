"""IK benchmark: our Newton-Raphson solver against PyBullet's calculateInverseKinematics, same targets.

Targets are 6-DoF poses of la_grip_centre in base_link: forward kinematics of joint vectors drawn
uniformly within the joint limits (seeded), so every target is reachable. Both solvers start from the
same seed (the middle of the joint ranges). Success means the answer is within the limits and its forward
kinematics is within 1 mm and 0.01 rad of the target, both checked by our FK on the same URDF.
Times are wall-clock per query (median), measured in the same run.
"""
from __future__ import annotations

import time

import numpy as np

from servicebot.skills.inverse_kinematics import NewtonRaphsonIK
from servicebot.skills.kinematics import arm_chain, load_robot, rotation_error

POSITION_TOLERANCE = 1e-3   # m
ORIENTATION_TOLERANCE = 0.01  # rad


def _check(chain, q, target) -> bool:
    if not chain.within_limits(q, 1e-9):
        return False
    pose = chain.fk(q)
    return (np.linalg.norm(pose[:3, 3] - target[:3, 3]) <= POSITION_TOLERANCE
            and np.linalg.norm(rotation_error(target[:3, :3], pose[:3, :3])) <= ORIENTATION_TOLERANCE)


def run(quick: bool = False, seed: int = 0) -> dict:
    """The figures of issue 4, exactly: targets, success_rate, median_ms, pybullet_success_rate, pybullet_median_ms."""
    figures = run_details(quick, seed)
    return {key: figures[key] for key in
            ("targets", "success_rate", "median_ms", "pybullet_success_rate", "pybullet_median_ms")}


def run_details(quick: bool = False, seed: int = 0) -> dict:
    """``run`` plus tail times, iterations, the success ratio and the FK agreement with PyBullet."""
    from servicebot.sim.pybullet_ik import PyBulletIK

    count = 50 if quick else 1000
    tree = load_robot()
    chain = arm_chain(tree, "left")
    rng = np.random.default_rng(seed)
    targets = [chain.fk(chain.random_configuration(rng)) for _ in range(count)]
    solver = NewtonRaphsonIK(chain, seed=seed)
    start = (chain.lower + chain.upper) / 2

    ours_ok, ours_ms, iterations = 0, [], []
    for target in targets:
        t0 = time.perf_counter()
        result = solver.solve(target, seed=start)
        ours_ms.append((time.perf_counter() - t0) * 1e3)
        iterations.append(result.iterations)
        ok = _check(chain, result.q, target)
        if ok != result.success:
            raise AssertionError("IK reported success inconsistent with an independent FK check")
        ours_ok += ok

    pb_ok, pb_ms, fk_gap = 0, [], 0.0
    with PyBulletIK("la_grip_centre", chain.joint_names) as baseline:
        fk_gap = float(np.abs(baseline.tip_pose(start) - chain.fk(start)).max())
        for target in targets:
            t0 = time.perf_counter()
            answer = baseline.solve(target, start)
            pb_ms.append((time.perf_counter() - t0) * 1e3)
            pb_ok += _check(chain, answer.q, target)

    return {
        "targets": count,
        "success_rate": ours_ok / count,
        "median_ms": float(np.median(ours_ms)),
        "pybullet_success_rate": pb_ok / count,
        "pybullet_median_ms": float(np.median(pb_ms)),
        "p95_ms": float(np.percentile(ours_ms, 95)),
        "max_ms": float(np.max(ours_ms)),
        "median_iterations": float(np.median(iterations)),
        "success_ratio_vs_pybullet": (ours_ok / max(pb_ok, 1)),
        "fk_agreement_with_pybullet": fk_gap,
    }


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run_details(quick="--quick" in sys.argv)))
