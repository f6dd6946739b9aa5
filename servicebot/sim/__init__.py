"""The simulator: the only package that imports pybullet.

- :mod:`~servicebot.sim.world`: the house built from the house file, the robot, sensors, clock
- :mod:`~servicebot.sim.robot`: joints by group and the actuators (base, head, arms, grippers)
- :mod:`~servicebot.sim.sensors`: laser, RGB-D camera, wheel odometry
- :mod:`~servicebot.sim.ground_truth`: true poses and contacts, for scoring and tests only
"""
from servicebot.sim import quiet as _quiet  # noqa: F401  - imports pybullet without its banner
