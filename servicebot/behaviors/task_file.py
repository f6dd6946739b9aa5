"""Task files: a small YAML language for missions, validated, then compiled to a py_trees tree.

A task file is data (read with YAML's safe loader; nothing in it runs as code)::

    task: take_object                     # the task's name
    description: Take an object to a location (the course's final project).
    params:                               # defaults; `--param key=value` overrides them
      object: pringles
      location: table
    root:                                 # one node
      sequence:
        - say: {text: "I will take the {object} to the {location}"}
        - navigate_to: {location: "{location}"}
        - retry: {times: 2, child: {grasp: {object: "{object}"}}}

Nodes are one-key mappings:

- ``sequence: [nodes]`` / ``fallback: [nodes]`` run children in order until one fails / succeeds
  (also ``{name: ..., children: [...]}``);
- ``parallel: {policy: all | one, children: [...]}`` ticks all children together;
- ``retry: {times: N, child: node}`` tries a failing child up to N times in all;
- ``timeout: {seconds: S, child: node}`` fails a child still running after S seconds of sim time;
- ``guard: {condition: node, child: node}`` runs the child while the condition holds, checking the
  condition before every tick of the child and stopping it when the condition fails (``holding: {}``
  around the transport: a dropped object stops the drive);
- ``include: {task: other.yaml, params: {...}}`` inlines another task file (its path relative to this one);
- any behaviour by name, with its parameters (``say: {text: hi}``, ``go_home: {}``).

``"{name}"`` in a string is replaced by the task's parameter ``name`` (a whole-string reference keeps the
parameter's type). Everything is checked before the tree is built: unknown behaviours and parameters,
wrong types, unknown objects, places and locations give one message with the file, line and the fix.
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.context import MissionContext
from servicebot.behaviors.decorators import SimTimeout
from servicebot.behaviors.registry import behaviours
from servicebot.datafile import load_yaml
from servicebot.errors import UserError

COMPOSITES = ("sequence", "fallback", "parallel", "retry", "timeout", "guard", "include")
_REFERENCE = re.compile(r"\{([a-z_][a-z0-9_]*)\}")


@dataclass
class Node:
    """One validated node of a task tree, ready to compile."""

    kind: str  # a composite name or a behaviour name
    params: dict[str, Any] = field(default_factory=dict)
    children: list["Node"] = field(default_factory=list)
    name: str | None = None
    where: str = ""


@dataclass
class Task:
    name: str
    file: Path
    params: dict[str, Any]
    root: Node
    description: str = ""
    expect: list[dict] = field(default_factory=list)  # ground-truth conditions for the scorer

    def build(self, context: MissionContext) -> py_trees.behaviour.Behaviour:
        """Instantiate the py_trees tree for one mission."""
        return _build(self.root, context, top_name=self.name)


def parse_param_overrides(pairs: list[str]) -> dict[str, Any]:
    """``["object=drink", "attempts=3"]`` -> {"object": "drink", "attempts": 3} (YAML scalars)."""
    import yaml

    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise UserError(f"--param '{pair}': expected key=value, e.g. --param object=drink")
        out[key.strip()] = yaml.safe_load(value) if value.strip() else ""
    return out


def load_task(path: str | Path, house, overrides: dict[str, Any] | None = None) -> Task:
    """Read, validate and resolve a task file (and the files it includes)."""
    return _TaskReader(house).read(Path(path), overrides or {}, stack=())


class _TaskReader:
    def __init__(self, house):
        self.house = house
        self.library = behaviours()

    def read(self, path: Path, overrides: dict[str, Any], stack: tuple[Path, ...]) -> Task:
        if path.resolve() in stack:
            chain = " -> ".join(p.name for p in (*stack, path.resolve()))
            raise UserError(f"{path}: task files include each other in a loop ({chain}); remove one include")
        data = load_yaml(path)
        if not isinstance(data, dict):
            raise UserError(f"{path}: a task file is a mapping with 'task', 'params' and 'root'; see tasks/README.md")
        line = lambda key: f"{path}:{data.key_lines.get(key, data.line)}"  # noqa: E731
        unknown = [k for k in data if k not in ("task", "description", "params", "root", "expect")]
        if unknown:
            raise UserError(f"{line(unknown[0])}: unknown key '{unknown[0]}'; a task file has task, description, "
                            "params, root and expect")
        if "root" not in data:
            raise UserError(f"{path}: missing 'root', the tree to run; see tasks/README.md")
        params = data.get("params") or {}
        if not isinstance(params, dict):
            raise UserError(f"{line('params')}: params: expected a mapping of name: default value")
        extra = [k for k in overrides if k not in params]
        if extra:
            raise UserError(f"{path}: task '{data.get('task', path.stem)}' has no parameter '{extra[0]}'; its "
                            f"parameters: {', '.join(params) or 'none'}")
        values = {**params, **overrides}
        root = self.node(data["root"], path, values, (*stack, path.resolve()), "root", data.line)
        expect = self.expectations(data.get("expect") or [], path, values, line("expect"))
        return Task(str(data.get("task", path.stem)), path, values, root, str(data.get("description", "")), expect)

    def expectations(self, raw: Any, path: Path, values: dict, at: str) -> list[dict]:
        """The scorer's conditions, with parameters substituted (checked by name here, by the scorer later)."""
        known = ("robot_at", "object_on", "object_lifted", "object_held_out", "no_wall_collisions", "any_of")
        if not isinstance(raw, list):
            raise UserError(f"{at}: expect: expected a list of conditions like '- robot_at: {{location: home}}'")
        out = []
        for i, condition in enumerate(raw):
            if not isinstance(condition, dict) or len(condition) != 1 or next(iter(condition)) not in known:
                raise UserError(f"{at}: expect[{i}]: expected one of {', '.join(known)}, got {condition!r}")
            (kind, args), = condition.items()
            if kind == "any_of":
                out.append({kind: self.expectations(args, path, values, f"{at}: expect[{i}].any_of")})
                continue
            out.append({kind: {k: self.substitute(v, values, f"{at}: expect[{i}].{k}") for k, v in (args or {}).items()}})
        return out

    # --- nodes --------------------------------------------------------------------------------------
    def node(self, raw: Any, path: Path, values: dict, stack: tuple, where: str, line: int) -> Node:
        line = getattr(raw, "line", line)
        at = f"{path}:{line}: {where}"
        if isinstance(raw, str):
            raw = {raw: None}  # a bare behaviour name, e.g. "- go_home"
        if not isinstance(raw, dict) or len(raw) != 1:
            raise UserError(f"{at}: a node is a one-key mapping like 'say: {{text: hi}}' or 'sequence: [...]'")
        (kind, body), = raw.items()
        if kind in ("sequence", "fallback"):
            name, children = None, body
            if isinstance(body, dict):
                self._only(body, ("name", "children"), at, kind)
                name, children = body.get("name"), body.get("children")
            if not isinstance(children, list) or not children:
                raise UserError(f"{at}.{kind}: expected a non-empty list of child nodes")
            kids = [self.node(c, path, values, stack, f"{where}.{kind}[{i}]", line) for i, c in enumerate(children)]
            return Node(kind, children=kids, name=name, where=at)
        if kind == "parallel":
            if not isinstance(body, dict):
                raise UserError(f"{at}.parallel: expected {{policy: all | one, children: [...]}}")
            self._only(body, ("name", "policy", "children"), at, kind)
            policy = body.get("policy", "all")
            if policy not in ("all", "one"):
                raise UserError(f"{at}.parallel.policy: expected 'all' or 'one', got {policy!r}")
            children = body.get("children")
            if not isinstance(children, list) or not children:
                raise UserError(f"{at}.parallel.children: expected a non-empty list of child nodes")
            kids = [self.node(c, path, values, stack, f"{where}.parallel[{i}]", line) for i, c in enumerate(children)]
            return Node(kind, {"policy": policy}, kids, body.get("name"), at)
        if kind in ("retry", "timeout"):
            number_key, number_type = ("times", int) if kind == "retry" else ("seconds", (int, float))
            if not isinstance(body, dict) or "child" not in body or number_key not in body:
                raise UserError(f"{at}.{kind}: expected {{{number_key}: N, child: node}}")
            self._only(body, ("name", number_key, "child"), at, kind)
            number = self.substitute(body[number_key], values, f"{at}.{kind}.{number_key}")
            if isinstance(number, bool) or not isinstance(number, number_type) or number <= 0:
                raise UserError(f"{at}.{kind}.{number_key}: expected a positive number, got {number!r}")
            child = self.node(body["child"], path, values, stack, f"{where}.{kind}.child", line)
            return Node(kind, {number_key: number}, [child], body.get("name"), at)
        if kind == "guard":
            if not isinstance(body, dict) or "condition" not in body or "child" not in body:
                raise UserError(f"{at}.guard: expected {{condition: node, child: node}}")
            self._only(body, ("name", "condition", "child"), at, kind)
            condition = self.node(body["condition"], path, values, stack, f"{where}.guard.condition", line)
            child = self.node(body["child"], path, values, stack, f"{where}.guard.child", line)
            return Node(kind, children=[condition, child], name=body.get("name"), where=at)
        if kind == "include":
            if not isinstance(body, dict) or "task" not in body:
                raise UserError(f"{at}.include: expected {{task: other.yaml, params: {{...}}}}")
            self._only(body, ("task", "params"), at, kind)
            target = path.parent / str(body["task"])
            if not target.is_file():
                raise UserError(f"{at}.include.task: task file {target} not found (paths are relative to {path.name})")
            params = {k: self.substitute(v, values, f"{at}.include.params.{k}")
                      for k, v in (body.get("params") or {}).items()}
            return self.read(target, params, stack).root
        return self.behaviour(kind, body, path, values, at)

    def behaviour(self, kind: str, body: Any, path: Path, values: dict, at: str) -> Node:
        if kind not in self.library:
            close = difflib.get_close_matches(kind, list(self.library) + list(COMPOSITES), n=1)
            hint = f"did you mean '{close[0]}'? " if close else ""
            raise UserError(f"{at}: unknown behaviour '{kind}'; {hint}known behaviours: "
                            f"{', '.join(sorted(self.library))}; composites: {', '.join(COMPOSITES)}")
        cls = self.library[kind]
        body = {} if body is None else body
        if not isinstance(body, dict):
            raise UserError(f"{at}.{kind}: expected a mapping of parameters ({self._signature(cls)})")
        name = body.get("name")
        params: dict[str, Any] = {}
        for key, raw in body.items():
            if key == "name":
                continue
            if key not in cls.PARAMS:
                close = difflib.get_close_matches(key, list(cls.PARAMS), n=1)
                hint = f"did you mean '{close[0]}'? " if close else ""
                raise UserError(f"{at}.{kind}: unknown parameter '{key}'; {hint}{kind} takes {self._signature(cls)}")
            params[key] = self.check(self.substitute(raw, values, f"{at}.{kind}.{key}"), cls.PARAMS[key],
                                     f"{at}.{kind}.{key}")
        for key, spec in cls.PARAMS.items():
            if spec.required and key not in params:
                raise UserError(f"{at}.{kind}: missing parameter '{key}'; {kind} takes {self._signature(cls)}")
        return Node(kind, params, name=name, where=at)

    # --- values -------------------------------------------------------------------------------------
    def substitute(self, raw: Any, values: dict, at: str) -> Any:
        if not isinstance(raw, str):
            return raw
        whole = _REFERENCE.fullmatch(raw)
        missing = [n for n in _REFERENCE.findall(raw) if n not in values]
        if missing:
            raise UserError(f"{at}: '{{{missing[0]}}}' is not a parameter of this task; its parameters: "
                            f"{', '.join(values) or 'none'} (declare it under params)")
        if whole:
            return values[whole.group(1)]
        return _REFERENCE.sub(lambda m: str(values[m.group(1)]), raw)

    def check(self, value: Any, spec: Param, at: str) -> Any:
        types = spec.type if isinstance(spec.type, tuple) else (spec.type,)
        if float in types and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, types) or (isinstance(value, bool) and bool not in types):
            expected = " or ".join(t.__name__ for t in types)
            raise UserError(f"{at}: expected {expected}, got {value!r}")
        known = {"location": self.house.locations, "object": self.house.catalog, "place": self.house.places}
        if spec.kind in known and value not in known[spec.kind]:
            names = sorted(known[spec.kind])
            close = difflib.get_close_matches(str(value), names, n=1)
            hint = f"did you mean '{close[0]}'? " if close else ""
            raise UserError(f"{at}: unknown {spec.kind} '{value}'; {hint}the house has: {', '.join(names)}")
        return value

    @staticmethod
    def _only(body: dict, allowed: tuple[str, ...], at: str, kind: str) -> None:
        for key in body:
            if key not in allowed:
                raise UserError(f"{at}.{kind}: unknown key '{key}'; {kind} takes {', '.join(allowed)}")

    @staticmethod
    def _signature(cls: type[MissionBehaviour]) -> str:
        parts = [f"{k}{'' if p.required else '=' + repr(p.default)}" for k, p in cls.PARAMS.items()]
        return f"({', '.join(parts)})" if parts else "no parameters"


