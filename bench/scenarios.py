"""Suite throughput: the same seeded scenarios run with 1 worker (the baseline), with every core, and as
Ray tasks on a local Ray instance (when Ray is installed).

Issue 7: "scenarios: throughput grows with --jobs up to the core count". Each scenario is a go_to mission
(the robot starts at home with start noise it is not told about and drives to a location), so the
missions are alike but not identical. Figures: scenarios per minute of wall time for each setting and
its ratio over the 1-worker baseline; every setting must also get every mission right.

Each mission is its own process (PyBullet is single-threaded per client), so on a 2-core machine the
ideal ratio at 2 jobs is 2 minus the cost of starting workers and of the two processes sharing the
memory bus.
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from missions import scenario_text  # noqa: E402

TASKS = Path(__file__).resolve().parents[1] / "tasks"
GOALS = ("kitchen", "table", "desk", "shelf", "living room", "entrance")


def write_suite(folder: Path, n: int) -> list[Path]:
    files = []
    for i in range(n):
        path = folder / f"go_to_{i:02d}.yaml"
        path.write_text(scenario_text("go_to", {"location": GOALS[i % len(GOALS)]}, 100 + i, "drink", 120, TASKS))
        files.append(path)
    return files


def run(quick: bool = False) -> dict:
    from servicebot.behaviors.suite import run_suite

    n = 2 if quick else 6
    cores = os.cpu_count() or 1
    settings = {"jobs_1": {"jobs": 1}}
    for jobs in range(2, cores + 1):
        settings[f"jobs_{jobs}"] = {"jobs": jobs}
    try:
        import ray  # noqa: F401

        settings["ray_local"] = {"ray_address": "auto"}
    except ImportError:
        pass
    out: dict = {"scenarios": n, "cores": cores}
    with tempfile.TemporaryDirectory(prefix="bench_scenarios_") as tmp:
        files = write_suite(Path(tmp), n)
        for name, kwargs in settings.items():
            if "ray_address" in kwargs:
                os.environ["RAY_ADDRESS"] = ""  # a local instance, not a cluster this machine may know
            summary = run_suite(files, **kwargs)
            out[name] = {"scenarios_per_minute": summary["scenarios_per_minute"], "wall_time_s": summary["wall_time_s"],
                         "ok": f"{summary['ok']}/{summary['scenarios']}", "workers": summary["jobs"],
                         "median_sim_time_s": summary["median_sim_time_s"]}
    base = out["jobs_1"]["scenarios_per_minute"]
    for name in settings:
        if name != "jobs_1":
            out[name]["throughput_ratio_over_1_job"] = round(out[name]["scenarios_per_minute"] / base, 2)
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=1))
