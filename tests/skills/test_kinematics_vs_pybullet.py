"""Our URDF forward kinematics agrees with PyBullet's on the same file (an independent implementation)."""
from __future__ import annotations

import numpy as np
import pytest

from servicebot.skills.kinematics import load_robot

pytestmark = pytest.mark.sim


@pytest.mark.parametrize("tip, joints", [
    ("la_grip_centre", [f"la_{i}" for i in range(1, 8)]),
    ("ra_grip_centre", [f"ra_{i}" for i in range(1, 8)]),
    ("camera_optical_frame", ["head_pan", "head_tilt"]),
])
def test_fk_matches_pybullet(tip, joints):
    from servicebot.sim.pybullet_ik import PyBulletIK

    tree = load_robot()
    chain = tree.chain("base_link", tip)
    assert chain.joint_names == joints
    rng = np.random.default_rng(4)
    with PyBulletIK(tip, joints) as bullet:
        for _ in range(20):
            q = chain.random_configuration(rng)
            np.testing.assert_allclose(bullet.tip_pose(q), chain.fk(q), atol=1e-6)


def test_pybullet_ik_baseline_solves_an_easy_target():
    from servicebot.sim.pybullet_ik import PyBulletIK

    chain = load_robot().chain("base_link", "la_grip_centre")
    start = (chain.lower + chain.upper) / 2
    target = chain.fk(start + 0.05)
    with PyBulletIK("la_grip_centre", chain.joint_names) as bullet:
        answer = bullet.solve(target, start)
    assert answer.position_error < 1e-3 and answer.orientation_error < 1e-2
