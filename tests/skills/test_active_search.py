"""The active search planner: coverage of a surface and of the full circle, ordering, stop conditions."""
import math

import numpy as np
import pytest

from servicebot.skills.active_search import (ActiveSearch, SearchStep, look_at_pixel, pan_sweep, plan_search,
                                             surface_tilts, tilt_to_see)
from servicebot.skills.camera import CameraIntrinsics

K = CameraIntrinsics.from_fov(640, 480, math.radians(60))
HFOV, VFOV = math.radians(60), K.vertical_fov
CAMERA_H, DESK_H = 1.4, 0.75


def wrap(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi


def seen_by(step: SearchStep, bearing: float, depression: float, margin: float = 0.0) -> bool:
    """Whether a point at ``bearing`` (from the start heading) and ``depression`` (tilt to centre it) is
    inside the view of ``step`` (shrunk by ``margin`` radians), to first order."""
    return (abs(wrap(bearing - step.base_yaw - step.pan)) <= HFOV / 2 - margin
            and abs(depression - step.tilt) <= VFOV / 2 - margin)


def test_tilt_to_see_geometry():
    assert tilt_to_see(1.4, 0.75, 0.65) == pytest.approx(-math.pi / 4)
    assert tilt_to_see(1.0, 1.0, 2.0) == 0.0


def test_one_tilt_when_the_surface_fits_and_several_when_it_does_not():
    one = surface_tilts(CAMERA_H, DESK_H, 0.8, 1.5, VFOV)
    assert len(one) == 1
    several = surface_tilts(CAMERA_H, DESK_H, 0.3, 3.0, VFOV)
    assert len(several) >= 2
    # Together the views cover every distance from near to far.
    for distance in np.linspace(0.3, 3.0, 50):
        needed = tilt_to_see(CAMERA_H, DESK_H, distance)
        assert any(abs(needed - t) <= VFOV / 2 for t in several), distance
    assert all(-1.2 <= t <= 1.0 for t in several)


def test_pan_sweep_starts_in_the_centre_and_stays_within_limits():
    pans = pan_sweep(HFOV, (-1.0, 1.0), overlap=0.15)
    assert pans[0] == 0.0
    step = HFOV * 0.85
    assert -1.0 <= min(pans) <= -1.0 + 0.25 * step and 1.0 - 0.25 * step <= max(pans) <= 1.0
    assert pan_sweep(HFOV, (-1.2, 1.2))[-2:] == [1.2, -1.2]  # clipped to the limits when that adds ground
    assert [abs(p) for p in pans] == sorted(abs(p) for p in pans)  # centre outwards
    ordered = sorted(pans)
    assert max(np.diff(ordered)) <= HFOV * 0.85 + 1e-9  # neighbouring views overlap


def test_plan_covers_every_bearing_on_the_surface_band():
    search = ActiveSearch.for_surface(CAMERA_H, DESK_H, 0.6, 1.5, HFOV, VFOV)
    total_turn = sum(s.base_turn for s in search.steps)
    assert total_turn < 2 * math.pi
    for bearing in np.linspace(-math.pi, math.pi, 181):
        for distance in (0.6, 1.0, 1.5):
            depression = tilt_to_see(CAMERA_H, DESK_H, distance)
            assert any(seen_by(s, bearing, depression) for s in search.steps), (bearing, distance)


def test_surface_only_search_does_not_turn_the_base():
    search = ActiveSearch.for_surface(CAMERA_H, DESK_H, 0.6, 1.5, HFOV, VFOV, turn_base=False)
    assert all(s.base_turn == 0 and s.base_yaw == 0 for s in search.steps)
    assert len(search.steps) == len(pan_sweep(HFOV, (-1.0, 1.0)))


def test_stops_when_found_and_when_exhausted():
    search = ActiveSearch([SearchStep(0.0, -0.8), SearchStep(0.5, -0.8), SearchStep(-0.5, -0.8)])
    assert search.next_step() == SearchStep(0.0, -0.8)
    assert search.next_step(seen=False) == SearchStep(0.5, -0.8)
    assert search.next_step(seen=True) is None
    assert search.status == "found" and search.views_taken == 2
    assert search.next_step() is None

    search = ActiveSearch([SearchStep(0.0, -0.8)])
    assert search.next_step() is not None
    assert search.next_step(seen=False) is None and search.status == "exhausted"


def test_driving_the_search_finds_an_object_behind_the_robot():
    """A simulated loop: the object is 'seen' when it falls inside the view's centre region."""
    bearing, depression = math.radians(170), tilt_to_see(CAMERA_H, DESK_H, 1.0)
    search = ActiveSearch.for_surface(CAMERA_H, DESK_H, 0.6, 1.5, HFOV, VFOV)
    step, seen, yaw = search.next_step(), False, 0.0
    while step is not None:
        yaw += step.base_turn
        assert yaw == pytest.approx(step.base_yaw)
        seen = seen_by(step, bearing, depression, margin=0.05)
        step = search.next_step(seen)
    assert search.status == "found"
    assert abs(wrap(bearing - yaw)) < math.pi / 2
    assert search.views_taken < len(search.steps)


def test_base_turn_is_carried_by_the_first_view_after_each_sweep():
    steps = plan_search([-0.9, -0.6], [0.0, 0.8], base_turn=2.0, max_base_turns=1)
    assert [s.base_turn for s in steps] == [0, 0, 0, 0, 2.0, 0, 0, 0]
    assert [s.tilt for s in steps[:4]] == [-0.9, -0.6, -0.6, -0.9]  # columns alternate: no swinging back


def test_look_at_pixel_centres_the_target():
    assert look_at_pixel(0.2, -0.8, K.cx, K.cy, K.fx, K.fy, K.cx, K.cy) == (0.2, -0.8)
    pan, tilt = look_at_pixel(0.0, -0.8, K.cx + K.fx, K.cy + K.fy, K.fx, K.fy, K.cx, K.cy)
    assert pan == pytest.approx(-math.pi / 4) and tilt == pytest.approx(-0.8 - math.pi / 4)
