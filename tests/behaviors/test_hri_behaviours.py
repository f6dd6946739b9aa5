"""HRI behaviours: listen (typed, espeak-ng WAV, microphone stream), confirm (voice, thumbs up / down on the
head camera), wait_for_gesture (timeout -> spoken safe abort), run_intent (a task built at run time), and
the serve_command / greet_person tasks and the `command` CLI."""
from __future__ import annotations

import dataclasses
import json
import subprocess
import textwrap
import threading
import time
from pathlib import Path

import cv2
import numpy as np
import py_trees
import pytest
import yaml
from py_trees.common import Status

from servicebot.behaviors.basic import speaking_seconds
from servicebot.behaviors.context import MissionContext
from servicebot.behaviors.hri import ConfirmCommand, Listen, RunIntent, WaitForGesture, intent_values
from servicebot.behaviors.runner import MissionRunner, RunOptions
from servicebot.behaviors.task_file import load_task
from servicebot.errors import UserError
from servicebot.hri.audio import load_speech, write_wav
from servicebot.hri.commands import CommandLanguage, Intent
from servicebot.hri.speech_out import Utterance
from servicebot.hri.voice_input import MicrophoneVoiceInput, ScriptedVoiceInput
from servicebot.scenario import Scenario

ROOT = Path(__file__).resolve().parents[2]


# --- doubles ---------------------------------------------------------------------------------------

class FakeSpeaker:
    """Records what the robot says; ``hold=True`` keeps utterances unspoken until ``release()``."""

    def __init__(self, hold: bool = False):
        self.said: list[str] = []
        self.hold = hold
        self.utterances: list[Utterance] = []

    def say(self, text: str) -> Utterance:
        self.said.append(text)
        utterance = Utterance(text)
        if not self.hold:
            utterance.done.set()
        self.utterances.append(utterance)
        return utterance

    def release(self) -> None:
        for utterance in self.utterances:
            utterance.done.set()


class FakeRobot:
    """A robot whose camera sees a blank wall; counts stop() calls."""

    def __init__(self):
        self.stops = 0
        self.captures = 0

    def capture(self):
        self.captures += 1
        return type("Frame", (), {"rgb": np.full((480, 640, 3), 180, np.uint8)})()

    def stop(self):
        self.stops += 1


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="module")
def language(house):
    return CommandLanguage.from_house(house)


@pytest.fixture(scope="module")
def recognizer(language):
    from servicebot.hri.speech_in import PocketsphinxRecognizer

    return PocketsphinxRecognizer(language)


def speaking_time(text: str) -> float:
    """Sim seconds the robot takes to say a sentence."""
    return speaking_seconds(text)


def make_context(house, voice=None, robot=None, speaker=None, **services):
    clock = Clock()
    services = {"speaker": speaker or FakeSpeaker(), **services}
    if voice is not None:
        services["voice_input"] = voice
    return MissionContext(house, clock=clock, robot=robot, services=services), clock


def run_tree(root, clock, dt=0.05, sim_limit=float("inf"), wall_limit=60.0, on_tick=None):
    """Tick until done; the sim clock advances ``dt`` per tick, with a little wall time for the workers.

    No sim-time limit by default: the behaviours' own timeouts end them, and time spent decoding does not
    count against those (so a slow, loaded machine only makes the loop longer)."""
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(timeout=5)
    start = time.monotonic()
    ticks = 0
    while clock.t < sim_limit and time.monotonic() - start < wall_limit:
        tree.tick()
        ticks += 1
        if on_tick is not None:
            on_tick(ticks)
        if root.status in (Status.SUCCESS, Status.FAILURE):
            return root.status
        clock.t += dt
        time.sleep(0.002)
    return root.status


def blackboard(key):
    return py_trees.blackboard.Blackboard.storage.get(f"/{key}")


def espeak(path: Path, text: str, voice: str = "en-us") -> Path:
    subprocess.run(["espeak-ng", "-v", voice, "-s", "160", "-w", str(path), text], check=True)
    return path


