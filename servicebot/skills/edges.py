"""The course's classic image tools: convolution, Sobel gradients, Canny edges, Hough lines and circles.

* **Convolution** slides a kernel over the image: ``out(v, u) = sum_ij k(i, j) in(v - i, u - j)``; the kernel is
  flipped (correlation is the unflipped version, what ``cv2.filter2D`` computes). Written here in numpy to
  show the operation; OpenCV does the same much faster.
* **Sobel**: correlation with ``[[-1, 0, 1], [-2, 0, 2], [-1, 0, 1]]`` (x) and its transpose (y), a derivative
  across one direction smoothed along the other. Magnitude ``sqrt(gx^2 + gy^2)``, direction ``atan2(gy, gx)``.
* **Canny**: Gaussian smoothing, Sobel gradient, non-maximum suppression (keep a pixel only when its gradient
  magnitude is a maximum across the edge), then double threshold with hysteresis (strong pixels above
  ``high`` are edges, weak ones above ``low`` only when connected to a strong one). ``cv2.Canny``.
* **Hough transform**: every edge pixel votes for all the lines ``rho = u cos(theta) + v sin(theta)`` (or
  circles ``(u - a)^2 + (v - b)^2 = r^2``) through it; peaks of the vote accumulator are the shapes.
  ``cv2.HoughLines`` / ``cv2.HoughLinesP`` / ``cv2.HoughCircles`` (gradient method: each edge pixel votes
  for centres along its gradient direction, then radii are chosen for each centre).

A use in this project: the circular top of a can seen from above, inside the can's segmented region
(:func:`find_circles_in_region`).
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

# Convolution kernels (convolution flips them, so the +1 column ends up on the right): gx > 0 where the
# image gets brighter to the right, gy > 0 where it gets brighter downwards, like cv2.Sobel.
SOBEL_X = np.array([[1.0, 0.0, -1.0], [2.0, 0.0, -2.0], [1.0, 0.0, -1.0]])
SOBEL_Y = SOBEL_X.T


def convolve2d(image: np.ndarray, kernel: np.ndarray, border: str = "reflect") -> np.ndarray:
    """2-D convolution of a single-channel image with an odd-sized kernel; output has the image's shape.

    ``border``: how pixels beyond the edge are invented, ``"reflect"`` (mirror without repeating the edge
    pixel, OpenCV's default BORDER_REFLECT_101), ``"edge"`` (repeat) or ``"zero"``.
    """
    image = np.asarray(image, dtype=float)
    kernel = np.asarray(kernel, dtype=float)
    if image.ndim != 2 or kernel.ndim != 2 or kernel.shape[0] % 2 == 0 or kernel.shape[1] % 2 == 0:
        raise ValueError("convolve2d needs a 2-D image and a 2-D kernel of odd size")
    ky, kx = kernel.shape[0] // 2, kernel.shape[1] // 2
    mode = {"reflect": "reflect", "edge": "edge", "zero": "constant"}[border]
    padded = np.pad(image, ((ky, ky), (kx, kx)), mode=mode)
    windows = np.lib.stride_tricks.sliding_window_view(padded, kernel.shape)
    return np.einsum("ijkl,kl->ij", windows, kernel[::-1, ::-1])


def gaussian_kernel(sigma: float, size: int | None = None) -> np.ndarray:
    """Normalised 2-D Gaussian kernel; default size covers +-3 sigma."""
    if size is None:
        size = 2 * int(np.ceil(3 * sigma)) + 1
    x = np.arange(size) - size // 2
    g = np.exp(-x ** 2 / (2 * sigma ** 2))
    kernel = np.outer(g, g)
    return kernel / kernel.sum()


@dataclass(frozen=True)
class Gradient:
    """Image derivatives: ``gx``, ``gy``, ``magnitude`` and ``direction`` (radians, atan2(gy, gx))."""

    gx: np.ndarray
    gy: np.ndarray

    @property
    def magnitude(self) -> np.ndarray:
        return np.hypot(self.gx, self.gy)

    @property
    def direction(self) -> np.ndarray:
        return np.arctan2(self.gy, self.gx)


def sobel(gray: np.ndarray) -> Gradient:
    """Sobel gradient of a grayscale image by :func:`convolve2d` (x to the right, y down)."""
    return Gradient(convolve2d(gray, SOBEL_X), convolve2d(gray, SOBEL_Y))


def to_gray(image: np.ndarray) -> np.ndarray:
    """BGR (H, W, 3) or gray (H, W) uint8 -> gray uint8."""
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image


def canny(image: np.ndarray, low: float = 50, high: float = 150, blur_sigma: float = 1.0) -> np.ndarray:
    """Canny edges (uint8, 255 on edges) after a Gaussian blur of ``blur_sigma`` pixels (0 skips it)."""
    gray = to_gray(image)
    if blur_sigma > 0:
        gray = cv2.GaussianBlur(gray, (0, 0), blur_sigma)
    return cv2.Canny(gray, low, high, L2gradient=True)


@dataclass(frozen=True)
class Line:
    """A line in normal form ``u cos(theta) + v sin(theta) = rho`` (pixels, radians)."""

    rho: float
    theta: float


@dataclass(frozen=True)
class Segment:
    start: tuple[float, float]
    end: tuple[float, float]

    @property
    def length(self) -> float:
        return float(np.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1]))


@dataclass(frozen=True)
class Circle:
    """Centre (u, v) and radius in pixels."""

    center: tuple[float, float]
    radius: float


def hough_lines(edges: np.ndarray, votes: int = 80, rho_step: float = 1.0,
                theta_step: float = np.pi / 180) -> list[Line]:
    """Lines through at least ``votes`` edge pixels, strongest first (``cv2.HoughLines``)."""
    found = cv2.HoughLines(edges, rho_step, theta_step, votes)
    return [] if found is None else [Line(float(r), float(t)) for r, t in found.reshape(-1, 2)]


def hough_segments(edges: np.ndarray, votes: int = 50, min_length: float = 30, max_gap: float = 5) -> list[Segment]:
    """Line segments by the probabilistic Hough transform (``cv2.HoughLinesP``)."""
    found = cv2.HoughLinesP(edges, 1.0, np.pi / 180, votes, minLineLength=min_length, maxLineGap=max_gap)
    if found is None:
        return []
    return [Segment((float(x1), float(y1)), (float(x2), float(y2))) for x1, y1, x2, y2 in found.reshape(-1, 4)]


def hough_circles(image: np.ndarray, min_radius: int, max_radius: int, min_distance: float | None = None,
                  canny_high: float = 100, accumulator_threshold: float = 20, blur_sigma: float = 1.5,
                  max_circles: int | None = None) -> list[Circle]:
    """Circles with radius in [min_radius, max_radius] pixels, best first (``cv2.HoughCircles``, gradient).

    ``canny_high`` is the upper Canny threshold used inside OpenCV; ``accumulator_threshold`` the votes a
    centre needs (lower finds more, and more false circles).
    """
    gray = to_gray(image)
    if blur_sigma > 0:
        gray = cv2.GaussianBlur(gray, (0, 0), blur_sigma)
    if min_distance is None:
        min_distance = max(2 * min_radius, 1)
    found = cv2.HoughCircles(gray, cv2.HOUGH_GRADIENT, dp=1, minDist=min_distance, param1=canny_high,
                             param2=accumulator_threshold, minRadius=int(min_radius), maxRadius=int(max_radius))
    if found is None:
        return []
    # OpenCV's centres are in pixel-index coordinates; ours put pixel centres at integer + 0.5.
    circles = [Circle((float(u) + 0.5, float(v) + 0.5), float(r)) for u, v, r in found.reshape(-1, 3)]
    return circles if max_circles is None else circles[:max_circles]


def find_circles_in_region(image: np.ndarray, bbox: tuple[int, int, int, int], min_radius: int, max_radius: int,
                           margin: int = 4, **hough_options) -> list[Circle]:
    """Hough circles inside a region's bounding box (x, y, w, h) grown by ``margin``: e.g. a can's round top.

    Restricting the search to the region makes it fast and keeps other round things out; the circles are
    returned in full-image coordinates.
    """
    x, y, w, h = bbox
    rows, cols = image.shape[:2]
    x0, y0 = max(x - margin, 0), max(y - margin, 0)
    x1, y1 = min(x + w + margin, cols), min(y + h + margin, rows)
    crop = np.ascontiguousarray(image[y0:y1, x0:x1])
    circles = hough_circles(crop, min_radius, max_radius, **hough_options)
    return [Circle((c.center[0] + x0, c.center[1] + y0), c.radius) for c in circles]
