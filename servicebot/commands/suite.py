"""`servicebot scenarios DIR` (seeded scenario suites in parallel) and `servicebot replay FILE.rrd`."""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from servicebot.errors import UserError


def handle_scenarios(args: argparse.Namespace) -> int:
    from servicebot.behaviors.suite import print_progress, run_suite, scenario_files

    files = scenario_files(args.directory)
    if args.jobs < 1:
        raise UserError(f"--jobs must be at least 1, got {args.jobs}")
    summary = run_suite(files, jobs=args.jobs, progress=None if args.json else print_progress, ray_address=args.ray)
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{summary['ok']}/{summary['scenarios']} scenarios as expected ({100 * summary['success_rate']:.0f} %) "
              f"in {summary['wall_time_s']} s wall "
              f"{'with ' + str(args.jobs) + ' jobs' if args.ray is None else 'on Ray (' + str(summary['jobs']) + ' CPUs)'}; "
              f"median successful mission "
              f"{summary['median_sim_time_s'] if summary['median_sim_time_s'] is not None else 'n/a'} s sim time")
        for cause, count in sorted(summary["failures_by_cause"].items(), key=lambda kv: -kv[1]):
            print(f"  {count} x {cause}")
        for result in summary["results"]:
            if not result["ok"]:
                print(f"  {result['scenario']}: {result['failure']}")
    return 0 if summary["ok"] == summary["scenarios"] else 1


def handle_replay(args: argparse.Namespace) -> int:
    from rerun.chunk import RrdReader

    if not args.file.is_file():
        raise UserError(f"{args.file}: recording not found; missions write runs/<stamp>/mission.rrd")
    try:
        chunks = RrdReader(str(args.file)).stream().to_chunks()
    except Exception as error:  # noqa: BLE001 - rerun raises several types for a bad file
        raise UserError(f"{args.file}: not a readable rerun recording ({error.__class__.__name__})") from None
    viewer = shutil.which("rerun", path=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    if viewer is None:
        raise UserError("the rerun viewer is not installed in this venv; rerun bin/servicebot to reinstall")
    if args.web:
        command = [viewer, "--web-viewer", "--serve-web", str(args.file)]
        print(f"serving {args.file} ({len(chunks)} chunks) in the web viewer; open the address rerun prints")
    else:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise UserError("the rerun viewer needs a display; use --web to serve the web viewer instead")
        command = [viewer, str(args.file)]
    return subprocess.call(command)


def register(subparsers) -> None:
    scenarios = subparsers.add_parser("scenarios", help="run a folder of seeded scenario files in parallel")
    scenarios.add_argument("directory", type=Path, nargs="+", metavar="DIR",
                           help="folders of scenario files (*.yaml), or scenario files")
    scenarios.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: cores)")
    scenarios.add_argument("--ray", metavar="ADDRESS", help="run as Ray tasks on a cluster ('auto': find or start one)")
    scenarios.add_argument("--json", action="store_true", help="print the summary as JSON")
    scenarios.set_defaults(handler=handle_scenarios)

    replay = subparsers.add_parser("replay", help="open a mission recording in the rerun viewer")
    replay.add_argument("file", type=Path, help="a .rrd recording")
    replay.add_argument("--web", action="store_true", help="serve the web viewer instead of a native window")
    replay.set_defaults(handler=handle_replay)
