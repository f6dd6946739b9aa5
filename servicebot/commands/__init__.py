"""Subcommands of the `servicebot` command, one module per area.

A module defines ``register(subparsers)`` which adds its parsers and sets ``handler=`` to a function
taking the parsed arguments and returning an exit code. Heavy imports (pybullet, mediapipe) go inside the
handlers so that ``servicebot --help`` stays fast.
"""
