"""Scenario suites: many seeded missions run in parallel worker processes (or as Ray tasks).

A suite is a folder of scenario files (format in ``assets/README.md``) whose mission keys say what to
run and what must come out::

    task: ../../tasks/take_object.yaml      # relative to the scenario file
    params: {object: drink, location: kitchen}
    command: [robot take the drink to the kitchen, "yes"]   # what the person says (or wav: [files])
    seed: 3
    time_limit: 180                          # sim seconds
    expect: [{object_on: {object: drink, place: kitchen counter}}]   # overrides the task's expect
    outcome: success                         # or 'abort': a clear, reported abort is the right answer

Each scenario runs in its own process (PyBullet is single-threaded per client) and reports one
:class:`ScenarioResult`; the suite summary counts successes and groups failures by cause.
"""
from __future__ import annotations

import multiprocessing
import socket
import sys
import time
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Iterable

from servicebot.errors import UserError


@dataclass
class ScenarioResult:
    scenario: str
    task: str
    seed: int
    ok: bool  # the outcome matched what the scenario expected
    success: bool  # the mission itself succeeded
    expected: str
    sim_time_s: float
    wall_time_s: float
    failure: str | None
    cause: str | None
    report: str | None = None  # the mission's report.json (events, checks), when it ran


def scenario_files(paths: Path | Iterable[Path]) -> list[Path]:
    """The scenario files named: each folder's ``*.yaml`` (sorted) and each file itself, in order."""
    files: list[Path] = []
    for path in [paths] if isinstance(paths, Path) else list(paths):
        if path.is_dir():
            found = sorted(path.glob("*.yaml"))
            if not found:
                raise UserError(f"{path}: no scenario files (*.yaml) in it")
            files.extend(found)
        elif path.is_file():
            files.append(path)
        else:
            raise UserError(f"{path}: no such scenario file or folder")
    return files


def failure_cause(failure: str | None) -> str | None:
    """A short cause for grouping: the behaviour that failed, or the kind of failure."""
    if not failure:
        return None
    if failure.startswith("time limit"):
        return "time limit"
    head = failure.split(":", 1)[0]
    return head.split("(", 1)[0].strip() or "unknown"


def run_one(path: str) -> ScenarioResult:
    """Run one scenario file (in a worker process); bad input is a reported result, never a crash."""
    from servicebot.behaviors.runner import MissionRunner, RunOptions
    from servicebot.behaviors.task_file import load_task
    from servicebot.scenario import load_scenario

    start = time.perf_counter()
    file = Path(path)
    expected = "success"
    try:
        scenario = load_scenario(file)
        mission = scenario.mission
        if "task" not in mission:
            raise UserError(f"{file}: a suite scenario needs 'task' (a task file, relative to the scenario)")
        expected = str(mission.get("outcome", "success"))
        if expected not in ("success", "abort"):
            raise UserError(f"{file}: outcome: expected 'success' or 'abort', got '{expected}'")
        task = load_task(file.parent / str(mission["task"]), scenario.house, dict(mission.get("params") or {}))
        options = RunOptions(time_limit=float(mission.get("time_limit", 300)), status_line=False,
                             run_dir=Path("runs") / "scenarios" / f"{file.stem}-{time.strftime('%H%M%S')}")
        said, wavs = mission.get("command", []), mission.get("wav", [])
        if said or wavs:  # what the person says, in order: typed lines first, then recordings
            from servicebot.hri.commands import CommandLanguage
            from servicebot.hri.voice_input import ScriptedVoiceInput

            said = [said] if isinstance(said, str) else list(said)
            wavs = [wavs] if isinstance(wavs, str) else list(wavs)
            options.services["voice_input"] = ScriptedVoiceInput.from_lists(
                said, [file.parent / w for w in wavs], language=CommandLanguage.from_house(scenario.house))
        report = MissionRunner(task, scenario, options, mission.get("expect", task.expect)).run()
        ok = report.success if expected == "success" else (not report.success and report.failure is not None)
        return ScenarioResult(file.name, task.name, scenario.seed, ok, report.success, expected, report.sim_time_s,
                              time.perf_counter() - start, report.failure, failure_cause(report.failure),
                              str(options.run_dir / "report.json"))
    except UserError as error:
        # Bad input is a clear, reported abort: right when the scenario expects one (a malformed task file).
        return ScenarioResult(file.name, "", 0, expected == "abort", False, expected, 0.0,
                              time.perf_counter() - start, str(error), "bad input")


