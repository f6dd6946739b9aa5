"""Behaviours that talk with people: listen for a command, confirm it, watch for a gesture, run the intent.

None of them blocks a tick. Recognition runs in the voice-input service's worker
(:mod:`servicebot.hri.voice_input`), MediaPipe in the gesture watcher's
(:mod:`servicebot.hri.gesture_input`); a behaviour hands the work over, returns RUNNING, and picks the
result up on a later tick. Only the camera frame is read on the tick thread, every ``period`` seconds of
sim time (the simulator is not thread-safe).

Timeouts are in sim time and count only while the robot is *waiting for the person*: not while its
own question is being spoken, nor while a recognizer decodes speech that has already arrived, nor
while a camera frame is due but MediaPipe is still busy with the previous one. So a timeout of T
seconds always examines about T / period frames, and whether a typed or recorded answer arrives "in
time" does not depend on this machine's speed (MediaPipe's first frame also loads its models). With a
live microphone the timeout must also pass in wall-clock time, because a person speaks in real time
however fast the simulator runs.

Every failure that concerns the person is said aloud before the behaviour fails (the robot never just
goes quiet): "Sorry, I did not understand", "I did not get an answer", "I did not see a gesture".

Services used (``context.services``): ``voice_input`` (a :class:`~servicebot.hri.voice_input.VoiceInput`),
``speaker`` (:class:`~servicebot.hri.speech_out.EspeakSpeaker`), ``gestures``
(:class:`~servicebot.hri.gesture_input.GestureWatcher`) and ``language`` (the house's
:class:`~servicebot.hri.commands.CommandLanguage`, made on first use when absent).

Blackboard: ``listen`` writes ``intent`` (an :class:`~servicebot.hri.commands.Intent`) and ``heard``
(the text); ``confirm_command`` reads ``intent`` and writes ``confirmed_by`` ("voice" or
"gesture:thumbs_up"); ``wait_for_gesture`` writes ``gesture``; ``gesture_is`` reads it; ``run_intent``
reads ``intent``.
"""
from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.basic import Speech, start_speaking
from servicebot.behaviors.registry import register
from servicebot.errors import UserError
from servicebot.hri.commands import Intent, confirmation, confirmation_from_gesture, describe
from servicebot.hri.gestures import GESTURES

TASKS_DIR = Path(__file__).resolve().parents[2] / "tasks"
#: The gestures a person can make at the robot ("none" is the absence of one).
SHOWN_GESTURES = tuple(g for g in GESTURES if g != "none")


class HriBehaviour(MissionBehaviour):
    """Shared by the behaviours here: speaking, the command language, failing *after* saying why."""

    def initialise(self) -> None:
        self._pending_failure: tuple[str, Any] | None = None

    # --- speaking -------------------------------------------------------------------------------
    def say(self, text: str) -> Speech:
        """Queue a sentence (returns at once); the event goes into the report and the recording."""
        return start_speaking(self, text)

    def spoken(self, speech: Speech | None) -> bool:
        """Whether the robot has finished saying it (in sim time, see :class:`basic.Speech`)."""
        return speech is None or speech.finished(self.context.now)

    def fail_saying(self, text: str, reason: str) -> Status:
        """Say ``text``, then (on a later tick, once it is spoken) fail with ``reason``."""
        self._pending_failure = (reason, self.say(text))
        return self._finish_failure()

    def _finish_failure(self) -> Status:
        reason, utterance = self._pending_failure
        return self.fail(reason) if self.spoken(utterance) else Status.RUNNING

    def update(self) -> Status:
        if self._pending_failure is not None:
            return self._finish_failure()
        return self.step()

    def step(self) -> Status:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    # --- services -------------------------------------------------------------------------------
    def warm_up(self, voice: bool = False, gestures: bool = False) -> None:
        """From setup(): start loading the models this behaviour will need, in their workers."""
        source = self.context.services.get("voice_input")
        if voice and source is not None and hasattr(source, "warm_up"):
            source.warm_up()
        if gestures and self.context.robot is not None:
            watcher = self.gestures()
            if hasattr(watcher, "warm_up"):
                watcher.warm_up()

    def language(self):
        language = self.context.services.get("language")
        if language is None:
            from servicebot.hri.commands import CommandLanguage

            language = self.context.services["language"] = CommandLanguage.from_house(self.context.house)
        return language

    def gestures(self):
        watcher = self.context.services.get("gestures")
        if watcher is None:
            from servicebot.hri.gesture_input import GestureWatcher

            watcher = self.context.services["gestures"] = GestureWatcher()
        return watcher


