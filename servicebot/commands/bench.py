"""`servicebot bench NAME [--json]`: run one of the benchmarks in bench/ and print its figures.

A benchmark is ``bench/<name>.py`` with ``run(quick: bool = False) -> dict`` that measures ours and its
baseline in the same run and returns the figures; this command prints them (as JSON with --json).
"""
from __future__ import annotations

import argparse
import importlib.util
import json
from pathlib import Path

from servicebot.errors import UserError

BENCH_DIR = Path(__file__).resolve().parents[2] / "bench"


def available() -> list[str]:
    return sorted(p.stem for p in BENCH_DIR.glob("*.py") if not p.stem.startswith("_"))


def load(name: str):
    path = BENCH_DIR / f"{name}.py"
    if not path.is_file():
        raise UserError(f"unknown benchmark '{name}'; known benchmarks: {', '.join(available())}")
    spec = importlib.util.spec_from_file_location(f"servicebot_bench_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def handle(args: argparse.Namespace) -> int:
    result = load(args.name).run(quick=args.quick)
    if args.json:
        print(json.dumps(result))
    else:
        width = max(len(k) for k in result)
        for key, value in result.items():
            print(f"{key:<{width}}  {value}")
    return 0


def register(subparsers) -> None:
    parser = subparsers.add_parser("bench", help="run a benchmark (sim, astar, ik, ...) and print its figures",
                                   description=__doc__)
    parser.add_argument("name", help=f"benchmark name: one of {', '.join(available()) or '(none yet)'}")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--quick", action="store_true", help="a smaller run, for smoke tests")
    parser.set_defaults(handler=handle)
