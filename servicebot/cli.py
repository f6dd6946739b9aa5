"""The `servicebot` command.

Each subcommand lives in a module of :mod:`servicebot.commands` that defines ``register(subparsers)``;
the parser is assembled from whatever modules are there, so an area adds its commands without touching
this file. User mistakes raise :class:`servicebot.errors.UserError`: one line on stderr, exit code 2.
"""
from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from servicebot import commands
from servicebot.errors import UserError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="servicebot",
        description="A domestic service robot in simulation: run missions, drive the robot, inspect its skills.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subparsers.required = True
    for module_info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{module_info.name}")
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.handler(args)
    except UserError as error:
        print(f"servicebot {args.command}: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("servicebot: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `servicebot info --json | head`: the reader left, nothing is wrong
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    return int(code or 0)


if __name__ == "__main__":
    sys.exit(main())