class _PersonClock:
    """Seconds spent waiting for the person: sim time, advanced only while ``waiting`` is True.

    For a live source the wall clock must have run as long too (see the module docstring).
    """

    def __init__(self, now: float, live: bool):
        self.waited = 0.0
        self._last = now
        self.live = live
        self._wall_start = time.monotonic()

    def advance(self, now: float, waiting: bool) -> None:
        if waiting:
            self.waited += max(0.0, now - self._last)
        self._last = now

    def expired(self, timeout: float) -> bool:
        if self.waited < timeout:
            return False
        return not self.live or time.monotonic() - self._wall_start >= timeout


class _CameraGestures:
    """Head-camera frames every ``period`` s of sim time, classified one at a time in the watcher."""

    def __init__(self, behaviour: HriBehaviour, period: float, agree: int = 2):
        self.behaviour, self.period, self.agree = behaviour, period, max(1, agree)
        self.pending = None  # the Future of the frame being classified
        self.next_capture = behaviour.context.now
        self.frames = 0
        self.recent: list[str] = []
        self.error: str | None = None

    @property
    def lagging(self) -> bool:
        """A frame is due but the previous one is still being classified: the robot is busy, not waiting."""
        return self.pending is not None and self.behaviour.context.now >= self.next_capture

    @property
    def available(self) -> bool:
        robot = self.behaviour.context.robot
        return self.error is None and robot is not None and hasattr(robot, "capture")

    def poll(self) -> str | None:
        """The gesture of the latest classified frame ("none" when nothing is shown), or None if not ready."""
        if not self.available:
            return None
        context = self.behaviour.context
        if self.pending is not None:
            if not self.pending.done():
                return None
            future, self.pending = self.pending, None
            try:
                result = future.result()
            except Exception as error:  # noqa: BLE001 - a broken MediaPipe: go on without gestures
                self.error = f"gesture recognition failed: {error}"
                self.behaviour.event("gesture_error", error=str(error))
                return None
            self.frames += 1
            self.recent = (self.recent + [result.gesture])[-self.agree:]
            return result.gesture
        if context.now >= self.next_capture:
            self.next_capture = context.now + self.period
            image = context.robot.capture()
            self.pending = self.behaviour.gestures().submit(image.rgb)
        return None

    def poll_steady(self) -> str | None:
        """Like :meth:`poll`, but a gesture only once ``agree`` consecutive frames show it.

        Measured in the simulator: a photo whose thumb is cut by the image border reads as thumbs down,
        and a small hand (2 m away) flickers between fist, open palm and thumbs up from frame to frame;
        one frame is not enough to act on, least of all to reject a command."""
        if self.poll() is None or len(self.recent) < self.agree or len(set(self.recent)) != 1:
            return None
        return self.recent[-1]

    def cancel(self) -> None:
        if self.pending is not None:
            self.pending.cancel()
            self.pending = None


@register
class Listen(HriBehaviour):
    """Take the next utterance from the voice input, recognize it with the command grammar, and put the
    intent on the blackboard. Not understood: say so and fail. Nothing heard within ``timeout``: say so
    and fail."""

    NAME = "listen"
    PARAMS = {
        "timeout": Param(float, default=20.0, help="sim seconds to wait for the person to speak"),
        "prompt": Param(str, default="", help="what to say first (e.g. 'What can I do for you?')"),
        "not_understood": Param(str, default="Sorry, I did not understand.", help="said when not understood"),
    }
    WRITES = ("intent", "heard")

    def setup(self, **kwargs) -> None:
        self.warm_up(voice=True)

    def initialise(self) -> None:
        super().initialise()
        self.blackboard.unset("intent")  # a previous command must never be taken for this one
        self._prompt = self.say(self.params["prompt"]) if self.params["prompt"] else None
        self._listening = None
        self._clock = None

    def step(self) -> Status:
        if self._listening is None:
            if not self.spoken(self._prompt):
                return Status.RUNNING  # never listen while the robot itself is talking
            voice = self.context.services.get("voice_input")
            if voice is None:
                return self.fail_saying("I cannot hear you.",
                                        "no voice input: no microphone, and no --text or --wav given")
            self._listening = voice.request("command")
            self._clock = _PersonClock(self.context.now, getattr(voice, "live", False))
        listening = self._listening
        self._clock.advance(self.context.now, waiting=listening.state in ("waiting", "exhausted"))
        if listening.state == "done":
            if listening.error:
                return self.fail_saying("Sorry, I could not hear you.", f"speech input failed: {listening.error}")
            heard = listening.heard
            self.event("heard", text=heard.text, source=heard.source, decode_s=round(heard.decode_seconds, 3))
            intent = self.language().parse(heard.text)
            if intent is None:
                return self.fail_saying(self.params["not_understood"],
                                        f"not understood: '{heard.text}'" if heard.text else "not understood")
            self.blackboard.set("intent", intent)
            self.blackboard.set("heard", heard.text)
            self.event("intent", **intent.as_dict())
            return Status.SUCCESS
        if self._clock.expired(self.params["timeout"]):
            listening.cancel()
            return self.fail_saying("I did not hear a command.",
                                    f"nothing heard within {self.params['timeout']:g} s")
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_listening", None) is not None:
            self._listening.cancel()


