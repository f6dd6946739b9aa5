"""Silence the C-level chatter of pybullet and its EGL plugin (build time, GL vendor lines).

They print straight to file descriptor 1, which would corrupt ``--json`` output; Python's
``contextlib.redirect_stdout`` cannot catch that, so the descriptors themselves are pointed at /dev/null.
"""
from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def quiet_c_output():
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with quiet_c_output():
    import pybullet  # noqa: E402,F401  - first import prints its build time
