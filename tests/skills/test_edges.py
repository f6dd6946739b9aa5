"""Convolution, Sobel, Canny and Hough on drawn images with known answers."""
import cv2
import numpy as np
import pytest

from servicebot.skills.edges import (canny, convolve2d, find_circles_in_region, gaussian_kernel, hough_circles,
                                     hough_lines, sobel)


def test_convolution_flips_the_kernel_like_filter2d_of_the_flipped_kernel():
    rng = np.random.default_rng(0)
    image = rng.uniform(0, 255, size=(40, 50))
    kernel = rng.normal(size=(3, 5))  # asymmetric: flipping matters
    ours = convolve2d(image, kernel)
    opencv = cv2.filter2D(image, -1, kernel[::-1, ::-1], borderType=cv2.BORDER_REFLECT_101)
    assert ours == pytest.approx(opencv, abs=1e-9)
    assert not np.allclose(ours, cv2.filter2D(image, -1, kernel, borderType=cv2.BORDER_REFLECT_101))


def test_impulse_response_is_the_kernel():
    image = np.zeros((9, 9))
    image[4, 4] = 1.0
    kernel = np.arange(9.0).reshape(3, 3)
    assert convolve2d(image, kernel, border="zero")[3:6, 3:6] == pytest.approx(kernel)


def test_sobel_matches_opencv_and_points_uphill():
    u = np.arange(60.0)
    ramp = np.tile(2.0 * u, (40, 1))  # brighter to the right, slope 2 per pixel
    gradient = sobel(ramp)
    assert gradient.gx[10:30, 10:50] == pytest.approx(8 * 2.0)  # the Sobel kernel's gain is 8
    assert gradient.gy[10:30, 10:50] == pytest.approx(0.0)
    assert gradient.direction[20, 20] == pytest.approx(0.0)
    rng = np.random.default_rng(1)
    image = rng.uniform(0, 255, size=(30, 30))
    assert sobel(image).gx == pytest.approx(cv2.Sobel(image, cv2.CV_64F, 1, 0, ksize=3), abs=1e-9)
    assert sobel(image).gy == pytest.approx(cv2.Sobel(image, cv2.CV_64F, 0, 1, ksize=3), abs=1e-9)


def test_gaussian_kernel_is_normalised_and_symmetric():
    kernel = gaussian_kernel(1.5)
    assert kernel.shape == (11, 11) and kernel.sum() == pytest.approx(1.0)
    assert kernel == pytest.approx(kernel.T) and kernel[5, 5] == kernel.max()


def test_canny_edges_on_a_rectangle_border():
    image = np.zeros((100, 120), dtype=np.uint8)
    image[30:70, 40:90] = 200
    edges = canny(image) > 0
    assert edges[30:70, 38:42].any(axis=1).all()  # the left side is an edge along its length
    assert not edges[45:55, 55:75].any()  # no edges inside the flat region
    assert not edges[:20].any()


def test_hough_finds_a_drawn_circle():
    image = np.full((240, 320), 40, dtype=np.uint8)
    cv2.circle(image, (180, 110), 35, 220, thickness=-1)
    cv2.circle(image, (60, 60), 12, 220, thickness=-1)  # a smaller one outside the radius range
    circles = hough_circles(image, min_radius=25, max_radius=50)
    assert circles
    best = circles[0]
    # cv2.circle centres on pixel (180, 110), whose centre is at (180.5, 110.5) in our convention.
    assert best.center == pytest.approx((180.5, 110.5), abs=1.5)
    assert best.radius == pytest.approx(35, abs=2)
    assert all(abs(c.center[0] - 60.5) > 10 for c in circles)


def test_circle_search_restricted_to_a_region():
    image = np.full((240, 320), 40, dtype=np.uint8)
    cv2.circle(image, (80, 120), 20, 220, thickness=-1)
    cv2.circle(image, (240, 120), 20, 220, thickness=-1)
    found = find_circles_in_region(image, (210, 90, 60, 60), 15, 25)
    assert len(found) >= 1
    assert found[0].center == pytest.approx((240.5, 120.5), abs=1.5)
    assert all(c.center[0] > 200 for c in found)


def test_hough_finds_a_drawn_line():
    image = np.zeros((200, 200), dtype=np.uint8)
    cv2.line(image, (20, 150), (180, 150), 255, 1)  # horizontal: theta = pi/2, rho = 150
    lines = hough_lines(image, votes=100)
    assert lines
    assert lines[0].theta == pytest.approx(np.pi / 2, abs=0.02)
    assert lines[0].rho == pytest.approx(150, abs=1.0)


def test_hough_segments_of_a_drawn_segment():
    from servicebot.skills.edges import hough_segments

    image = np.zeros((200, 200), dtype=np.uint8)
    cv2.line(image, (30, 40), (170, 110), 255, 1)
    segments = hough_segments(image, votes=30, min_length=60, max_gap=3)
    assert segments
    longest = max(segments, key=lambda s: s.length)
    assert longest.length == pytest.approx(np.hypot(140, 70), rel=0.1)
    slope = (longest.end[1] - longest.start[1]) / (longest.end[0] - longest.start[0])
    assert slope == pytest.approx(0.5, abs=0.03)
