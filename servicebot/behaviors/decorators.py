"""Decorators that need the mission's clock (py_trees' own Timeout measures wall time, not sim time)."""
from __future__ import annotations

from typing import Callable

import py_trees
from py_trees.common import Status


class SimTimeout(py_trees.decorators.Decorator):
    """Fail the child (and stop it) if it runs longer than ``seconds`` of sim time."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, seconds: float, clock: Callable[[], float]):
        super().__init__(name=name, child=child)
        self.seconds = seconds
        self.clock = clock
        self._start: float | None = None

    def initialise(self) -> None:
        self._start = self.clock()

    def update(self) -> Status:
        elapsed = self.clock() - (self._start if self._start is not None else self.clock())
        if self.decorated.status == Status.RUNNING and elapsed > self.seconds:
            self.feedback_message = f"timed out after {self.seconds:g} s"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        return self.decorated.status
