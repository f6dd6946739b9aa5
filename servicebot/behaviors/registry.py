"""Behaviour names as task files write them (snake_case) -> behaviour classes."""
from __future__ import annotations

from servicebot.behaviors.base import MissionBehaviour

_REGISTRY: dict[str, type[MissionBehaviour]] = {}


def register(cls: type[MissionBehaviour]) -> type[MissionBehaviour]:
    """Class decorator: make a behaviour available to task files under ``cls.NAME``."""
    if not cls.NAME:
        raise TypeError(f"{cls.__name__} needs a NAME to be used in task files")
    _REGISTRY[cls.NAME] = cls
    return cls


def behaviours() -> dict[str, type[MissionBehaviour]]:
    # Importing the modules registers their behaviours.
    from servicebot.behaviors import library  # noqa: F401

    return dict(_REGISTRY)
