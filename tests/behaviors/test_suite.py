"""Scenario suites: parallel workers, outcomes, failures grouped by cause, malformed files reported."""
from __future__ import annotations

import pytest

from servicebot.behaviors.suite import run_suite

pytestmark = pytest.mark.sim


def write_suite(tmp_path):
    (tmp_path / "task.yaml").write_text("task: backup\nparams: {distance: 0.4}\nroot: {back_up: {distance: '{distance}'}}\n")
    (tmp_path / "s1.yaml").write_text("task: task.yaml\nseed: 1\ntime_limit: 20\nexpect: [{no_wall_collisions: {}}]\n")
    # Backing into the wall behind: the mission must end in a clear abort, which this scenario expects.
    (tmp_path / "s2.yaml").write_text("task: task.yaml\nseed: 2\nrobot: {start: [0.4, 7.0, 0]}\n"
                                      "params: {distance: 1.0}\noutcome: abort\ntime_limit: 20\n")
    (tmp_path / "s3.yaml").write_text("task: task.yaml\nseeed: 3\n")  # malformed
    return sorted(tmp_path.glob("s*.yaml"))


def check_summary(summary):
    by_name = {r["scenario"]: r for r in summary["results"]}
    assert by_name["s1.yaml"]["ok"] and by_name["s1.yaml"]["success"]
    assert by_name["s2.yaml"]["ok"] and not by_name["s2.yaml"]["success"] and by_name["s2.yaml"]["failure"]
    assert not by_name["s3.yaml"]["ok"] and "unknown key 'seeed'" in by_name["s3.yaml"]["failure"]
    assert summary["failures_by_cause"] == {"bad input": 1}
    assert summary["scenarios"] == 3 and summary["success_rate"] == pytest.approx(2 / 3, abs=1e-3)


def test_suite_runs_in_parallel_and_groups_failures(tmp_path):
    summary = run_suite(write_suite(tmp_path), jobs=2)
    check_summary(summary)
    assert summary["jobs"] == 2


def test_suite_runs_as_ray_tasks_on_a_local_instance(tmp_path, monkeypatch):
    import ray  # noqa: F401 - the test extra installs it; users get it with servicebot[ray]
    monkeypatch.setenv("RAY_ADDRESS", "")  # never join a cluster the machine may have: start a local one
    files = write_suite(tmp_path)
    monkeypatch.chdir(tmp_path)  # the workers' run folders go here, not into the checkout
    summary = run_suite(files, ray_address="auto")
    check_summary(summary)
    assert summary["jobs"] >= 1  # the local instance's CPUs
    assert all(r["report"] is None or (tmp_path / r["report"]).is_file() for r in summary["results"])


def test_a_scenario_gives_the_same_mission_again_in_the_same_worker(tmp_path, monkeypatch):
    # A worker runs many scenarios one after another: nothing a mission leaves behind (caches, the speech
    # engine, the blackboard) may change the next one. Events must match exactly, sim times included.
    import json
    from pathlib import Path

    from servicebot.behaviors.suite import run_one

    tasks = Path(__file__).resolve().parents[2] / "tasks"
    for name, location, seed in (("a.yaml", "kitchen", 100), ("b.yaml", "table", 101)):
        (tmp_path / name).write_text(f"task: {tasks / 'go_to.yaml'}\nparams: {{location: {location}}}\nseed: {seed}\n"
                                     "robot: {start: home, noise: [0.1, 0.1, 5]}\ntime_limit: 120\n")
    monkeypatch.chdir(tmp_path)

    def events(name):
        result = run_one(str(tmp_path / name))
        assert result.ok, result.failure
        return [{k: v for k, v in e.items() if k != "slowest_tick"}
                for e in json.loads(Path(result.report).read_text())["events"]]

    first = events("a.yaml")
    events("b.yaml")
    assert events("a.yaml") == first
