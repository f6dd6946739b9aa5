"""The one error type a user sees: what is wrong, where, and how to fix it."""
from __future__ import annotations


class UserError(Exception):
    """Bad input from a user: a file, a field, a name or a command.

    The CLI prints ``str(error)`` on one line and exits with code 2; no traceback. Build the message as
    ``<where>: <what is wrong>; <the fix>``, for example
    ``assets/house.yaml:41: furniture[2].size: expected 3 numbers [sx, sy, sz] in metres, got 'big'``.
    """

    exit_code = 2


def unknown_name(kind: str, name: str, known: list[str]) -> UserError:
    """The standard message for an unknown object, location, place, behaviour... name."""
    return UserError(f"unknown {kind} '{name}'; known {kind}s: {', '.join(sorted(known))}")
