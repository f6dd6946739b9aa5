"""`servicebot run TASK`: run a task file in the simulated house.

Until the mission runner (behaviour trees compiled from task files) lands, `run` checks that the task
file is readable data, says so, and runs the simulator demo: it builds the house, drives the robot a
short pattern and prints what its sensors see.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from servicebot.commands.sim import add_world_arguments, print_summary, run_demo
from servicebot.datafile import Section


def handle_run(args: argparse.Namespace) -> int:
    task = Section.load(args.task)
    name = task.string("task", args.task.stem)
    if not args.json:
        print(f"task '{name}' ({args.task}): the mission runner is not built yet; running the simulator demo")
    summary = run_demo(args, 4.0, f"servicebot run {args.task}")
    summary["task"] = name
    print_summary(summary, args.json)
    return 0


def register(subparsers) -> None:
    run = subparsers.add_parser("run", help="run a task file (tasks/*.yaml) in the simulated house")
    run.add_argument("task", type=Path, help="task file, e.g. tasks/fetch_drink.yaml")
    run.add_argument("--json", action="store_true", help="print the report as JSON")
    add_world_arguments(run)
    run.set_defaults(handler=handle_run)
