import math

import numpy as np

from servicebot.skills.particle_filter import ParticleFilter, ParticleFilterConfig
from servicebot.skills.raycast import RayCaster, laser_angles

from nav_maps import add_box, box_room

ANGLES = laser_angles(480)


def corridor():
    """8 x 1.6 m corridor with a few boxes along its walls, so places along it look different."""
    grid = box_room(8.0, 1.6, 0.05)
    for x0, x1, low in ((1.0, 1.4, True), (3.0, 3.3, False), (4.5, 5.2, True), (6.5, 6.8, False)):
        add_box(grid, x0, 0.0 if low else 1.2, x1, 0.4 if low else 1.6)
    return grid


def room():
    grid = box_room(5.0, 4.0, 0.05)
    add_box(grid, 1.0, 2.5, 1.8, 3.2)
    add_box(grid, 3.5, 0.0, 5.0, 0.6)
    add_box(grid, 3.8, 2.8, 4.2, 3.2)
    return grid


def scan(caster, pose, rng):
    ranges = caster.cast(np.asarray(pose), ANGLES, 0.17)[0]
    return np.where(ranges < 10.0, ranges + rng.normal(0, 0.01, ranges.shape), ranges)


def run(pf, caster, poses, rng):
    errors, flags = [], []
    for before, after in zip(poses[:-1], poses[1:]):
        c, s = math.cos(before[2]), math.sin(before[2])
        d = np.asarray(after[:2]) - before[:2]
        delta = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], after[2] - before[2]])
        pf.predict(delta + rng.normal(0, 0.005, 3))
        estimate = pf.update(scan(caster, after, rng))
        errors.append(estimate.error_to(after))
        flags.append(pf.kidnapped)
    run.flags = flags
    return np.array(errors)


def test_pf_converges_in_a_synthetic_corridor():
    grid = corridor()
    caster = RayCaster(grid)
    rng = np.random.default_rng(0)
    pf = ParticleFilter(grid, ANGLES, ParticleFilterConfig(n_particles=500), rng=1)
    pf.init_gaussian((1.5, 0.8, 0.0), std=(0.4, 0.2, 0.15))  # guess: 0.4 m and 0.1 rad off
    truth = [np.array([1.1 + 0.2 * k, 0.8, 0.1]) for k in range(25)]
    errors = run(pf, caster, truth, rng)
    assert errors[0, 0] > errors[-1, 0]
    assert errors[-5:, 0].max() < 0.08 and errors[-5:, 1].max() < math.radians(3)
    assert pf.estimate().position_std < 0.1


def test_pf_detects_a_kidnapping_and_recovers():
    grid = room()
    caster = RayCaster(grid)
    rng = np.random.default_rng(5)
    config = ParticleFilterConfig(n_particles=800, n_global=8000)
    pf = ParticleFilter(grid, ANGLES, config, rng=6)
    start = np.array([0.8, 1.2, 0.0])
    pf.init_gaussian(start, std=(0.05, 0.05, 0.03))
    before = [start + [0.1 * k, 0.05 * k, 0.02 * k] for k in range(6)]
    assert run(pf, caster, before, rng)[-1, 0] < 0.1
    # Kidnap: the robot is carried to the other side of the room; odometry says it stood still.
    kidnapped = [np.array([3.0, 2.0, 2.5]) + [-0.08 * k, 0.02 * k, 0.03 * k] for k in range(22)]
    pf.predict(np.zeros(3))
    pf.update(scan(caster, kidnapped[0], rng))
    flagged = [pf.kidnapped]
    errors = run(pf, caster, kidnapped, rng)
    flagged += run.flags
    assert any(flagged[:6])
    assert errors[-5:, 0].max() < 0.1
    final = pf.estimate().error_to(kidnapped[-1])
    assert final[0] < 0.15 and final[1] < math.radians(5)


