"""`servicebot command`: give the robot a spoken or typed command, as a person in the house would.

    servicebot command "robot take the drink to the kitchen" [--seed N] [--json]
    servicebot command --wav FILE [FILE ...] [--reply TEXT ...] [--seed N] [--json]

Runs ``tasks/serve_command.yaml`` (listen -> confirm -> run the matching task) in the simulated house
with that input and prints the same report as ``servicebot run --json``. The robot asks for
confirmation; ``--reply`` is what the person answers to that question, typed (default "yes" when only
the command is given; a reply is never taken as a command). Further WAV files are said in order, to
whatever the robot asks next. With ``--reply ""`` nobody answers by voice and only a thumbs up seen
by the head camera confirms.

The input options ``--text`` / ``--wav`` are also for ``servicebot run`` (any task that listens):
:func:`add_voice_arguments` adds them to a parser, :func:`voice_services_from_args` turns them into the
mission's ``voice_input`` service.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from servicebot.commands.sim import add_world_arguments, load_world_input
from servicebot.errors import UserError

SERVE_COMMAND = Path(__file__).resolve().parents[2] / "tasks" / "serve_command.yaml"


def add_voice_arguments(parser: argparse.ArgumentParser) -> None:
    """``--text TEXT`` (repeatable) and ``--wav FILE ...``: what the person says, in that order."""
    parser.add_argument("--text", action="append", metavar="TEXT",
                        help="a typed utterance (repeat for several; said before any --wav)")
    parser.add_argument("--wav", type=Path, nargs="+", metavar="FILE",
                        help="recorded utterances (WAV, any rate), decoded by pocketsphinx with the grammar")


def voice_input_from_args(args: argparse.Namespace, house):
    """The ScriptedVoiceInput for ``--text`` then ``--wav``, or None when neither was given."""
    from servicebot.hri.commands import CommandLanguage
    from servicebot.hri.voice_input import ScriptedVoiceInput

    said = getattr(args, "text", None) or []
    wavs = getattr(args, "wav", None) or []
    if not said and not wavs:
        return None
    return ScriptedVoiceInput.from_lists(said, wavs, language=CommandLanguage.from_house(house))


def voice_services_from_args(args: argparse.Namespace, house) -> dict:
    """``{"voice_input": ...}`` for RunOptions.services, or {} (then the microphone, when there is one)."""
    voice = voice_input_from_args(args, house)
    return {} if voice is None else {"voice_input": voice}


def handle_command(args: argparse.Namespace) -> int:
    from servicebot.behaviors.runner import MissionRunner, RunOptions
    from servicebot.behaviors.task_file import load_task
    from servicebot.hri.commands import CommandLanguage
    from servicebot.hri.voice_input import ScriptedVoiceInput

    if args.command_text is None and not args.wav:
        raise UserError('give the command as text (servicebot command "robot take the drink to the kitchen") '
                        "or as recordings (--wav FILE)")
    if args.command_text is not None and not args.command_text.strip():
        raise UserError('the command is empty; e.g. servicebot command "robot take the drink to the kitchen"')
    scenario = load_world_input(args)
    said: list = [args.command_text] if args.command_text is not None else []
    said += list(args.wav or [])  # the command or spoken answers, in order
    replies = args.reply if args.reply is not None else (["yes"] if len(said) == 1 else [])
    said += [("confirmation", r) for r in replies if r.strip()]  # answers only, never taken as a command
    voice = ScriptedVoiceInput(said, CommandLanguage.from_house(scenario.house))
    task = load_task(args.task, scenario.house)
    options = RunOptions(gui=args.gui, record=args.record, time_limit=args.time_limit, status_line=not args.json,
                         services={"voice_input": voice})
    try:
        report = MissionRunner(task, scenario, options, scenario.mission.get("expect", task.expect)).run()
    finally:
        voice.close()
    from servicebot.commands.mission import print_report

    print_report(report, args.json)
    return 0 if report.success else 1


def register(subparsers) -> None:
    command = subparsers.add_parser("command", help="give the robot a command (typed or WAV) and run serve_command",
                                    description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    command.add_argument("command_text", nargs="?", metavar="TEXT",
                         help='the command, e.g. "robot take the drink to the kitchen"')
    command.add_argument("--wav", type=Path, nargs="+", metavar="FILE",
                         help="the command (and any spoken answers) as WAV recordings")
    command.add_argument("--reply", action="append", metavar="TEXT",
                         help='typed answer to the robot\'s question (repeatable; default "yes" when only the '
                              'command is given; --reply "" for none)')
    command.add_argument("--task", type=Path, default=SERVE_COMMAND, help="the task to run (default: serve_command)")
    command.add_argument("--record", type=Path, help="rerun recording to write (default runs/<stamp>/mission.rrd)")
    command.add_argument("--time-limit", type=float, default=300.0, help="sim seconds before giving up (default 300)")
    command.add_argument("--json", action="store_true", help="print the report as JSON")
    add_world_arguments(command)
    command.set_defaults(handler=handle_command)