@register
class ConfirmCommand(HriBehaviour):
    """Say what was understood and wait for a yes / no: spoken (the confirmation grammar) or a thumbs up /
    thumbs down seen by the head camera, whichever comes first. "No" fails with "command rejected"; no
    answer within ``timeout`` fails with a spoken reason."""

    NAME = "confirm_command"
    PARAMS = {
        "timeout": Param(float, default=20.0, help="sim seconds to wait for an answer"),
        "gesture": Param(bool, default=True, help="also accept thumbs up / down from the head camera"),
        "period": Param(float, default=0.5, help="sim seconds between camera frames"),
        "frames": Param(int, default=2, help="consecutive frames that must show the same gesture"),
        "acknowledge": Param(str, default="Okay.", help="said when confirmed"),
    }
    READS = ("intent",)
    WRITES = ("confirmed_by",)

    def setup(self, **kwargs) -> None:
        self.warm_up(voice=True, gestures=self.params["gesture"])

    def initialise(self) -> None:
        super().initialise()
        self._intent: Intent | None = self.bb_get("intent")
        self._question = self.say(describe(self._intent)) if self._intent is not None else None
        self._listening = None
        self._voice_done = False
        self._clock = None
        self._camera = (_CameraGestures(self, self.params["period"], self.params["frames"])
                        if self.params["gesture"] else None)

    def step(self) -> Status:
        if self._intent is None:
            return self.fail("no command to confirm (run listen first)")
        if self._clock is None:
            if not self.spoken(self._question):
                return Status.RUNNING
            voice = self.context.services.get("voice_input")
            self._clock = _PersonClock(self.context.now, getattr(voice, "live", False))
        # Was the robot busy (decoding, or late with a camera frame) since the last tick? Then the person
        # was not being kept waiting. Judged before the results are picked up.
        decoding = self._listening is not None and self._listening.state == "decoding"
        lagging = self._camera is not None and self._camera.lagging
        self._clock.advance(self.context.now, waiting=not decoding and not lagging and self.spoken(self._question))
        if self._listening is None and not self._voice_done and self.spoken(self._question):
            self._ask(self.context.services.get("voice_input"))
        answer = self._voice_answer()
        if answer is None and self._camera is not None:
            gesture = self._camera.poll_steady()
            verdict = confirmation_from_gesture(gesture) if gesture else None
            if verdict is not None:
                self.event("gesture", gesture=gesture)
                answer = (verdict, f"gesture:{gesture}")
        if answer is not None:
            return self._answered(*answer)
        in_flight = self._camera is not None and self._camera.pending is not None
        if self._clock.expired(self.params["timeout"]) and not in_flight:
            return self.fail_saying("I did not get an answer, so I will not do it.",
                                    f"no confirmation within {self.params['timeout']:g} s")
        return Status.RUNNING

    def _ask(self, voice) -> None:
        self._listening = voice.request("confirmation") if voice is not None else None
        if self._listening is None:
            self._voice_done = True

    def _voice_answer(self) -> tuple[bool, str] | None:
        listening = self._listening
        if self._voice_done or listening is None:
            return None
        if listening.state == "exhausted":
            self._voice_done = True  # nothing more will be said: only a gesture can answer now
            return None
        if listening.state != "done":
            return None
        if listening.error:
            self.event("speech_error", error=listening.error)
            self._voice_done = True
            return None
        heard = listening.heard
        self.event("heard", text=heard.text, source=heard.source, decode_s=round(heard.decode_seconds, 3))
        verdict = confirmation(heard.text)
        if verdict is None:
            self._question = self.say("Please answer yes or no.")
            self._listening = None  # asked again once the robot has said it
            return None
        return verdict, "voice"

    def _answered(self, yes: bool, how: str) -> Status:
        self._cancel()
        if not yes:
            return self.fail_saying("Okay, I will not do it.", "command rejected")
        if self.params["acknowledge"]:
            self.say(self.params["acknowledge"])
        self.blackboard.set("confirmed_by", how)
        self.event("confirmed", by=how, **self._intent.as_dict())
        return Status.SUCCESS

    def _cancel(self) -> None:
        if self._listening is not None:
            self._listening.cancel()
        if self._camera is not None:
            self._camera.cancel()

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and hasattr(self, "_camera"):
            self._cancel()


