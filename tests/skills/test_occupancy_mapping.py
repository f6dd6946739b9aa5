import numpy as np

from servicebot.skills.gridmap import FREE, OCCUPIED, UNKNOWN
from servicebot.skills.occupancy_mapping import OccupancyGridMapper, agreement
from servicebot.skills.raycast import RayCaster, laser_angles

from nav_maps import add_box, box_room


def test_log_odds_map_of_a_box_room_matches_it():
    truth = add_box(box_room(4.0, 3.0, 0.05, wall_cells=2, margin_cells=4), 2.5, 1.2, 3.0, 1.6)
    angles = laser_angles(480)
    caster = RayCaster(truth, 10.0)
    mapper = OccupancyGridMapper.like(truth, sensor_offset=0.17)
    rng = np.random.default_rng(0)
    # A loop around the room (a drive with known poses), one scan every ~0.25 m.
    s = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    poses = np.column_stack([2.0 + 1.4 * np.cos(s), 1.5 + 1.0 * np.sin(s), s + np.pi / 2])
    for pose in poses:
        ranges = caster.cast(np.array(pose), angles, 0.17)[0] + rng.normal(0, 0.01, len(angles))
        mapper.integrate(pose, ranges, angles)
    estimate = mapper.to_gridmap()
    fraction, count = agreement(estimate, truth)
    assert fraction >= 0.95 and count > 0.8 * (80 * 60)
    # The room's interior is free, its obstacle box and walls occupied, the space behind the walls unknown.
    assert (estimate.data[10:60, 10:48] == FREE).mean() > 0.95  # x 0.2-2.1 m, y 0.2-2.7 m: open floor
    row, col = estimate.world_to_cell(np.array([2.52, 1.4]))  # the box's west face
    assert estimate.data[row, col] == OCCUPIED and truth.data[row, col] == OCCUPIED
    assert (estimate.data[:4] == UNKNOWN).all()


def test_repeated_evidence_saturates_at_the_clamp():
    truth = box_room(2.0, 2.0, 0.1)
    angles = laser_angles(120)
    caster = RayCaster(truth)
    mapper = OccupancyGridMapper.like(truth, sensor_offset=0.0, l_max=3.0, l_min=-2.0)
    for _ in range(20):
        mapper.integrate((1.0, 1.0, 0.0), caster.cast(np.array([1.0, 1.0, 0.0]), angles)[0], angles)
    assert mapper.log_odds.max() == 3.0 and mapper.log_odds.min() == -2.0