def write_task(tmp_path, text, name="task.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


# --- listen ------------------------------------------------------------------------------------------

def test_listen_typed_text_puts_the_intent_on_the_blackboard(house, language):
    voice = ScriptedVoiceInput(["Robot, take the DRINK to the kitchen!"], language)
    context, clock = make_context(house, voice)
    speaker = context.services["speaker"]
    assert run_tree(Listen(context, prompt="What can I do for you?"), clock) == Status.SUCCESS
    assert blackboard("intent") == Intent("take", "drink", "kitchen")
    assert blackboard("heard") == "Robot, take the DRINK to the kitchen!"
    assert speaker.said == ["What can I do for you?"]
    heard = [e for e in context.events if e.kind == "heard"]
    assert heard[0].data["source"] == "typed"


def test_listen_decodes_an_espeak_wav_in_a_worker(tmp_path, house, language, recognizer):
    wav = espeak(tmp_path / "go.wav", "go to the living room")
    started = threading.Event()

    class Gated:  # the real recognizer, held until the first tick is over
        def recognize_detailed(self, samples, grammar="command"):
            started.wait(30)
            return recognizer.recognize_detailed(samples, grammar)

    voice = ScriptedVoiceInput([wav], language, recognizer=Gated())
    context, clock = make_context(house, voice)
    listen = Listen(context, timeout=1.0)
    first = []

    def after_tick(n):
        if n == 1:
            first.extend([listen.status, listen._listening.state])
            started.set()

    status = run_tree(listen, clock, on_tick=after_tick)
    assert status == Status.SUCCESS, context.last_failure
    assert blackboard("intent") == Intent("go", None, "living room")
    assert first == [Status.RUNNING, "decoding"]  # the tick returned while the worker decoded
    assert [e.data["source"] for e in context.events if e.kind == "heard"] == [str(wav)]


def test_not_understood_is_answered_by_voice_then_fails(house, language):
    speaker = FakeSpeaker(hold=True)
    context, clock = make_context(house, ScriptedVoiceInput(["make me a sandwich"], language), speaker=speaker)
    listen = Listen(context)
    tree = py_trees.trees.BehaviourTree(listen)
    for _ in range(5):
        tree.tick()
        clock.t += 0.05
    # The apology is not said yet: the behaviour waits for it rather than failing in silence.
    assert listen.status == Status.RUNNING and speaker.said == ["Sorry, I did not understand."]
    speaker.release()
    tree.tick()
    # Written, but saying it takes sim time (~0.07 s a character): still speaking.
    assert listen.status == Status.RUNNING
    clock.t += 2.0
    tree.tick()
    assert listen.status == Status.FAILURE
    assert context.last_failure.endswith("not understood: 'make me a sandwich'")
    assert blackboard("intent") is None


def test_listen_timeout_counts_waiting_not_decoding(tmp_path, house, language):
    # Nothing more to hear: the timeout passes in sim time and the robot says so.
    context, clock = make_context(house, ScriptedVoiceInput([], language))
    assert run_tree(Listen(context, timeout=2.0), clock, dt=0.1) == Status.FAILURE
    assert context.services["speaker"].said == ["I did not hear a command."]
    # The timeout, then the time it takes to say why (sim time: the fake speaker's shortest).
    assert 2.0 + speaking_time("I did not hear a command.") <= clock.t <= 2.3 + speaking_time("I did not hear a command.")
    assert "nothing heard within 2 s" in context.last_failure

    # A slow recognizer: 4 s of sim time pass while it decodes, yet a 0.5 s timeout does not fire.
    release = threading.Event()

    class SlowRecognizer:
        def recognize(self, samples, grammar="command"):
            release.wait(30)
            return "go to the kitchen"

    wav = write_wav(tmp_path / "quiet.wav", np.zeros(8000, np.int16))
    context, clock = make_context(house, ScriptedVoiceInput([wav], language, recognizer=SlowRecognizer()))
    status = run_tree(Listen(context, timeout=0.5), clock, dt=0.1,
                      on_tick=lambda n: release.set() if n == 40 else None)
    assert status == Status.SUCCESS and clock.t > 3.5
    assert blackboard("intent") == Intent("go", None, "kitchen")


def test_microphone_input_segments_a_stream_and_decodes_the_utterance(tmp_path, house, language, recognizer):
    speech = load_speech(espeak(tmp_path / "find.wav", "find the apple"))
    silence = np.zeros(16000, np.int16)
    rng = np.random.default_rng(0)
    stream = np.concatenate([silence, speech, silence, silence]) + rng.integers(-3, 4, 16000 * 3 + len(speech))
    stream = stream.astype(np.int16).tobytes()

    def frames():  # 30 ms blocks; the person starts talking once the robot listens (speech before is dropped)
        while not voice.requests:
            time.sleep(0.01)
        yield from (stream[i:i + 960] for i in range(0, len(stream), 960))

    voice = MicrophoneVoiceInput(language, frames=frames, recognizer=recognizer)
    context, clock = make_context(house, voice)
    assert run_tree(Listen(context, timeout=30.0), clock) == Status.SUCCESS, context.last_failure
    assert blackboard("intent") == Intent("find", "apple", None)
    assert voice.live


# --- confirm_command -------------------------------------------------------------------------------------

def confirm_after(context, clock, command: Intent, **params):
    py_trees.blackboard.Blackboard.set("/intent", command)
    return run_tree(ConfirmCommand(context, gesture=False, **params), clock)


def test_confirm_by_voice_yes_no_and_unclear(house, language):
    take = Intent("take", "drink", "kitchen")
    context, clock = make_context(house, ScriptedVoiceInput(["maybe", "yes please"], language))
    assert confirm_after(context, clock, take) == Status.SUCCESS
    assert context.services["speaker"].said == ["You want me to take the drink to the kitchen. Is that right?",
                                                "Please answer yes or no.", "Okay."]
    assert blackboard("confirmed_by") == "voice"

    context, clock = make_context(house, ScriptedVoiceInput(["no"], language))
    assert confirm_after(context, clock, take) == Status.FAILURE
    assert context.last_failure.endswith("command rejected")
    assert context.services["speaker"].said[-1] == "Okay, I will not do it."


def test_confirm_by_a_spoken_yes_wav(tmp_path, house, language, recognizer):
    voice = ScriptedVoiceInput([espeak(tmp_path / "yes.wav", "yes")], language, recognizer=recognizer)
    context, clock = make_context(house, voice)
    assert confirm_after(context, clock, Intent("find", "apple")) == Status.SUCCESS
    assert [e.data["text"] for e in context.events if e.kind == "heard"] == ["yes"]


def test_confirm_without_an_answer_times_out_with_a_spoken_reason(house, language):
    context, clock = make_context(house, ScriptedVoiceInput([], language))
    assert confirm_after(context, clock, Intent("stop"), timeout=3.0) == Status.FAILURE
    said = context.services["speaker"].said
    assert said[-1] == "I did not get an answer, so I will not do it."
    # The question is said first, then the timeout runs, then the reason is said.
    spoken = speaking_time(said[0]) + speaking_time(said[-1])
    assert 3.0 + spoken <= clock.t <= 3.2 + spoken
    assert "no confirmation within 3 s" in context.last_failure


class ScriptedGestures:
    """A gesture watcher that 'sees' the labels it is given, one per frame (then the last one again)."""

    def __init__(self, labels):
        self.labels = list(labels)

    def submit(self, rgb):
        from concurrent.futures import Future

        future = Future()
        label = self.labels.pop(0) if len(self.labels) > 1 else self.labels[0]
        future.set_result(type("Result", (), {"gesture": label})())
        return future


def test_one_stray_frame_neither_rejects_nor_confirms(house, language):
    # A thumbs down read from one frame (e.g. a thumb cut by the image border) must not reject the command.
    gestures = ScriptedGestures(["thumbs_down", "thumbs_up", "none", "thumbs_up", "thumbs_up"])
    context, clock = make_context(house, ScriptedVoiceInput([], language), robot=FakeRobot(), gestures=gestures)
    py_trees.blackboard.Blackboard.set("/intent", Intent("go", None, "kitchen"))
    assert run_tree(ConfirmCommand(context, period=0.5), clock) == Status.SUCCESS, context.last_failure
    assert blackboard("confirmed_by") == "gesture:thumbs_up"
    assert context.robot.captures == 5  # confirmed on the 2nd of two agreeing frames, not before


def living_room_scenario(house, image: Path | None = None) -> Scenario:
    """The robot starts at the living-room location, which faces the person holding up their photo."""
    person = house.person if image is None else dataclasses.replace(house.person, image=image)
    return Scenario(dataclasses.replace(house, start=house.location("living room").pose, person=person), seed=0)


#: A generous sim-time safety net: the sim runs on while MediaPipe loads and classifies (wall time), so on a
#: loaded machine more sim time passes; the behaviours' own timeouts do not count that time.
SIM_LIMIT = 150

CONFIRM_TASK = """
    task: confirm_by_gesture
    root:
      sequence:
        - listen: {timeout: 5}
        - move_head: {pan: 0.0, tilt: -0.3}
        - confirm_command: {timeout: 10}
    """


@pytest.mark.sim
def test_confirm_by_thumbs_up_on_the_head_camera(tmp_path, house, language):
    task = load_task(write_task(tmp_path, CONFIRM_TASK), house)
    voice = ScriptedVoiceInput(["go to the kitchen"], language)  # no spoken answer: the photo answers
    options = RunOptions(run_dir=tmp_path / "run", time_limit=SIM_LIMIT, services={"voice_input": voice}, speak=False)
    report = MissionRunner(task, living_room_scenario(house), options).run()
    assert report.success, (report.failure, report.events)
    confirmed = [e for e in report.events if e["kind"] == "confirmed"]
    assert confirmed and confirmed[0]["by"] == "gesture:thumbs_up"
    from rerun.chunk import RrdReader

    paths = {chunk.entity_path for chunk in RrdReader(str(report.recording)).stream().to_chunks()}
    assert {"/speech/in", "/speech/out", "/events"} <= paths  # the heard command and the question, recorded


@pytest.mark.sim
def test_thumbs_down_on_the_head_camera_rejects(tmp_path, house, language):
    down = tmp_path / "thumbs_down.jpg"
    cv2.imwrite(str(down), cv2.flip(cv2.imread(str(house.person.image)), 0))  # the thumb now points down
    task = load_task(write_task(tmp_path, CONFIRM_TASK), house)
    options = RunOptions(run_dir=tmp_path / "run", time_limit=SIM_LIMIT, speak=False,
                         services={"voice_input": ScriptedVoiceInput(["find the drink"], language)})
    report = MissionRunner(task, living_room_scenario(house, down), options).run()
    assert not report.success and report.failure.endswith("command rejected")
    assert [e["gesture"] for e in report.events if e["kind"] == "gesture"] == ["thumbs_down"]


# --- wait_for_gesture --------------------------------------------------------------------------------------

def test_wait_for_gesture_times_out_into_a_spoken_safe_abort(house):
    robot = FakeRobot()
    context, clock = make_context(house, robot=robot)
    behaviour = WaitForGesture(context, kinds=["thumbs_up"], timeout=1.5, period=0.25)
    assert run_tree(behaviour, clock) == Status.FAILURE
    # A frame every 0.25 s of sim time however slow MediaPipe is (its first frame loads the models); base stopped.
    assert robot.stops == 1 and 6 <= robot.captures <= 8
    assert context.services["speaker"].said == ["I did not see a gesture, so I will stop here."]
    assert "no gesture (thumbs_up) within 1.5 s" in context.last_failure
    assert blackboard("gesture") is None


def test_wait_for_gesture_rejects_an_unknown_gesture_name(tmp_path, house):
    path = write_task(tmp_path, "task: t\nroot: {wait_for_gesture: {kinds: [thumbs_sideways]}}\n")
    with pytest.raises(UserError, match="unknown gesture 'thumbs_sideways'"):
        load_task(path, house).build(make_context(house)[0])


@pytest.mark.sim
def test_greet_person_reacts_to_the_thumbs_up(tmp_path, house):
    # tasks/greet_person.yaml without its navigation (the robot starts where navigate_to would bring it).
    data = yaml.safe_load((ROOT / "tasks" / "greet_person.yaml").read_text())
    steps = data["root"]["sequence"]
    assert steps[0] == {"navigate_to": {"location": "{location}"}}
    data["root"]["sequence"] = steps[1:]
    path = tmp_path / "greet.yaml"
    path.write_text(yaml.safe_dump(data))
    options = RunOptions(run_dir=tmp_path / "run", time_limit=SIM_LIMIT, speak=False)
    report = MissionRunner(load_task(path, house), living_room_scenario(house), options).run()
    assert report.success, report.failure
    said = [e["text"] for e in report.events if e["kind"] == "say"]
    assert said[-1].startswith("Great!")
    assert [e["gesture"] for e in report.events if e["kind"] == "gesture"] == ["thumbs_up"]


# --- run_intent ------------------------------------------------------------------------------------------

GO_TO = """
    task: go_to
    params: {location: home}
    root:
      sequence:
        - say: {text: "Going to the {location}"}
        - wait: {seconds: 0.5}
    """


def test_run_intent_builds_the_matching_task_and_ticks_it(tmp_path, house):
    write_task(tmp_path, GO_TO, "go_to.yaml")
    context, clock = make_context(house, robot=FakeRobot())
    py_trees.blackboard.Blackboard.set("/intent", Intent("go", None, "kitchen"))
    behaviour = RunIntent(context, tasks_dir=str(tmp_path))
    tips = []
    status = run_tree(behaviour, clock, dt=0.1, on_tick=lambda _: tips.append(behaviour.tip().name))
    assert status == Status.SUCCESS, context.last_failure
    assert context.services["speaker"].said == ["Going to the kitchen"]  # the intent's location, not the default
    assert 0.5 + speaking_time("Going to the kitchen") <= clock.t <= 0.8 + speaking_time("Going to the kitchen")
    assert "Wait(0.5)" in tips  # the status line / recording see the subtree's running behaviour
    assert "Going to the kitchen" not in py_trees.display.unicode_tree(behaviour)  # names, not texts
    assert "Wait" in py_trees.display.unicode_tree(behaviour)


def test_run_intent_propagates_failure_and_reports_missing_tasks(tmp_path, house):
    write_task(tmp_path, "task: find_object\nparams: {object: drink}\nroot: {back_up: {distance: 0.5}}\n",
               "find_object.yaml")
    context, clock = make_context(house, robot=None)
    py_trees.blackboard.Blackboard.set("/intent", Intent("take", "drink", "table"))
    assert run_tree(RunIntent(context, tasks_dir=str(tmp_path)), clock) == Status.FAILURE
    assert "no task file for 'take'" in context.last_failure and "take_object.yaml" in context.last_failure

    robot = FakeRobot()
    context, clock = make_context(house, robot=robot)
    py_trees.blackboard.Blackboard.set("/intent", Intent("stop"))
    assert run_tree(RunIntent(context, tasks_dir=str(tmp_path)), clock) == Status.SUCCESS
    assert robot.stops == 1


def test_intent_values_name_the_person_and_the_object_place(house):
    bring = intent_values(house, Intent("bring", "drink", None))
    assert bring["to"] == "living room" and bring["from"] == "desk" and bring["place"] == "desk"
    take = intent_values(house, Intent("take", "pringles", "table"))
    assert take["location"] == "table" and take["from"] == "desk"
    find = intent_values(house, Intent("find", "apple", None))
    assert find["location"] == "kitchen" and find["place"] == "kitchen counter"


# --- serve_command and the CLI -------------------------------------------------------------------------------

def test_serve_command_asks_again_when_not_understood(house, language):
    voice = ScriptedVoiceInput(["make me a sandwich", "robot stop", "yes"], language)
    robot = FakeRobot()
    context, clock = make_context(house, voice, robot=robot)
    root = load_task(ROOT / "tasks" / "serve_command.yaml", house).build(context)
    assert run_tree(root, clock) == Status.SUCCESS, context.last_failure
    assert context.services["speaker"].said == [
        "What can I do for you?", "Sorry, I did not understand.", "Please say the command again.",
        "You want me to stop. Is that right?", "Okay.", "Done."]
    assert robot.stops == 1


@pytest.mark.sim
def test_command_cli_runs_serve_command(tmp_path, capsys, monkeypatch):
    from servicebot.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["command", "robot stop", "--json", "--seed", "3"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["task"] == "serve_command" and report["success"] and report["failure"] is None
    assert [e["text"] for e in report["events"] if e["kind"] == "heard"] == ["robot stop", "yes"]
    assert main(["command", "robot stop", "--reply", "no", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["failure"].endswith("command rejected")
    assert main(["command", "  "]) == 2
    assert "the command is empty" in capsys.readouterr().err


def test_voice_arguments_become_the_voice_input_service(tmp_path, house):
    import argparse

    from servicebot.commands.command import add_voice_arguments, voice_services_from_args

    parser = argparse.ArgumentParser()
    add_voice_arguments(parser)
    assert voice_services_from_args(parser.parse_args([]), house) == {}  # then the microphone, if any
    wav = write_wav(tmp_path / "a.wav", np.zeros(4000, np.int16))
    args = parser.parse_args(["--text", "go to the kitchen", "--text", "yes", "--wav", str(wav)])
    voice = voice_services_from_args(args, house)["voice_input"]
    assert voice.remaining == 3
    assert voice.request().heard.text == "go to the kitchen" and voice.request("confirmation").heard.text == "yes"
    # An answer kept for the confirmation question is never taken as a command.
    language = CommandLanguage.from_house(house)
    scripted = ScriptedVoiceInput(["go to the moon", ("confirmation", "yes")], language)
    assert scripted.request().heard.text == "go to the moon"
    assert scripted.request("command").state == "exhausted"
    assert scripted.request("confirmation").heard.text == "yes"
    with pytest.raises(UserError, match="not a WAV file"):
        voice_services_from_args(parser.parse_args(["--wav", str(write_task(tmp_path, "x", "bad.wav"))]), house)
    voice.close()
