"""`servicebot run` and `servicebot tree`: missions from task files."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from servicebot.commands.command import add_voice_arguments, voice_services_from_args
from servicebot.commands.sim import add_world_arguments, load_world_input


def handle_run(args: argparse.Namespace) -> int:
    from servicebot.behaviors.runner import MissionRunner, RunOptions
    from servicebot.behaviors.task_file import load_task, parse_param_overrides

    scenario = load_world_input(args)
    overrides = parse_param_overrides(args.param or [])
    task = load_task(args.task, scenario.house, overrides)
    options = RunOptions(gui=args.gui, record=args.record, time_limit=args.time_limit,
                         status_line=not args.json)
    options.services.update(voice_services_from_args(args, scenario.house))
    report = MissionRunner(task, scenario, options, scenario.mission.get("expect", task.expect)).run()
    print_report(report, args.json)
    return 0 if report.success else 1


def print_report(report, as_json: bool) -> None:
    """The mission report: JSON, or the final tree and one line of verdict."""
    if as_json:
        print(json.dumps(report.as_dict()))
        return
    print(report.tree_status)
    verdict = "succeeded" if report.success else f"failed: {report.failure}"
    print(f"task '{report.task}' {verdict} after {report.sim_time_s:.1f} s sim time "
          f"({report.wall_time_s:.1f} s wall); recording {report.recording}")


def handle_tree(args: argparse.Namespace) -> int:
    import py_trees

    from servicebot.behaviors.context import MissionContext
    from servicebot.behaviors.task_file import load_task, parse_param_overrides
    from servicebot.house import load_house

    house = load_house(args.house)
    task = load_task(args.task, house, parse_param_overrides(args.param or []))
    root = task.build(MissionContext(house, clock=lambda: 0.0))
    print(py_trees.display.unicode_tree(root))
    out = args.out or Path("runs") / "trees"
    out.mkdir(parents=True, exist_ok=True)
    try:
        files = py_trees.display.render_dot_tree(root, name=task.name, target_directory=str(out))
    except (FileNotFoundError, OSError) as error:  # graphviz's `dot` missing: still write the .dot source
        dot_file = out / f"{task.name}.dot"
        dot_file.write_text(py_trees.display.dot_tree(root).to_string())
        files = {"dot": str(dot_file)}
        print(f"(graphviz not found, {error.__class__.__name__}: wrote the .dot only; install graphviz for svg/png)",
              file=sys.stderr)
    print("wrote " + ", ".join(sorted(files.values())))
    return 0


def register(subparsers) -> None:
    run = subparsers.add_parser("run", help="run a task file (tasks/*.yaml) in the simulated house")
    run.add_argument("task", type=Path, help="task file, e.g. tasks/fetch_drink.yaml")
    run.add_argument("--param", action="append", metavar="KEY=VALUE", help="override a task parameter")
    run.add_argument("--record", type=Path, help="rerun recording to write (default runs/<stamp>/mission.rrd)")
    run.add_argument("--time-limit", type=float, default=300.0, help="sim seconds before giving up (default 300)")
    run.add_argument("--json", action="store_true", help="print the report as JSON")
    add_world_arguments(run)
    add_voice_arguments(run)
    run.set_defaults(handler=handle_run)

    tree = subparsers.add_parser("tree", help="print a task's behaviour tree and write it as dot/svg")
    tree.add_argument("task", type=Path, help="task file")
    tree.add_argument("--param", action="append", metavar="KEY=VALUE", help="override a task parameter")
    tree.add_argument("--out", type=Path, help="folder for the drawings (default runs/trees)")
    tree.add_argument("--house", type=Path, default=Path(__file__).resolve().parents[2] / "assets" / "house.yaml")
    tree.set_defaults(handler=handle_tree)
