"""servicebot: a domestic service robot in simulation (PyBullet house, 21-DoF robot, py_trees missions)."""

__version__ = "0.1.0"
