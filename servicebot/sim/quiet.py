"""Import pybullet without its build-time banner (see :mod:`servicebot.quiet`)."""
from __future__ import annotations

from servicebot.quiet import quiet_c_output

with quiet_c_output():
    import pybullet  # noqa: F401  - the first import prints its build time on stdout

__all__ = ["quiet_c_output"]
