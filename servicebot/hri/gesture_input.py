"""Gesture recognition off the tick thread: hand a camera frame over, pick the result up on a later tick.

MediaPipe takes 20-50 ms per 640 x 480 frame here (more when the machine is busy) and a second to load
its models - too long for one tick of a 20 Hz behaviour tree. :class:`GestureWatcher` owns one worker
thread; the MediaPipe graphs are made on that thread at the first frame (and so only in missions that
look for gestures) and used only there. ``submit(rgb)`` returns a :class:`concurrent.futures.Future` of a
:class:`~servicebot.hri.gestures.GestureResult` at once.

The camera itself is read by the behaviour, on the tick thread (the simulator is not thread-safe);
only the classification runs here.
"""
from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from typing import Callable

import numpy as np


class GestureWatcher:
    """One MediaPipe recognizer behind a single worker thread. ``factory`` makes the recognizer."""

    def __init__(self, factory: Callable[[], object] | None = None):
        self._factory = factory
        self._recognizer = None
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="servicebot-gestures")
        self.frames = 0

    def _make(self):
        if self._factory is not None:
            return self._factory()
        from servicebot.hri.gestures import GestureRecognizer

        # The frames are one camera's stream: tracking mode (video=True) follows the hand from frame to
        # frame instead of running the palm detector on each (about 0.4x the time per frame, see
        # bench/hri.py). One hand answers the robot; a tracked hand that shows nothing for 10 frames is
        # dropped and the whole frame searched again, so a hand resting in view cannot hide the one that
        # gestures. The pose model would double the time per frame and the answer needs only the hands.
        return GestureRecognizer(max_hands=1, pose=False, video=True, redetect_after=10)

    def _load(self) -> None:
        if self._recognizer is None:
            self._recognizer = self._make()

    def warm_up(self) -> None:
        """Load MediaPipe in the worker now (returns at once), so the first frame is not the slow one."""
        self._worker.submit(self._load)

    def _analyze(self, rgb: np.ndarray):
        self._load()
        self.frames += 1
        return self._recognizer.analyze(rgb)

    def submit(self, rgb: np.ndarray) -> Future:
        """Classify one RGB frame in the worker; the future holds the GestureResult (or the error)."""
        return self._worker.submit(self._analyze, np.array(rgb, copy=True))

    def close(self) -> None:
        def release() -> None:
            if self._recognizer is not None and hasattr(self._recognizer, "close"):
                self._recognizer.close()

        self._worker.submit(release)
        self._worker.shutdown(wait=True, cancel_futures=False)
