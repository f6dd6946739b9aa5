import math

import numpy as np
import pytest

from servicebot.skills.line_extraction import extract_lines, fit_line, split_and_merge


def test_least_squares_normal_form():
    ys = np.linspace(-1, 1, 20)
    rho, theta = fit_line(np.column_stack([np.full(20, 2.0), ys]))
    assert rho == pytest.approx(2.0) and theta == pytest.approx(0.0, abs=1e-12)
    rho, theta = fit_line(np.column_stack([ys, np.full(20, -1.0)]))
    assert rho == pytest.approx(1.0) and theta == pytest.approx(-math.pi / 2)
    xs = np.linspace(0, 2, 10)
    rho, theta = fit_line(np.column_stack([xs, 1 - xs]))  # x + y = 1
    assert rho == pytest.approx(1 / math.sqrt(2)) and theta == pytest.approx(math.pi / 4)


def box_room_scan(x: float, y: float, width: float, height: float, n: int = 720, noise: float = 0.005, seed: int = 0):
    """Full-circle scan from (x, y) heading 0 inside the room [0, width] x [0, height]."""
    angles = np.linspace(-math.pi, math.pi, n, endpoint=False)
    c, s = np.cos(angles), np.sin(angles)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (width - x) / c, np.where(c < 0, -x / c, np.inf))
        ty = np.where(s > 0, (height - y) / s, np.where(s < 0, -y / s, np.inf))
    ranges = np.minimum(tx, ty) + np.random.default_rng(seed).normal(0, noise, n)
    return ranges, angles


def test_split_and_merge_finds_the_four_walls_of_a_box_room():
    ranges, angles = box_room_scan(1.5, 1.0, 4.0, 3.0)
    lines = extract_lines(ranges, angles, d0=0.05, n_min=10, rho_tol=0.1, theta_tol=math.radians(5))
    assert len(lines) == 4
    expected = [(1.5, math.pi), (2.5, 0.0), (1.0, -math.pi / 2), (2.0, math.pi / 2)]
    for rho, theta in expected:
        match = [l for l in lines if abs((l.theta - theta + math.pi) % (2 * math.pi) - math.pi) < math.radians(2)]
        assert len(match) == 1, (rho, theta, lines)
        assert match[0].rho == pytest.approx(rho, abs=0.02)
        assert match[0].length > 1.5


def test_short_runs_and_gaps_do_not_make_lines():
    points = np.column_stack([np.linspace(0, 1, 30), np.zeros(30)])
    points = np.vstack([points, [[5.0, 5.0], [5.1, 5.0]]])  # a far, two-point blob
    lines = split_and_merge(points, d0=0.05, n_min=5)
    assert len(lines) == 1 and lines[0].n_points == 30
    assert split_and_merge(points[:3], n_min=5) == []
