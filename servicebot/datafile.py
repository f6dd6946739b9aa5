"""Reading YAML data files (house, scenarios, tasks) with messages that name the file, line and key.

Data files are data: they are read with YAML's safe loader (no tags that run code). Every mapping and
list keeps the line it started on, so a validator can say ``house.yaml:41: furniture[2].size: ...``.

A validator walks the data with :class:`Section`::

    top = Section.load(path)
    size = top.vector("size", 2)            # required, two numbers
    walls = [w for w in top.sections("walls")]
    top.done()                              # unknown keys are errors
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import yaml

from servicebot.errors import UserError


class _LineDict(dict):
    line: int = 0
    key_lines: dict


class _LineList(list):
    line: int = 0


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that records the line of every mapping, list and mapping key."""

    def construct_mapping(self, node, deep=False):  # type: ignore[override]
        mapping = _LineDict(super().construct_mapping(node, deep=True))
        mapping.line = node.start_mark.line + 1
        mapping.key_lines = {k.value: k.start_mark.line + 1 for k, _ in node.value if hasattr(k, "value")}
        return mapping

    def construct_sequence(self, node, deep=False):  # type: ignore[override]
        seq = _LineList(super().construct_sequence(node, deep=True))
        seq.line = node.start_mark.line + 1
        return seq


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _LineLoader.construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _LineLoader.construct_sequence)


def load_yaml(path: str | Path) -> Any:
    """Parse a YAML file safely, keeping line numbers; a missing or malformed file is a UserError."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise UserError(f"{path}: file not found; check the path") from None
    except (IsADirectoryError, UnicodeDecodeError, PermissionError) as error:
        raise UserError(f"{path}: cannot read it as a text file ({error.__class__.__name__})") from None
    try:
        return yaml.load(text, Loader=_LineLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark else str(path)
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise UserError(f"{where}: not valid YAML ({problem}); fix the syntax at that line") from None


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class Section:
    """One mapping of a data file, read key by key with precise error messages."""

    def __init__(self, data: Any, file: str | Path, path: str = "", line: int | None = None):
        self.file = str(file)
        self.path = path
        self.line = getattr(data, "line", line)
        if not isinstance(data, dict):
            raise self.error(f"expected a mapping of keys, got {_describe(data)}")
        self.data = data
        self._used: set[str] = set()
        self._asked: list[str] = []

    @classmethod
    def load(cls, path: str | Path) -> "Section":
        data = load_yaml(path)
        if data is None:
            raise UserError(f"{path}: the file is empty; see the documented format in its folder's README")
        return cls(data, path)

    # --- messages -------------------------------------------------------------------------------
    def where(self, key: str | None = None) -> str:
        line = self.line
        if key is not None:
            line = getattr(self.data, "key_lines", {}).get(key, line)
        name = self.path if key is None else (f"{self.path}.{key}" if self.path else key)
        place = f"{self.file}:{line}" if line else self.file
        return f"{place}: {name}" if name else place

    def error(self, message: str, key: str | None = None) -> UserError:
        return UserError(f"{self.where(key)}: {message}")

    # --- access ---------------------------------------------------------------------------------
    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self._asked:
            self._asked.append(key)
        if key not in self.data:
            if default is ...:
                raise self.error(f"missing required key '{key}'")
            return default
        self._used.add(key)
        return self.data[key]

    def number(self, key: str, default: Any = ..., minimum: float | None = None, maximum: float | None = None) -> float:
        value = self.raw(key, default)
        if value is default and default is not ...:
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(f"expected a number, got {_describe(value)}", key)
        if minimum is not None and value < minimum:
            raise self.error(f"expected a number >= {minimum}, got {value}", key)
        if maximum is not None and value > maximum:
            raise self.error(f"expected a number <= {maximum}, got {value}", key)
        return float(value)

    def integer(self, key: str, default: Any = ...) -> int:
        value = self.raw(key, default)
        if value is default and default is not ...:
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"expected a whole number, got {_describe(value)}", key)
        return value

    def string(self, key: str, default: Any = ..., choices: list[str] | None = None) -> str:
        value = self.raw(key, default)
        if value is default and default is not ...:
            return value
        if not isinstance(value, str) or not value.strip():
            raise self.error(f"expected a text value, got {_describe(value)}", key)
        if choices is not None and value not in choices:
            raise self.error(f"expected one of {', '.join(choices)}, got '{value}'", key)
        return value

    def boolean(self, key: str, default: Any = ...) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(f"expected true or false, got {_describe(value)}", key)
        return value

    def vector(self, key: str, n: int, default: Any = ..., hint: str = "") -> tuple[float, ...]:
        value = self.raw(key, default)
        if value is default and default is not ...:
            return value
        ok = isinstance(value, list) and len(value) == n and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        if not ok:
            what = f"{n} numbers" + (f" {hint}" if hint else "")
            raise self.error(f"expected {what}, got {_describe(value)}", key)
        return tuple(float(v) for v in value)

    def section(self, key: str, default: Any = ...) -> "Section | None":
        value = self.raw(key, default)
        if value is default and default is not ...:
            return value
        return Section(value, self.file, f"{self.path}.{key}" if self.path else key,
                       getattr(self.data, "key_lines", {}).get(key, self.line))

    def sections(self, key: str, default: Any = ...) -> Iterator["Section"]:
        """Each mapping of a list under ``key``."""
        value = self.raw(key, default)
        if value is default and default is not ...:
            return iter(())
        if not isinstance(value, list):
            raise self.error(f"expected a list, got {_describe(value)}", key)
        base = f"{self.path}.{key}" if self.path else key
        return (Section(item, self.file, f"{base}[{i}]", getattr(value, "line", self.line))
                for i, item in enumerate(value))

    def named_sections(self, key: str, default: Any = ...) -> Iterator[tuple[str, "Section"]]:
        """Each (name, mapping) of a mapping of mappings under ``key``."""
        sub = self.section(key, default)
        if sub is None or sub is default:
            return iter(())
        out = []
        for name in sub.data:
            sub._used.add(name)
            out.append((str(name), Section(sub.data[name], self.file, f"{sub.path}.{name}",
                                            sub.data.key_lines.get(name, sub.line))))
        return iter(out)

    def done(self) -> None:
        """Fail on keys nobody read: a typo must not be silently ignored."""
        unknown = [k for k in self.data if k not in self._used]
        if unknown:
            known = ", ".join(self._asked) or "none"
            raise self.error(f"unknown key '{unknown[0]}'; the keys here are: {known}", unknown[0])
