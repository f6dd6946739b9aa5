"""Scenario suites: parallel workers, outcomes, failures grouped by cause, malformed files reported."""
from __future__ import annotations

import pytest

from servicebot.behaviors.suite import run_suite

pytestmark = pytest.mark.sim


def test_suite_runs_in_parallel_and_groups_failures(tmp_path):
    (tmp_path / "task.yaml").write_text("task: backup\nparams: {distance: 0.4}\nroot: {back_up: {distance: '{distance}'}}\n")
    (tmp_path / "s1.yaml").write_text("task: task.yaml\nseed: 1\ntime_limit: 20\nexpect: [{no_wall_collisions: {}}]\n")
    # Backing into the wall behind: the mission must end in a clear abort, which this scenario expects.
    (tmp_path / "s2.yaml").write_text("task: task.yaml\nseed: 2\nrobot: {start: [0.4, 7.0, 0]}\n"
                                      "params: {distance: 1.0}\noutcome: abort\ntime_limit: 20\n")
    (tmp_path / "s3.yaml").write_text("task: task.yaml\nseeed: 3\n")  # malformed
    summary = run_suite(sorted(tmp_path.glob("s*.yaml")), jobs=2)
    by_name = {r["scenario"]: r for r in summary["results"]}
    assert by_name["s1.yaml"]["ok"] and by_name["s1.yaml"]["success"]
    assert by_name["s2.yaml"]["ok"] and not by_name["s2.yaml"]["success"] and by_name["s2.yaml"]["failure"]
    assert not by_name["s3.yaml"]["ok"] and "unknown key 'seeed'" in by_name["s3.yaml"]["failure"]
    assert summary["failures_by_cause"] == {"bad input": 1}
    assert summary["scenarios"] == 3 and summary["success_rate"] == pytest.approx(2 / 3, abs=1e-3)
