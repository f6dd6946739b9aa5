"""Monte Carlo localization: the course's particle filter on the occupancy grid.

Each particle is a pose hypothesis (x, y, theta). One cycle:

1. **Predict** - move every particle by the odometry increment (dx, dy, dtheta), measured in the robot
   frame, rotated into the particle's own heading, plus Gaussian noise that grows with the motion.
2. **Weigh** - simulate the laser for every particle by ray casting on the map (a subset of the beams),
   compare with the real scan: ``delta`` = mean absolute range difference, similarity
   ``s = exp(-delta^2 / sigma^2)``, normalised into weights.
3. **Resample** - low-variance (systematic) resampling: one random offset, N evenly spaced pointers into
   the cumulative weights; then a little Gaussian noise so copies of one particle spread out again.

The estimate is the weighted mean (circular mean for theta) and covariance. Global localization starts
from particles spread uniformly over the free cells (more of them than for tracking; the first resampling
brings the set back to ``n_particles``). A kidnapped robot shows up as a scan no particle explains: when
the best particle's ``delta`` stays above ``kidnap_delta`` for ``kidnap_updates`` updates, the filter
re-initialises uniformly and localizes globally again. Only beams that reach *past* the map's walls count
for that test (``kidnap_through_delta``): a box the map does not know in front of the robot shortens many
beams, and must not make a well-placed robot believe it was carried off.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from servicebot.skills.costmap import free_mask
from servicebot.skills.gridmap import GridMap
from servicebot.skills.pose import PoseEstimate, wrap_angle
from servicebot.skills.raycast import RayCaster


@numba.njit(cache=True)
def mean_capped_error(simulated: np.ndarray, measured: np.ndarray, cap: float) -> np.ndarray:
    """delta per particle: mean over beams of min(|simulated - measured|, cap); simulated is (P, B).

    One compiled pass instead of four numpy passes over the (P, B) array (it runs every update).
    """
    particles, beams = simulated.shape
    delta = np.empty(particles)
    for p in range(particles):
        total = 0.0
        for b in range(beams):
            total += min(abs(simulated[p, b] - measured[b]), cap)
        delta[p] = total / beams
    return delta


@dataclass
class ParticleFilterConfig:
    n_particles: int = 1000
    n_global: int = 20000  # particles for a uniform (global) start
    beams: int = 60  # beams used per particle (evenly chosen from the scan)
    sigma: float = 0.1  # m, width of the similarity exp(-delta^2 / sigma^2)
    max_beam_error: float = 1.0  # m, cap per beam so an unmapped obstacle cannot veto a good particle
    motion_noise: tuple[float, float, float, float] = (0.05, 0.02, 0.05, 0.02)  # a1..a4, odometry model
    resample_noise: tuple[float, float, float] = (0.01, 0.01, 0.01)  # m, m, rad after resampling
    kidnap_delta: float = 0.25  # m: best particle's mean beam error that means "lost"
    #: m: ... and its mean *see-through* error (beams reaching past the wall the map puts there) too. An
    #: obstacle the map does not know only shortens beams, however much of the scan it fills; a wrong pose
    #: also makes beams pass where the map has walls.
    kidnap_through_delta: float = 0.08
    kidnap_updates: int = 3
    sensor_offset: float = 0.17  # laser ahead of the base centre, m
    max_range: float = 10.0


class ParticleFilter:
    """``predict(odometry_delta)`` and ``update(ranges)``; ``estimate()`` gives a PoseEstimate."""

    def __init__(self, grid: GridMap, scan_angles: np.ndarray, config: ParticleFilterConfig | None = None,
                 rng: np.random.Generator | int | None = None):
        self.config = config or ParticleFilterConfig()
        self.grid = grid
        self.rng = np.random.default_rng(rng)
        self.caster = RayCaster(grid, self.config.max_range)
        scan_angles = np.asarray(scan_angles, dtype=float)
        count = min(self.config.beams, len(scan_angles))
        self.beam_index = np.round(np.linspace(0, len(scan_angles) - 1, count)).astype(int)
        self.beam_angles = scan_angles[self.beam_index]
        self.n_scan = len(scan_angles)
        self._free_cells = np.argwhere(free_mask(grid))
        self.particles = np.zeros((0, 3))
        self.weights = np.zeros(0)
        self.best_delta = math.inf
        self.best_through_delta = math.nan  # computed when best_delta is high (the kidnap test)
        self.kidnapped = False  # set on the update that detected a kidnapping
        self._lost_count = 0
        mean_capped_error(np.zeros((1, 1)), np.zeros(1), 1.0)  # compile or load now, not in the first update

    # --- initialisation ---------------------------------------------------------------------------
    def init_uniform(self, count: int | None = None) -> None:
        """Global localization: particles uniform over the free cells, uniform heading."""
        count = count or self.config.n_global
        cells = self._free_cells[self.rng.integers(0, len(self._free_cells), count)]
        xy = self.grid.cell_to_world(cells) + self.rng.uniform(-0.5, 0.5, (count, 2)) * self.grid.resolution
        self.particles = np.column_stack([xy, self.rng.uniform(-math.pi, math.pi, count)])
        self.weights = np.full(count, 1.0 / count)

    def init_gaussian(self, pose, std=(0.1, 0.1, 0.05), count: int | None = None) -> None:
        """Tracking: particles around a known guess."""
        count = count or self.config.n_particles
        self.particles = np.asarray(pose, dtype=float)[:3] + self.rng.normal(0.0, 1.0, (count, 3)) * np.asarray(std)
        self.particles[:, 2] = wrap_angle(self.particles[:, 2])
        self.weights = np.full(count, 1.0 / count)

    # --- the cycle --------------------------------------------------------------------------------
    def predict(self, odometry_delta) -> None:
        """Move particles by (dx, dy, dtheta) given in the robot frame at the previous pose."""
        dx, dy, dtheta = (float(v) for v in odometry_delta)
        a1, a2, a3, a4 = self.config.motion_noise
        n = len(self.particles)
        distance = math.hypot(dx, dy)
        std_xy = a3 * distance + a4 * abs(dtheta) + 1e-4
        std_theta = a1 * abs(dtheta) + a2 * distance + 1e-4
        noisy_dx = dx + self.rng.normal(0.0, std_xy, n)
        noisy_dy = dy + self.rng.normal(0.0, std_xy, n)
        theta = self.particles[:, 2]
        c, s = np.cos(theta), np.sin(theta)
        self.particles[:, 0] += c * noisy_dx - s * noisy_dy
        self.particles[:, 1] += s * noisy_dx + c * noisy_dy
        self.particles[:, 2] = wrap_angle(theta + dtheta + self.rng.normal(0.0, std_theta, n))

    def beam_errors(self, ranges: np.ndarray) -> np.ndarray:
        """delta per particle: mean absolute difference between simulated and measured beams."""
        ranges = np.asarray(ranges, dtype=float)
        measured = ranges[self.beam_index] if len(ranges) == self.n_scan else ranges
        measured = np.minimum(measured, self.config.max_range)
        if measured.shape != self.beam_angles.shape:
            raise ValueError(f"scan has {len(ranges)} ranges; expected {self.n_scan} (the full scan) or "
                             f"{len(self.beam_angles)} (the filter's beams)")
        simulated = self.caster.cast(self.particles, self.beam_angles, self.config.sensor_offset)
        self._measured = measured
        return mean_capped_error(simulated, measured, float(self.config.max_beam_error))

    def update(self, ranges: np.ndarray) -> PoseEstimate:
        """Weigh by the scan, detect kidnapping, resample; returns the new estimate."""
        delta = self.beam_errors(ranges)
        # Particles off the free space (through walls) cannot be right.
        delta[~self.grid.is_free(self.particles[:, :2])] = self.config.max_beam_error
        self.best_delta = float(delta.min())
        self.kidnapped = False
        lost = self.best_delta > self.config.kidnap_delta
        if lost:
            best = self.particles[int(np.argmin(delta))][None]
            simulated = self.caster.cast(best, self.beam_angles, self.config.sensor_offset)[0]
            through = np.minimum(np.maximum(self._measured - simulated, 0.0), self.config.max_beam_error)
            self.best_through_delta = float(np.mean(through))
            lost = self.best_through_delta > self.config.kidnap_through_delta
        self._lost_count = self._lost_count + 1 if lost else 0
        if self._lost_count >= self.config.kidnap_updates:
            self.kidnapped = True
            self._lost_count = 0
            self.init_uniform()
            return self.estimate()
        # Subtracting the best delta^2 before exp() only rescales; it avoids underflow to all zeros.
        similarity = np.exp(-(delta ** 2 - self.best_delta ** 2) / self.config.sigma ** 2)
        self.weights = similarity / similarity.sum()
        estimate = self.estimate()
        self.resample(self.config.n_particles)
        return estimate

    def resample(self, count: int) -> None:
        """Low-variance resampling to ``count`` particles, then Gaussian jitter."""
        positions = (self.rng.random() + np.arange(count)) / count
        cumulative = np.cumsum(self.weights)
        cumulative[-1] = 1.0
        chosen = np.searchsorted(cumulative, positions)
        self.particles = self.particles[chosen] + self.rng.normal(0.0, 1.0, (count, 3)) * np.asarray(
            self.config.resample_noise)
        self.particles[:, 2] = wrap_angle(self.particles[:, 2])
        self.weights = np.full(count, 1.0 / count)

    def estimate(self) -> PoseEstimate:
        """Weighted mean (circular for theta) and covariance of the particles."""
        w = self.weights
        xy = w @ self.particles[:, :2]
        theta = math.atan2(w @ np.sin(self.particles[:, 2]), w @ np.cos(self.particles[:, 2]))
        mean = np.array([xy[0], xy[1], theta])
        d = self.particles - mean
        d[:, 2] = wrap_angle(d[:, 2])
        covariance = (d * w[:, None]).T @ d
        return PoseEstimate(mean, covariance)
