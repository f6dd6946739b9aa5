"""The simulator's clock: a fixed physics step, counted in ticks so time never accumulates rounding."""
from __future__ import annotations


class SimClock:
    def __init__(self, timestep: float = 1.0 / 240.0):
        self.timestep = timestep
        self.ticks = 0

    @property
    def time(self) -> float:
        """Sim time in seconds."""
        return self.ticks * self.timestep

    def tick(self) -> None:
        self.ticks += 1

    def every(self, period: float) -> int:
        """How many ticks make ``period`` seconds (at least one)."""
        return max(1, round(period / self.timestep))
