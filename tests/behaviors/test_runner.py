"""A real mission in the simulator: the runner ticks the tree, records with rerun and scores by ground truth."""
from __future__ import annotations

import json
import textwrap

import pytest

from servicebot.behaviors.runner import MissionRunner, RunOptions
from servicebot.behaviors.task_file import load_task
from servicebot.scenario import Scenario

pytestmark = pytest.mark.sim


def entity_paths(rrd):
    from rerun.chunk import RrdReader

    return {chunk.entity_path for chunk in RrdReader(str(rrd)).stream().to_chunks()}


def test_small_mission_runs_records_and_scores(tmp_path, house):
    path = tmp_path / "task.yaml"
    path.write_text(textwrap.dedent("""
        task: back_and_look
        root:
          sequence:
            - say: {text: "Backing up"}
            - parallel:
                policy: all
                children:
                  - back_up: {distance: 0.5}
                  - move_head: {pan: 0.4, tilt: -0.5}
            - wait: {seconds: 0.5}
        """))
    task = load_task(path, house)
    scenario = Scenario(house, seed=1)
    start = house.start
    expect = [{"no_wall_collisions": {}}]
    report = MissionRunner(task, scenario, RunOptions(run_dir=tmp_path / "run", time_limit=30), expect).run()
    assert report.success, report.failure
    assert 1.5 < report.sim_time_s < 10
    assert [e["kind"] for e in report.events][:2] == ["start", "say"]
    assert (tmp_path / "run" / "say_0001.wav").stat().st_size > 1000
    saved = json.loads((tmp_path / "run" / "report.json").read_text())
    assert set(saved) >= {"task", "success", "sim_time_s", "wall_time_s", "failure", "events", "recording"}
    paths = entity_paths(report.recording)
    for expected in ("/world/house", "/map/occupancy", "/world/robot/truth", "/world/scan", "/tree", "/events",
                     "/speech/out", "/joints/la_1"):
        assert expected in paths, (expected, sorted(paths))
    assert start is not None
    # Poses are sent in column batches: every tick's sample must still be there, in time order.
    from rerun.chunk import RrdReader

    truth = [c.to_record_batch() for c in RrdReader(str(report.recording)).stream().to_chunks()
             if c.entity_path == "/world/robot/truth"]
    times = [t for batch in truth for t in batch.column("sim_time").cast("int64").to_pylist()]
    assert len(times) >= 0.95 * report.sim_time_s / 0.05 and times == sorted(times)


def test_time_limit_is_a_reported_failure(tmp_path, house):
    path = tmp_path / "task.yaml"
    path.write_text("task: forever\nroot: {wait: {seconds: 100}}\n")
    report = MissionRunner(load_task(path, house), Scenario(house, seed=0),
                           RunOptions(run_dir=tmp_path / "run", time_limit=2, speak=False)).run()
    assert not report.success and "time limit" in report.failure and "Wait" in report.failure


def test_same_seed_same_mission_however_slow_the_speech_worker(tmp_path, house):
    # The robot speaks while it backs up and turns its head; the second run's speaker takes 0.4 s of wall
    # time longer for every sentence. Speaking lasts the audio's length in sim time, so both runs must
    # give the very same events at the very same sim times.
    import threading

    from servicebot.hri.speech_out import EspeakSpeaker

    class SlowSpeaker(EspeakSpeaker):
        def say(self, text):
            utterance = super().say(text)
            done, utterance.done = utterance.done, threading.Event()
            threading.Thread(target=lambda: (done.wait(30), threading.Event().wait(0.4), utterance.done.set()),
                             daemon=True).start()
            return utterance

    path = tmp_path / "task.yaml"
    path.write_text(textwrap.dedent("""
        task: talk_and_move
        root:
          sequence:
            - say: {text: "I will back up a little and look around"}
            - back_up: {distance: 0.3}
            - say: {text: "Done"}
            - move_head: {pan: 0.5}
        """))
    task = load_task(path, house)
    runs = []
    for n, speaker in enumerate((None, SlowSpeaker(tmp_path / "slow", play=False))):
        options = RunOptions(run_dir=tmp_path / f"run{n}", time_limit=30, status_line=False)
        if speaker is not None:
            options.services["speaker"] = speaker
        report = MissionRunner(task, Scenario(house, seed=4), options).run()
        assert report.success, report.failure
        runs.append([(e["t"], e["kind"], e.get("text")) for e in report.events if e["kind"] != "end"])
    assert runs[0] == runs[1]
    says = [t for t, kind, _ in runs[0] if kind == "say"]
    assert says[1] - says[0] > 2.0  # the first sentence (about 2.5 s of audio) was said before backing up