def _gesture_kinds(value: list | str) -> tuple[str, ...]:
    kinds = [value] if isinstance(value, str) else list(value)
    if kinds in (["any"], []):
        return SHOWN_GESTURES
    unknown = [k for k in kinds if k not in SHOWN_GESTURES]
    if unknown:
        raise UserError(f"wait_for_gesture: unknown gesture '{unknown[0]}'; known: {', '.join(SHOWN_GESTURES)} "
                        "(or 'any')")
    return tuple(kinds)


@register
class WaitForGesture(HriBehaviour):
    """Watch the head camera (a frame every ``period`` s of sim time) until the person shows one of
    ``kinds``; the gesture goes on the blackboard. Timeout: stop the base, say why, fail (a safe abort)."""

    NAME = "wait_for_gesture"
    PARAMS = {
        "kinds": Param((list, str), default="any", help="gestures to wait for, or 'any'"),
        "timeout": Param(float, default=15.0, help="sim seconds"),
        "period": Param(float, default=0.5, help="sim seconds between camera frames"),
        "frames": Param(int, default=2, help="consecutive frames that must show the same gesture"),
        "give_up": Param(str, default="I did not see a gesture, so I will stop here.", help="said on timeout"),
    }
    WRITES = ("gesture",)

    def __init__(self, context, name=None, **params):
        super().__init__(context, name, **params)
        self.kinds = _gesture_kinds(self.params["kinds"])  # a bad name fails when the tree is built

    def setup(self, **kwargs) -> None:
        self.warm_up(gestures=True)

    def initialise(self) -> None:
        super().initialise()
        self.blackboard.unset("gesture")
        self._camera = _CameraGestures(self, self.params["period"], self.params["frames"])
        self._clock = _PersonClock(self.context.now, live=False)
        self._seen: list[str] = []

    def step(self) -> Status:
        if not self._camera.available:
            return self.fail_saying("I cannot see you.", self._camera.error or "no camera to watch for gestures")
        self._clock.advance(self.context.now, waiting=not self._camera.lagging)  # judged before the poll
        frames = self._camera.frames
        gesture = self._camera.poll_steady()
        if self._camera.frames > frames:
            self._seen.append(self._camera.recent[-1])
        if gesture is not None:
            if gesture in self.kinds:
                self.blackboard.set("gesture", gesture)
                self.event("gesture", gesture=gesture, frames=self._camera.frames)
                return Status.SUCCESS
        if self._clock.expired(self.params["timeout"]) and self._camera.pending is None:
            self.context.robot.stop()
            shown = sorted(set(self._seen) - {"none"})
            detail = f" (saw only {', '.join(shown)})" if shown else ""
            return self.fail_saying(self.params["give_up"],
                                    f"no gesture ({', '.join(self.kinds)}) within {self.params['timeout']:g} s"
                                    f" in {self._camera.frames} frames{detail}")
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and hasattr(self, "_camera"):
            self._camera.cancel()


@register
class GestureIs(MissionBehaviour):
    """A condition: succeeds when the gesture on the blackboard is ``kind`` (to branch on it in a fallback)."""

    NAME = "gesture_is"
    PARAMS = {"kind": Param(str, help="a gesture name, e.g. thumbs_up")}
    READS = ("gesture",)

    def __init__(self, context, name=None, **params):
        super().__init__(context, name, **params)
        _gesture_kinds(self.params["kind"])

    def update(self) -> Status:
        seen = self.bb_get("gesture")
        self.feedback_message = f"gesture is {seen}"
        return Status.SUCCESS if seen == self.params["kind"] else Status.FAILURE


# --- running what was asked ----------------------------------------------------------------------------

