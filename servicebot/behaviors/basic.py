"""Behaviours that need no planner or model: speak, wait, look, back up."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from py_trees.common import Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.registry import register


#: espeak-ng says about 15 characters a second at its default rate: no sentence takes less than half that.
MIN_SECONDS_PER_CHARACTER = 0.033
SYNTHESIS_TIMEOUT_S = 10.0  # wall seconds a tick may wait for the speech worker (it normally is long done)


@dataclass
class Speech:
    """A sentence the robot started saying at sim time ``started`` (``utterance``: the speaker's handle, or
    None without a speaker)."""

    text: str
    started: float
    utterance: Any = None

    def finished(self, now: float) -> bool:
        """Whether the robot has finished saying it at sim time ``now``: the audio lasts ``utterance.seconds``
        of sim time. Judged on the sim clock alone, so that the same seed gives the same mission however
        fast the speech worker runs: before the shortest time the sentence could take the worker is not
        asked, after it the tick waits for the worker if it is still writing (tens of ms, rarely)."""
        if self.utterance is None:
            return True
        if now - self.started < MIN_SECONDS_PER_CHARACTER * len(self.text):
            return False
        if not self.utterance.done.wait(SYNTHESIS_TIMEOUT_S) or self.utterance.error:
            return True  # a failed or stuck speaker must not hang the mission (Say reports the error)
        return now - self.started >= self.utterance.seconds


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
