"""What behaviours act through during a mission: the robot's interface, the house, skills, the event log.

The context is the one object a behaviour receives (as a ROS node handle would be): it holds the robot
interface (readings and actuators only, never ground truth), the house (for names and the map), the
services behaviours share (navigator, speaker, ...), the sim clock and the mission's event log.
Services are looked up by name so that tests can pass fakes for control-flow checks.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable


@dataclass
class Event:
    time: float
    kind: str
    data: dict[str, Any]

    def as_dict(self) -> dict[str, Any]:
        return {"t": round(self.time, 3), "kind": self.kind, **self.data}


@dataclass
class MissionContext:
    """Shared by every behaviour of one mission."""

    house: Any  # servicebot.house.House
    clock: Callable[[], float]  # sim time in seconds
    robot: Any = None  # servicebot.sim.interface.RobotInterface, or a fake in tests
    services: dict[str, Any] = field(default_factory=dict)
    events: list[Event] = field(default_factory=list)
    last_failure: str | None = None
    listeners: list[Callable[[Event], None]] = field(default_factory=list)

    @property
    def now(self) -> float:
        return self.clock()

    def event(self, kind: str, **data: Any) -> Event:
        event = Event(self.clock(), kind, data)
        self.events.append(event)
        for listener in self.listeners:
            listener(event)
        return event

    def service(self, name: str) -> Any:
        if name not in self.services:
            raise LookupError(f"mission service '{name}' is not available; known: {', '.join(sorted(self.services))}")
        return self.services[name]