def test_an_unmapped_box_filling_the_view_is_not_a_kidnapping():
    # A 1.2 m box 0.4 m in front of a well-localized robot: most beams come back far shorter than the map
    # says (the mean beam error is well above kidnap_delta), yet none passes a wall: no kidnapping.
    grid = room()
    world = box_room(5.0, 4.0, 0.05)
    add_box(world, 1.0, 2.5, 1.8, 3.2)
    add_box(world, 3.5, 0.0, 5.0, 0.6)
    add_box(world, 3.8, 2.8, 4.2, 3.2)
    add_box(world, 2.6, 0.8, 2.8, 2.0)  # the box the map does not know
    seen = RayCaster(world)
    rng = np.random.default_rng(3)
    pf = ParticleFilter(grid, ANGLES, ParticleFilterConfig(n_particles=500), rng=4)
    pose = np.array([2.0, 1.4, 0.0])
    pf.init_gaussian(pose, std=(0.03, 0.03, 0.02))
    flags, deltas = [], []
    for _ in range(8):
        pf.predict(np.zeros(3))
        estimate = pf.update(scan(seen, pose, rng))
        flags.append(pf.kidnapped)
        deltas.append(pf.best_delta)
    assert min(deltas) > pf.config.kidnap_delta  # the two-sided error alone would call it lost
    assert not any(flags) and estimate.error_to(pose)[0] < 0.1


def test_low_variance_resampling_copies_the_only_weighted_particle():
    grid = room()
    pf = ParticleFilter(grid, ANGLES, ParticleFilterConfig(resample_noise=(0.0, 0.0, 0.0)), rng=0)
    pf.particles = np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 1.0], [3.0, 1.0, 2.0], [4.0, 1.0, 3.0]])
    pf.weights = np.array([0.0, 1.0, 0.0, 0.0])
    pf.resample(4)
    assert np.array_equal(pf.particles, np.tile([2.0, 1.0, 1.0], (4, 1)))
    pf.particles = np.array([[1.0, 1.0, 0.0], [3.0, 1.0, 0.0]])
    pf.weights = np.array([0.5, 0.5])
    pf.resample(6)
    assert sorted(pf.particles[:, 0].tolist()) == [1.0, 1.0, 1.0, 3.0, 3.0, 3.0]


def test_estimate_is_the_weighted_mean_with_covariance_and_circular_heading():
    pf = ParticleFilter(room(), ANGLES, rng=0)
    pf.particles = np.array([[1.0, 2.0, math.pi - 0.1], [3.0, 2.0, -math.pi + 0.1]])
    pf.weights = np.array([0.5, 0.5])
    estimate = pf.estimate()
    assert np.allclose(estimate.mean[:2], [2.0, 2.0])
    assert abs(abs(estimate.mean[2]) - math.pi) < 1e-9  # not 0: headings average on the circle
    assert np.isclose(estimate.covariance[0, 0], 1.0) and np.isclose(estimate.covariance[2, 2], 0.01)


def test_same_seed_same_estimate():
    grid = room()
    caster = RayCaster(grid)
    results = []
    for _ in range(2):
        pf = ParticleFilter(grid, ANGLES, ParticleFilterConfig(n_particles=200), rng=3)
        pf.init_uniform(2000)
        pf.predict((0.1, 0.0, 0.0))
        results.append(pf.update(scan(caster, (2.0, 1.5, 0.3), np.random.default_rng(9))).mean)
    assert np.array_equal(results[0], results[1])


def test_beam_error_is_the_mean_capped_difference():
    from servicebot.skills.particle_filter import mean_capped_error
    simulated = np.array([[1.0, 2.0, 3.0, 9.0], [1.0, 1.0, 1.0, 1.0]])
    measured = np.array([1.5, 2.0, 2.0, 1.0])
    # |diffs| row 0: 0.5, 0, 1, 8 -> capped at 1: 0.5, 0, 1, 1; row 1: 0.5, 1, 1, 0.
    assert np.allclose(mean_capped_error(simulated, measured, 1.0), [2.5 / 4, 2.5 / 4])