def _build(node: Node, context: MissionContext, top_name: str | None = None) -> py_trees.behaviour.Behaviour:
    kids = [_build(c, context) for c in node.children]
    name = node.name or top_name
    if node.kind == "sequence":
        return py_trees.composites.Sequence(name or "Sequence", memory=True, children=kids)
    if node.kind == "fallback":
        return py_trees.composites.Selector(name or "Fallback", memory=True, children=kids)
    if node.kind == "parallel":
        policy = (py_trees.common.ParallelPolicy.SuccessOnAll() if node.params["policy"] == "all"
                  else py_trees.common.ParallelPolicy.SuccessOnOne())
        return py_trees.composites.Parallel(name or "Parallel", policy=policy, children=kids)
    if node.kind == "guard":
        # A sequence without memory re-checks the condition before every tick of the running child and
        # stops the child the moment the condition fails (BehaviorTree.CPP's ReactiveSequence).
        return py_trees.composites.Sequence(name or "Guard", memory=False, children=kids)
    if node.kind == "retry":
        return py_trees.decorators.Retry(name or f"Retry x{node.params['times']}", kids[0], node.params["times"])
    if node.kind == "timeout":
        seconds = node.params["seconds"]
        return SimTimeout(name or f"Timeout {seconds:g}s", kids[0], float(seconds), context.clock)
    cls = behaviours()[node.kind]
    return cls(context, name=node.name, **node.params)
