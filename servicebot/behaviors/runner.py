"""Run a task in the simulated house: build the world and the tree, tick, record, score, report.

The loop is the classic one: the simulator advances a fixed slice of sim time (``tick_period``, 20 Hz
by default), then the tree is ticked once. Behaviours see only the robot interface; the scorer alone
reads ground truth, after (and while) the mission runs, to decide success.
"""
from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import py_trees
from py_trees.common import Status

from servicebot.behaviors.context import MissionContext
from servicebot.behaviors.task_file import Task
from servicebot.scenario import Scenario


@dataclass
class RunOptions:
    gui: bool = False
    record: Path | None = None  # .rrd path; default runs/<stamp>/mission.rrd
    run_dir: Path | None = None
    time_limit: float = 300.0  # sim seconds
    tick_period: float = 0.05
    status_line: bool = True  # a live line on stderr
    services: dict[str, Any] = field(default_factory=dict)  # extra or replacement services (tests)
    speak: bool = True
    #: Scoring-side observers: each is called once as ``observer(world, context)`` when the mission starts
    #: (e.g. to sample ground truth against the robot's estimate); behaviours never see them.
    observers: list[Callable[[Any, MissionContext], Any]] = field(default_factory=list)


@dataclass
class MissionReport:
    task: str
    success: bool
    sim_time_s: float
    wall_time_s: float
    failure: str | None
    events: list[dict]
    recording: str
    tree_status: str = ""
    checks: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"task": self.task, "success": self.success, "sim_time_s": round(self.sim_time_s, 3),
                "wall_time_s": round(self.wall_time_s, 3), "failure": self.failure, "events": self.events,
                "recording": self.recording, "checks": self.checks}


def new_run_dir(base: Path = Path("runs")) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    path = base / stamp
    n = 1
    while path.exists():
        n += 1
        path = base / f"{stamp}-{n}"
    path.mkdir(parents=True)
    return path


def tip_name(root: py_trees.behaviour.Behaviour) -> str:
    tip = root.tip()
    return tip.name if tip is not None else root.name


