"""`servicebot grasp`: the exact JSON form, judged by ground truth; user mistakes exit 2 with one line."""
from __future__ import annotations

import json

import pytest

from servicebot.cli import main


@pytest.mark.sim
def test_grasp_command_lifts_the_drink_and_prints_the_json(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)   # the run directory goes under ./runs
    code = main(["grasp", "drink", "--json", "--known-pose", "--seed", "3"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0, out
    assert {"success", "arm", "lift_m", "held_s", "sim_time_s"} <= set(out)
    assert out["success"] is True and out["arm"] == "left"
    assert out["lift_m"] >= 0.05 and out["held_s"] >= 2.0 and out["sim_time_s"] > 0
    assert "ground truth" in out["pose_source"]   # --known-pose: not perception, and it says so


def test_grasp_command_names_an_unknown_object(capsys):
    assert main(["grasp", "teapot", "--json"]) == 2
    err = capsys.readouterr().err
    assert "teapot" in err and "drink" in err and "Traceback" not in err
