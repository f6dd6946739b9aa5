"""navigate_to's last recovery: stuck behind an obstacle the map does not know, the robot asks aloud for the
way to be cleared, waits, and goes on once a person has taken the obstacle away."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from servicebot.behaviors.suite import run_one

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]


def test_blocked_door_asks_for_help_then_arrives_once_cleared():
    result = run_one(str(ROOT / "scenarios" / "missions" / "door_blocked_until_cleared.yaml"))
    assert result.ok and result.success, result.failure
    events = json.loads(Path(result.report).read_text())["events"]
    kinds = [e["kind"] for e in events]
    asked = kinds.index("asked_for_help")
    assert "clear the way" in events[asked + 1]["text"]
    # Recoveries first, then the request; the box is taken away only because the robot asked.
    assert "recovery" in kinds[:asked] and kinds.index("fault") > asked
    assert not any(e["kind"] == "recovery" and e.get("action") == "relocalize" for e in events)
    assert kinds[-2:] == ["say", "end"] and any(e["kind"] == "arrived" and e["goal"] == "desk" for e in events)
