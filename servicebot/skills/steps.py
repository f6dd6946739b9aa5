"""Incremental computations: a search written as a generator that yields between its units of work.

A behaviour tree must not stall: a tick that runs a half-second search freezes every other behaviour
(and, in the simulator, the clock) for that long. So the longer searches here (inverse kinematics with
restarts, grasp and place planning) are written once, as generators that ``yield`` after each bounded
unit of work and ``return`` their answer; a behaviour spreads them over ticks with
``answer = yield from search_steps(...)``, and plain callers get the answer with :func:`run_steps`.
The units are counted, not timed, so the same seed gives the same mission on any machine.
"""
from __future__ import annotations

from typing import Generator, TypeVar

T = TypeVar("T")
Steps = Generator[None, None, T]


def run_steps(steps: Steps[T]) -> T:
    """Run an incremental computation to the end and return its result."""
    while True:
        try:
            next(steps)
        except StopIteration as done:
            return done.value
