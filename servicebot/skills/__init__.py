"""The robot's algorithms, on numpy arrays and small dataclasses.

No module here imports pybullet or py_trees: each algorithm takes sensor readings (or a map) and returns
commands or estimates, and can be tested alone. One algorithm per module, named for what it is.
"""
