"""Behaviours that need no planner or model: speak, wait, look, back up."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from py_trees.common import Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.registry import register


#: espeak-ng at the speaker's 160 words a minute says about 15 characters a second (measured: 14.6-15.2
#: on the missions' sentences). A sentence takes that long in sim time: its real WAV length varies by some
#: milliseconds from one synthesis to the next, which would shift the ticks and so the whole mission.
CHARACTERS_PER_SECOND = 15.0
SYNTHESIS_TIMEOUT_S = 10.0  # wall seconds a tick may wait for the speech worker (it normally is long done)


def speaking_seconds(text: str) -> float:
    """Sim seconds the robot takes to say ``text``."""
    return len(text) / CHARACTERS_PER_SECOND


@dataclass
class Speech:
    """A sentence the robot started saying at sim time ``started`` (``utterance``: the speaker's handle, or
    None without a speaker)."""

    text: str
    started: float
    utterance: Any = None

    def finished(self, now: float) -> bool:
        """Whether the robot has finished saying it at sim time ``now`` (:func:`speaking_seconds` after it
        started). Judged on the sim clock alone, so that the same seed gives the same mission however fast
        the speech worker runs; once that time has passed, the tick waits for the worker if it is still
        writing the sentence (tens of ms, rarely)."""
        if self.utterance is None:
            return True
        if now - self.started < speaking_seconds(self.text):
            return False
        self.utterance.done.wait(SYNTHESIS_TIMEOUT_S)  # a failed or stuck speaker must not hang the mission
        return True


def start_speaking(behaviour: MissionBehaviour, text: str) -> Speech:
    """Queue a sentence (returns at once); the event goes into the report and the recording."""
    behaviour.event("say", text=text)
    speaker = behaviour.context.services.get("speaker")
    return Speech(text, behaviour.context.now, speaker.say(text) if speaker is not None else None)


@register
class Say(MissionBehaviour):
    """Speak a sentence. Succeeds when it has been said, in sim time (at once with wait: false)."""

    NAME = "say"
    PARAMS = {"text": Param(str, help="what to say"), "wait": Param(bool, default=True)}

    def initialise(self) -> None:
        self._speech = start_speaking(self, self.params["text"])

    def update(self) -> Status:
        if not self.params["wait"]:
            return Status.SUCCESS
        if not self._speech.finished(self.context.now):
            return Status.RUNNING
        error = getattr(self._speech.utterance, "error", None)
        return self.fail(f"speech failed: {error}") if error else Status.SUCCESS


@register
class Wait(MissionBehaviour):
    """Do nothing for some seconds of sim time."""

    NAME = "wait"
    PARAMS = {"seconds": Param(float)}

    def initialise(self) -> None:
        self._until = self.context.now + self.params["seconds"]

    def update(self) -> Status:
        return Status.SUCCESS if self.context.now >= self._until else Status.RUNNING


@register
class MoveHead(MissionBehaviour):
    """Point the head by pan/tilt angles (radians); succeeds once the joints are there."""

    NAME = "move_head"
    PARAMS = {"pan": Param(float, default=0.0), "tilt": Param(float, default=0.0),
              "tolerance": Param(float, default=0.03)}

    def initialise(self) -> None:
        self.context.robot.head(self.params["pan"], self.params["tilt"])
        self._deadline = self.context.now + 3.0

    def update(self) -> Status:
        joints = self.context.robot.joints.as_dict()
        error = max(abs(joints["head_pan"] - self.params["pan"]), abs(joints["head_tilt"] - self.params["tilt"]))
        if error <= self.params["tolerance"]:
            return Status.SUCCESS
        if self.context.now > self._deadline:
            return self.fail(f"head did not reach pan {self.params['pan']:.2f}, tilt {self.params['tilt']:.2f}")
        return Status.RUNNING


@register
class BackUp(MissionBehaviour):
    """Drive straight backwards (the course backs up at 0.3 m/s for 2 s after a grasp), by odometry."""

    NAME = "back_up"
    PARAMS = {"distance": Param(float, default=0.6), "speed": Param(float, default=0.3)}

    def initialise(self) -> None:
        self._start = self.context.robot.odometry.pose.copy()
        self._deadline = self.context.now + 3 * self.params["distance"] / self.params["speed"] + 2.0

    def update(self) -> Status:
        pose = self.context.robot.odometry.pose
        travelled = math.hypot(*(pose[:2] - self._start[:2]))
        if travelled >= self.params["distance"]:
            self.context.robot.stop()
            return Status.SUCCESS
        if self.context.now > self._deadline:
            self.context.robot.stop()
            return self.fail("could not back up (blocked?)")
        self.context.robot.drive(-abs(self.params["speed"]), 0.0)
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.context.robot is not None and new_status == Status.INVALID:
            self.context.robot.stop()