def nearest_location(house, xy) -> str:
    """The house location whose pose is nearest to a point (where to go to reach someone or something)."""
    return min(house.locations.values(), key=lambda loc: math.dist(loc.pose[:2], xy)).name


def location_of_place(house, place: str) -> str | None:
    """The location that faces a place (e.g. 'desk' for the desk), if any."""
    for location in house.locations.values():
        if location.place == place:
            return location.name
    return None


def intent_values(house, intent: Intent) -> dict[str, Any]:
    """Every parameter a task for this intent might declare, by the names task files use."""
    person = nearest_location(house, house.person.position) if house.person is not None else None
    values: dict[str, Any] = {"object": intent.object}
    object_place = None
    if intent.object is not None:
        try:
            object_place = house.object(intent.object).place
        except UserError:
            object_place = None
    source = location_of_place(house, object_place) if object_place else None
    if intent.action == "bring":
        destination = intent.location or person
    elif intent.action == "find":
        destination = source  # find_object's location is where to look: where the house says it is
    else:
        destination = intent.location
    values.update({"location": destination, "to": destination, "place": object_place, "from": source})
    return {k: v for k, v in values.items() if v is not None}


@register
class RunIntent(MissionBehaviour):
    """Build, at run time, the task that does what the intent on the blackboard asks, and tick it.

    take -> ``take_object.yaml`` (object, location, from); bring -> ``fetch_object.yaml`` (or, while
    that does not exist, ``fetch_drink.yaml``: object, from, to the location given or the person's);
    go -> ``go_to.yaml`` (location); find -> ``find_object.yaml`` (object, location where the house
    says it stands); stop -> stop the base and succeed. Only the parameters the task file declares
    are passed (see :func:`intent_values`). The subtree shows under this behaviour in the tree display and the recording.
    """

    NAME = "run_intent"
    PARAMS = {
        "tasks_dir": Param(str, default="", help="folder of the task files (default: the project's tasks/)"),
        "take": Param(str, default="take_object.yaml"),
        "bring": Param(str, default="fetch_object.yaml"),
        "go": Param(str, default="go_to.yaml"),
        "find": Param(str, default="find_object.yaml"),
    }
    READS = ("intent",)

    def initialise(self) -> None:
        self._subtree = None
        self._error: str | None = None
        self._done = False
        self.children = []
        intent: Intent | None = self.bb_get("intent")
        if intent is None:
            self._error = "no intent on the blackboard (run listen first)"
            return
        if intent.action == "stop":
            if self.context.robot is not None:
                self.context.robot.stop()
            self.event("intent_run", action="stop")
            self._done = True
            return
        if intent.action not in ("take", "bring", "go", "find"):
            self._error = f"no task for the action '{intent.action}'"
            return
        folder = Path(self.params["tasks_dir"]) if self.params["tasks_dir"] else TASKS_DIR
        path = folder / self.params[intent.action]
        if not path.is_file() and intent.action == "bring" and self.params["bring"] == "fetch_object.yaml":
            path = folder / "fetch_drink.yaml"  # fetch_object in all but name: object, from, to
        if not path.is_file():
            self._error = f"no task file for '{intent.action}': {path} does not exist (yet)"
            return
        from servicebot.behaviors.task_file import load_task
        from servicebot.datafile import load_yaml

        try:
            declared = (load_yaml(path) or {}).get("params") or {}
            values = intent_values(self.context.house, intent)
            task = load_task(path, self.context.house, {k: v for k, v in values.items() if k in declared})
            self._subtree = task.build(self.context)
        except UserError as error:
            self._error = str(error)
            return
        self._subtree.setup_with_descendants()
        self._subtree.parent = self
        self.children = [self._subtree]
        self._task_name = task.name
        self.event("intent_run", action=intent.action, task=task.name, params=task.params)

    def update(self) -> Status:
        if self._error:
            return self.fail(self._error)
        if self._done:
            return Status.SUCCESS
        self._subtree.tick_once()
        status = self._subtree.status
        if status == Status.FAILURE:
            return self.fail(f"task '{self._task_name}' failed ({self.context.last_failure or 'no reason given'})")
        return status

    def tip(self) -> py_trees.behaviour.Behaviour | None:
        if self.status == Status.RUNNING and self._subtree is not None:
            return self._subtree.tip() or self
        return super().tip()

    def terminate(self, new_status: Status) -> None:
        subtree = getattr(self, "_subtree", None)
        if new_status == Status.INVALID and subtree is not None and subtree.status == Status.RUNNING:
            subtree.stop(Status.INVALID)
