"""Behaviours that need no planner or model: speak, wait, look, back up."""
from __future__ import annotations

import math

from py_trees.common import Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.registry import register


@register
class Say(MissionBehaviour):
    """Speak a sentence. Succeeds when the speaker has finished it (or at once with wait: false)."""

    NAME = "say"
    PARAMS = {"text": Param(str, help="what to say"), "wait": Param(bool, default=True)}

    def initialise(self) -> None:
        speaker = self.context.services.get("speaker")
        text = self.params["text"]
        self.event("say", text=text)
        self._utterance = speaker.say(text) if speaker is not None else None

    def update(self) -> Status:
        if self._utterance is None or not self.params["wait"]:
            return Status.SUCCESS
        if getattr(self._utterance, "error", None):
            return self.fail(f"speech failed: {self._utterance.error}")
        return Status.SUCCESS if self._utterance.done.is_set() else Status.RUNNING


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
