"""The base of every servicebot behaviour: declared parameters, the mission context, events.

A behaviour is a py_trees Behaviour whose class declares what a task file may pass it::

    class NavigateTo(MissionBehaviour):
        '''Drive to a named location.'''
        NAME = "navigate_to"
        PARAMS = {"location": Param(str, kind="location"), "attempts": Param(int, default=3)}

        def update(self) -> Status: ...

The task-file compiler checks parameters against ``PARAMS`` (type, required, and for ``kind`` location
/ object / place, that the house has that name) before the tree is built. Behaviours never block a
tick: long work runs incrementally across ticks (or in a worker) and returns RUNNING meanwhile.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import py_trees
from py_trees.common import Access, Status

from servicebot.behaviors.context import MissionContext


@dataclass(frozen=True)
class Param:
    """A parameter a behaviour takes from its task file."""

    type: type | tuple[type, ...]
    default: Any = ...  # ... means required
    kind: str | None = None  # 'location' | 'object' | 'place' | 'gesture' | None: checked against the house
    help: str = ""

    @property
    def required(self) -> bool:
        return self.default is ...


class MissionBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour with parameters from a task file and a :class:`MissionContext` to act through."""

    NAME: ClassVar[str] = ""
    PARAMS: ClassVar[dict[str, Param]] = {}
    #: Blackboard keys this behaviour reads and writes (declared with their access, as py_trees asks).
    READS: ClassVar[tuple[str, ...]] = ()
    WRITES: ClassVar[tuple[str, ...]] = ()

    def __init__(self, context: MissionContext, name: str | None = None, **params: Any):
        super().__init__(name or self.default_name(params))
        self.context = context
        self.params = {key: params.get(key, spec.default) for key, spec in self.PARAMS.items()}
        self.blackboard = self.attach_blackboard_client(name=self.name)
        for key in self.READS:
            self.blackboard.register_key(key=key, access=Access.READ)
        for key in self.WRITES:
            self.blackboard.register_key(key=key, access=Access.WRITE)

    @classmethod
    def default_name(cls, params: dict[str, Any]) -> str:
        shown = [str(v) for k, v in params.items() if isinstance(v, (str, int, float)) and k != "text"]
        label = cls.__name__
        return f"{label}({', '.join(shown)})" if shown else label

    # --- helpers for subclasses ---------------------------------------------------------------------
    def event(self, kind: str, **data: Any) -> None:
        """Record a mission event (it goes into the report and the recording)."""
        self.context.event(kind, behaviour=self.name, **data)

    def fail(self, reason: str) -> Status:
        """Fail with a reason the report and the robot's voice can use."""
        self.feedback_message = reason
        self.context.last_failure = f"{self.name}: {reason}"
        self.event("failure", reason=reason)
        return Status.FAILURE

    def bb_get(self, key: str, default: Any = None) -> Any:
        return self.blackboard.get(key) if self.blackboard.exists(key) else default
