"""Head look-at: the optical axis passes through the point; limits are reported."""
from __future__ import annotations

import math

import numpy as np
import pytest

from servicebot.skills.head_control import HeadController
from servicebot.skills.kinematics import load_robot


@pytest.fixture(scope="module")
def tree():
    return load_robot()


@pytest.fixture(scope="module")
def head(tree):
    return HeadController(tree)


@pytest.mark.parametrize("point", [(1.0, 0.0, 0.85), (0.8, 0.5, 0.7), (2.0, -1.0, 1.5), (-1.0, 0.3, 1.0),
                                   (0.6, -0.2, 0.0)])
def test_optical_axis_hits_the_point(tree, head, point):
    cmd = head.look_at(point)
    assert cmd.within_limits and cmd.reason == ""
    cam = tree.fk("camera_optical_frame", {"head_pan": cmd.pan, "head_tilt": cmd.tilt})
    to_point = np.asarray(point) - cam[:3, 3]
    direction = to_point / np.linalg.norm(to_point)
    assert math.acos(np.clip(cam[:3, 2] @ direction, -1, 1)) < 1e-6    # optical z points at it
    assert cmd.aim_error < 1e-6


def test_known_answer_straight_ahead(head):
    # A point level with the camera's optical axis at zero tilt: (x, 0, 1.425) -> pan 0, tilt 0.
    cmd = head.look_at((2.0, 0.0, 1.425))
    assert cmd.pan == pytest.approx(0.0, abs=1e-9) and cmd.tilt == pytest.approx(0.0, abs=1e-9)
    # Looking down at the desk in front tilts down (negative), as the course's -0.9 .. -1.0 rad.
    down = head.look_at((0.5, 0.0, 0.75))
    assert -1.2 < down.tilt < -0.7
    # The closed form alone is already exact for this geometry.
    pan, tilt = head.closed_form((0.5, 0.0, 0.75))
    assert tilt == pytest.approx(down.tilt, abs=1e-9)


def test_point_beyond_tilt_limit_is_clamped_and_reported(head):
    cmd = head.look_at((0.25, 0.0, 0.2))      # almost under the camera: needs tilt below -1.2
    assert not cmd.within_limits
    assert cmd.tilt == pytest.approx(-1.2)
    assert cmd.aim_error > 0.05
    assert "outside the head limits" in cmd.reason