class MissionRunner:
    """One mission: ``MissionRunner(task, scenario, options).run() -> MissionReport``."""

    def __init__(self, task: Task, scenario: Scenario, options: RunOptions | None = None,
                 expect: list[dict] | None = None):
        self.task, self.scenario = task, scenario
        self.options = options or RunOptions()
        self.expect = expect

    def run(self) -> MissionReport:
        from servicebot.recording import Recorder
        from servicebot.sim.faults import FaultInjector
        from servicebot.sim.interface import RobotInterface
        from servicebot.sim.scoring import Scorer
        from servicebot.sim.world import SimWorld

        opts = self.options
        run_dir = opts.run_dir or new_run_dir()
        run_dir.mkdir(parents=True, exist_ok=True)
        recording = opts.record or run_dir / "mission.rrd"
        wall = time.perf_counter()
        world = SimWorld(self.scenario.house, seed=self.scenario.seed, gui=opts.gui, noise=self.scenario.noise,
                         start=self.scenario.true_start, odometry_origin=self.scenario.house.start)
        services: dict[str, Any] = {}
        try:
            robot = RobotInterface(world)
            context = MissionContext(self.scenario.house, clock=lambda: world.time, robot=robot, services=services)
            services.update(self._default_services(context, run_dir))
            services.update(opts.services)
            recorder = Recorder(recording, world, self.scenario.house)
            context.listeners.append(recorder.log_event)
            services["recorder"] = recorder
            for observer in opts.observers:
                observer(world, context)
            root = self.task.build(context)
            tree = py_trees.trees.BehaviourTree(root)
            tree.setup(timeout=15)
            scorer = Scorer(world, self.scenario.house)
            faults = FaultInjector(world, self.scenario.mission.get("events", []), str(self.scenario.file or "scenario"))
            context.event("start", task=self.task.name, seed=self.scenario.seed)
            status = Status.RUNNING
            last_line = 0.0
            last_particles = -1.0
            slowest = (0.0, "")  # wall seconds of the slowest tick and the behaviour it ended in
            while world.time < opts.time_limit:
                tick_start = time.perf_counter()
                tree.tick()
                tick_wall = time.perf_counter() - tick_start
                if tick_wall > slowest[0]:
                    slowest = (tick_wall, tip_name(root))
                localizer = services.get("localizer")
                estimate = getattr(localizer, "estimate", None)
                recorder.log_tick(root, world.time, estimate=None if estimate is None else np.asarray(estimate))
                particles = getattr(localizer, "particles", None)
                if particles is not None and world.time - last_particles >= 0.5:
                    last_particles = world.time
                    recorder.log_particles(np.asarray(particles))
                scorer.observe(context)
                for description in faults.update(context.events):
                    context.event("fault", detail=description)
                status = root.status
                if status in (Status.SUCCESS, Status.FAILURE):
                    break
                world.step(seconds=opts.tick_period)
                if opts.status_line and time.perf_counter() - last_line > 0.2:
                    last_line = time.perf_counter()
                    self._status(f"[{world.time:7.1f} s sim] {tip_name(root)}")
            if opts.status_line:
                self._status("", end="\n")
            failure = None
            if status == Status.RUNNING:
                failure = f"time limit of {opts.time_limit:g} s sim time reached during {tip_name(root)}"
                root.stop(Status.INVALID)
            elif status == Status.FAILURE:
                failure = context.last_failure or f"{tip_name(root)} failed"
                self._say_why(context, services)
            checks = scorer.judge(self.expect if self.expect is not None else [], context)
            success = status == Status.SUCCESS and all(c["ok"] for c in checks.values())
            if status == Status.SUCCESS and not success:
                failure = "; ".join(f"{k}: {c['detail']}" for k, c in checks.items() if not c["ok"])
            context.event("end", success=success, failure=failure,
                          slowest_tick={"ms": round(1000 * slowest[0], 1), "behaviour": slowest[1]})
            report = MissionReport(self.task.name, success, world.time, time.perf_counter() - wall, failure,
                                   [e.as_dict() for e in context.events], str(recording),
                                   py_trees.display.unicode_tree(root, show_status=True), checks)
            recorder.close()
            (run_dir / "report.json").write_text(json.dumps(report.as_dict(), indent=2))
            return report
        finally:
            speaker = services.get("speaker")
            if speaker is not None and hasattr(speaker, "wait"):
                speaker.wait(10)  # let the last sentence be written before the worker stops
            for name, service in services.items():
                if name != "recorder" and hasattr(service, "close"):
                    service.close()
            world.close()

    @staticmethod
    def _say_why(context: MissionContext, services: dict[str, Any]) -> None:
        """An aborted mission ends with the robot saying why, unless the failing behaviour already did."""
        failure = next((e for e in reversed(context.events) if e.kind == "failure"), None)
        said = next((e for e in reversed(context.events) if e.kind == "say"), None)
        if failure is None or (said is not None and said.data.get("behaviour") == failure.data.get("behaviour")):
            return
        reason = failure.data.get("reason", "something went wrong")
        text = f"I have to stop: {reason}."
        context.event("say", behaviour="mission", text=text)
        speaker = services.get("speaker")
        if speaker is not None:
            speaker.say(text)

    def _default_services(self, context: MissionContext, run_dir: Path) -> dict[str, Any]:
        """Speaker, command language, gesture watcher, and the microphone when there is one.

        Typed or recorded input (``--text`` / ``--wav``) comes in ``options.services["voice_input"]``
        and replaces the microphone. Models (pocketsphinx, MediaPipe) load on first use only.
        """
        from servicebot.hri.commands import CommandLanguage
        from servicebot.hri.gesture_input import GestureWatcher

        services: dict[str, Any] = {"language": CommandLanguage.from_house(context.house),
                                    "gestures": GestureWatcher()}
        gate = None
        if "voice_input" not in self.options.services:
            from servicebot.hri.speech_in import microphone_available

            if microphone_available():
                from servicebot.hri.voice_input import MicrophoneVoiceInput

                services["voice_input"] = MicrophoneVoiceInput(services["language"])
                gate = services["voice_input"].gate
        if self.options.speak:
            from servicebot.hri.speech_out import EspeakSpeaker

            # Heard through a microphone means spoken through the loudspeaker too (muting the microphone).
            services["speaker"] = EspeakSpeaker(run_dir, play=None if gate is not None else False, gate=gate)
        return services

    @staticmethod
    def _status(text: str, end: str = "") -> None:
        if sys.stderr.isatty():
            sys.stderr.write("\r\033[K" + text + end)
            sys.stderr.flush()
