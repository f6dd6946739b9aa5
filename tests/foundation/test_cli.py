"""The `servicebot` command: the forms the issues name, and one-line errors with exit code 2."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from servicebot.skills.gridmap import GridMap


def servicebot(*args, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "servicebot.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env=env)


def assert_user_error(result, *fragments):
    assert result.returncode == 2, result
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_info_json_shows_21_dof_by_group():
    result = servicebot("info", "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    assert info["dof"] == 21
    sizes = {group: len(joints) for group, joints in info["groups"].items()}
    assert sizes == {"base": 3, "head": 2, "left_arm": 7, "right_arm": 7, "left_gripper": 1, "right_gripper": 1}
    assert {"lidar", "rgbd_camera", "odometry"} <= set(info["sensors"])
    assert info["sensors"]["rgbd_camera"]["width"] == 640
    assert "kitchen" in info["locations"] and "drink" in info["objects"]


def test_bad_house_file_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "house.yaml"
    catalog = Path(__file__).resolve().parents[2] / "assets" / "objects.yaml"
    bad.write_text(f"name: broken\nsize: [10, 13]\ncatalog: {catalog}\nwalls: 3\n")
    assert_user_error(servicebot("info", "--house", str(bad)), str(bad), "walls", "expected a list")
    assert_user_error(servicebot("info", "--house", str(tmp_path / "missing.yaml")), "file not found")
    (tmp_path / "nocat.yaml").write_text("name: x\nsize: [10, 13]\n")
    assert_user_error(servicebot("info", "--house", str(tmp_path / "nocat.yaml")), "catalog", "not found")


def test_map_writes_a_map_server_pair(tmp_path):
    result = servicebot("map", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    grid = GridMap.load(tmp_path / "map.yaml")
    assert grid.resolution == 0.05 and grid.occupied.sum() > 1000


def test_unknown_benchmark_lists_the_known_ones():
    assert_user_error(servicebot("bench", "nope"), "unknown benchmark 'nope'", "sim")


@pytest.mark.sim
def test_sim_prints_a_sensor_summary_as_clean_json():
    result = servicebot("sim", "--seconds", "1", "--json", "--seed", "2")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)  # nothing but the JSON on stdout
    assert summary["laser"]["beams"] >= 360 and summary["camera"]["size"] == [640, 480]
    assert summary["odometry"]["distance_m"] > 0.1 and summary["collisions"] == 0


@pytest.mark.sim
def test_run_fetch_drink_works(tmp_path):
    """The README's main command: a whole mission, judged by ground truth."""
    result = servicebot("run", "tasks/fetch_drink.yaml", "--json", timeout=900)
    report = json.loads(result.stdout)
    assert report["task"] == "fetch_drink"
    assert report["success"] and result.returncode == 0, (report["failure"], result.stderr[-2000:])
    # The recording, read back with rerun's own reader, holds every stream a replay shows.
    from rerun.chunk import RrdReader

    paths = {chunk.entity_path for chunk in RrdReader(report["recording"]).stream().to_chunks()}
    for stream in ("/world/house", "/map/occupancy", "/world/robot/truth", "/world/robot/estimate", "/world/scan",
                   "/world/particles", "/world/path/planned", "/world/path/smoothed", "/world/objects/drink",
                   "/camera/rgb", "/camera/depth", "/camera/rgb/segmentation", "/camera/rgb/detections",
                   "/joints/la_1", "/gripper/contacts", "/tree", "/speech/out", "/events"):
        assert stream in paths, (stream, sorted(paths))


@pytest.mark.sim
def test_command_robot_take_the_pringles_to_the_table_works(tmp_path):
    """The README's spoken-command example, typed: understood, confirmed, carried out, judged by ground truth."""
    result = servicebot("command", "robot take the pringles to the table", "--json", timeout=900)
    report = json.loads(result.stdout)
    assert report["task"] == "serve_command"
    assert report["success"] and result.returncode == 0, (report["failure"], result.stderr[-2000:])
    assert [e["text"] for e in report["events"] if e["kind"] == "heard"][:2] == \
        ["robot take the pringles to the table", "yes"]
    assert any(e["kind"] == "placed" and e["object"] == "pringles" for e in report["events"])


@pytest.mark.sim
def test_bench_sim_prints_its_figures():
    result = servicebot("bench", "sim", "--json", "--quick")
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    for key in ("physics_steps_per_s", "lidar_scans_per_s", "rgbd_fps_640x480", "rgbd_fps_320x240"):
        assert figures[key] > 0
    assert figures["renderer"] in ("egl", "tiny")


def test_gui_without_a_display_says_what_to_do():
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    assert_user_error(servicebot("sim", "--gui", "--seconds", "0.5", env=env), "--gui needs a display")


@pytest.mark.sim
@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run not installed (bin/servicebot installs it)")
def test_gui_starts_on_a_virtual_display():
    result = subprocess.run(["xvfb-run", "-a", sys.executable, "-m", "servicebot.cli", "sim", "--gui", "--seconds",
                             "0.5", "--json"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    assert json.loads(result.stdout.strip().splitlines()[-1])["sim_time_s"] > 0.4


def test_tree_prints_and_draws_a_task(tmp_path):
    task = tmp_path / "t.yaml"
    task.write_text("task: t\nroot: {sequence: [{say: {text: hi}}, {wait: {seconds: 1}}]}\n")
    result = servicebot("tree", str(task), "--out", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    assert "Say" in result.stdout and "Wait" in result.stdout
    assert (tmp_path / "out" / "t.dot").is_file()


def test_run_with_a_bad_task_is_one_line(tmp_path):
    task = tmp_path / "t.yaml"
    task.write_text("task: t\nroot: {sayy: {text: hi}}\n")
    assert_user_error(servicebot("run", str(task)), "unknown behaviour 'sayy'", "did you mean 'say'")


def test_scenarios_with_an_unreachable_ray_cluster_is_one_line():
    result = servicebot("scenarios", "scenarios/missions/malformed_task.yaml", "--ray", "127.0.0.1:9")
    assert_user_error(result, "--ray 127.0.0.1:9", "nothing answers there", "ray start --head")
    result = servicebot("scenarios", "no/such/folder")
    assert_user_error(result, "no/such/folder", "no such scenario file or folder")
