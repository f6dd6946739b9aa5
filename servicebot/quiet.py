"""Silence the C-level chatter of native libraries (pybullet's banner, EGL and MediaPipe logs).

They write straight to file descriptors 1 and 2, which would corrupt ``--json`` output and bury the
one-line messages users should see; ``contextlib.redirect_stdout`` cannot catch that, so the
descriptors themselves are pointed at /dev/null for the duration.
"""
from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def quiet_c_output(stderr: bool = True):
    sys.stdout.flush()
    sys.stderr.flush()
    fds = (1, 2) if stderr else (1,)
    saved = [os.dup(fd) for fd in fds]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(devnull, fd)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        for fd, copy in zip(fds, saved):
            os.dup2(copy, fd)
        for fd in (*saved, devnull):
            os.close(fd)