def summarize(results: list[ScenarioResult], wall_time: float, jobs: int) -> dict:
    n = len(results)
    causes = Counter(r.cause for r in results if not r.ok and r.cause)
    sims = sorted(r.sim_time_s for r in results if r.success)
    return {
        "scenarios": n,
        "ok": sum(r.ok for r in results),
        "success_rate": round(sum(r.ok for r in results) / n, 4) if n else 0.0,
        "median_sim_time_s": round(sims[len(sims) // 2], 2) if sims else None,
        "wall_time_s": round(wall_time, 2),
        "jobs": jobs,
        "scenarios_per_minute": round(60 * n / wall_time, 2) if wall_time > 0 else None,
        "failures_by_cause": dict(causes),
        "results": [asdict(r) for r in results],
    }


def run_suite(files: Iterable[Path], jobs: int = 1, progress: Callable[[int, int, ScenarioResult], None] | None = None,
              ray_address: str | None = None) -> dict:
    files = [str(f) for f in files]
    start = time.perf_counter()
    results: list[ScenarioResult] = []
    if ray_address is not None:
        results, jobs = _run_ray(files, ray_address, progress)
    elif jobs <= 1:
        for path in files:
            results.append(run_one(path))
            if progress:
                progress(len(results), len(files), results[-1])
    else:
        ctx = multiprocessing.get_context("spawn")  # a fresh interpreter per worker: no inherited pybullet state
        with ctx.Pool(jobs) as pool:
            for result in pool.imap_unordered(run_one, files):
                results.append(result)
                if progress:
                    progress(len(results), len(files), result)
    results.sort(key=lambda r: r.scenario)
    return summarize(results, time.perf_counter() - start, jobs)


def _run_ray(files: list[str], address: str, progress) -> tuple[list[ScenarioResult], int]:
    """The scenarios as Ray tasks (one CPU each) on the cluster at ``address`` ('auto': the running cluster,
    else a local instance); returns the results and the cluster's CPU count."""
    try:
        import ray
    except ImportError:
        raise UserError("--ray needs Ray: install the extra with `.venv/bin/pip install 'servicebot[ray]'`") from None
    options = dict(ignore_reinit_error=True, include_dashboard=False, log_to_driver=False, logging_level="warning")
    try:
        if address == "auto":
            try:  # a running cluster if there is one, else a local instance
                ray.init(address="auto", **options)
            except (ConnectionError, RuntimeError):
                ray.init(**options)
        else:
            _check_reachable(address)
            ray.init(address=address, **options)
    except (ConnectionError, RuntimeError, ValueError) as error:
        raise UserError(f"--ray {address}: cannot reach a Ray cluster there ({error}); start one with "
                        f"`ray start --head` or use --ray auto for a local instance") from None
    try:
        cpus = int(ray.cluster_resources().get("CPU", 0))
        remote = ray.remote(num_cpus=1)(run_one)
        pending = [remote.remote(f) for f in files]
        results = []
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            results.append(ray.get(done[0]))
            if progress:
                progress(len(results), len(files), results[-1])
        return results, cpus
    finally:
        ray.shutdown()


def _check_reachable(address: str, timeout: float = 3.0) -> None:
    """Fail at once with a clear message when nothing answers at a Ray address (ray.init would retry for
    minutes)."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise UserError(f"--ray {address}: expected HOST:PORT (e.g. 10.0.0.5:6379 or ray://10.0.0.5:10001) or 'auto'")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as error:
        raise UserError(f"--ray {address}: nothing answers there ({error.strerror or error}); start a cluster "
                        f"with `ray start --head`, or use --ray auto for a local instance") from None


def print_progress(done: int, total: int, result: ScenarioResult) -> None:
    width = 30
    filled = int(width * done / total)
    mark = "ok" if result.ok else f"FAIL ({result.cause})"
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total}  {result.scenario}: {mark}\033[K")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()
