"""The task-file language: validation messages, parameters, includes, and compiled control flow."""
from __future__ import annotations

import textwrap

import py_trees
import pytest
from py_trees.common import Status

from servicebot.behaviors.base import MissionBehaviour, Param
from servicebot.behaviors.context import MissionContext
from servicebot.behaviors.registry import register
from servicebot.behaviors.task_file import load_task, parse_param_overrides
from servicebot.errors import UserError


@register
class Scripted(MissionBehaviour):
    """A test double: returns the statuses it is given, one per tick (control-flow checks only)."""

    NAME = "scripted"
    PARAMS = {"statuses": Param(str, default="S"), "where": Param(str, default="", kind="location")}

    def initialise(self) -> None:
        self._left = list(self.params["statuses"])
        self.event("start", name=self.name)

    def update(self) -> Status:
        code = self._left.pop(0) if len(self._left) > 1 else self._left[0]
        return {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING}[code]


def write(tmp_path, text, name="task.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def tick_until_done(root, clock, limit=100):
    tree = py_trees.trees.BehaviourTree(root)
    for _ in range(limit):
        tree.tick()
        if root.status in (Status.SUCCESS, Status.FAILURE):
            return root.status
        clock.t += 0.1
    return root.status


def test_sequence_fallback_retry_and_parameters(tmp_path, house):
    path = write(tmp_path, """
        task: demo
        params: {first: RRS, where: kitchen}
        root:
          sequence:
            - scripted: {statuses: "{first}", where: "{where}"}
            - fallback:
                - scripted: {statuses: F}
                - retry: {times: 3, child: {scripted: {statuses: F}}}
                - scripted: {statuses: S, name: rescue}
        """)
    task = load_task(path, house)
    assert task.name == "demo" and task.params["where"] == "kitchen"
    clock = Clock()
    context = MissionContext(house, clock)
    root = task.build(context)
    assert tick_until_done(root, clock) == Status.SUCCESS
    starts = [e.data["name"] for e in context.events if e.kind == "start"]
    assert starts[-1] == "rescue" and len(starts) == 1 + 1 + 3 + 1  # the retry ran its child 3 times


def test_timeout_uses_sim_time(tmp_path, house):
    path = write(tmp_path, """
        task: slow
        root: {timeout: {seconds: 1.0, child: {scripted: {statuses: R}}}}
        """)
    clock = Clock()
    root = load_task(path, house).build(MissionContext(house, clock))
    assert tick_until_done(root, clock) == Status.FAILURE
    assert 1.0 < clock.t < 1.5


def test_parallel_policies(tmp_path, house):
    for policy, expected in (("all", Status.FAILURE), ("one", Status.SUCCESS)):
        path = write(tmp_path, f"""
            task: both
            root: {{parallel: {{policy: {policy}, children: [{{scripted: {{statuses: RS}}}}, {{scripted: {{statuses: RRF}}}}]}}}}
            """)
        clock = Clock()
        assert tick_until_done(load_task(path, house).build(MissionContext(house, clock)), clock) == expected


def test_include_passes_parameters_and_overrides_apply(tmp_path, house):
    write(tmp_path, """
        task: inner
        params: {where: home}
        root: {scripted: {where: "{where}"}}
        """, "inner.yaml")
    path = write(tmp_path, """
        task: outer
        params: {target: desk}
        root:
          sequence:
            - include: {task: inner.yaml, params: {where: "{target}"}}
        """)
    task = load_task(path, house, parse_param_overrides(["target=kitchen"]))
    assert task.root.children[0].params["where"] == "kitchen"


@pytest.mark.parametrize("body, fragments", [
    ("root: {navigat_to: {location: kitchen}}", ["unknown behaviour 'navigat_to'", "known behaviours"]),
    ("root: {scripted: {statusez: S}}", ["unknown parameter 'statusez'", "did you mean 'statuses'"]),
    ("root: {scripted: {where: garage}}", ["unknown location 'garage'", "kitchen"]),
    ("root: {scripted: {statuses: 3}}", ["expected str, got 3"]),
    ("root: {retry: {times: 0, child: {scripted: {}}}}", ["expected a positive number"]),
    ("root: {scripted: {where: '{nowhere}'}}", ["'{nowhere}' is not a parameter"]),
    ("root: {sequence: []}", ["expected a non-empty list"]),
    ("rooot: {scripted: {}}", ["unknown key 'rooot'"]),
    ("root: {include: {task: missing.yaml}}", ["missing.yaml not found"]),
    ("root: [oops", ["not valid YAML"]),
])
def test_bad_task_files_get_one_message_with_file_and_line(tmp_path, house, body, fragments):
    path = write(tmp_path, "task: bad\n" + body + "\n")
    with pytest.raises(UserError) as info:
        load_task(path, house)
    message = str(info.value)
    assert f"{path}:" in message and "\n" not in message
    for fragment in fragments:
        assert fragment in message, message


def test_include_loops_are_refused(tmp_path, house):
    write(tmp_path, "task: a\nroot: {include: {task: b.yaml}}\n", "a.yaml")
    write(tmp_path, "task: b\nroot: {include: {task: a.yaml}}\n", "b.yaml")
    with pytest.raises(UserError, match="loop"):
        load_task(tmp_path / "a.yaml", house)


def test_param_overrides_must_exist(tmp_path, house):
    path = write(tmp_path, "task: t\nparams: {a: 1}\nroot: {scripted: {}}\n")
    with pytest.raises(UserError, match="has no parameter 'b'"):
        load_task(path, house, {"b": 2})
    with pytest.raises(UserError, match="key=value"):
        parse_param_overrides(["novalue"])


@register
class Before(MissionBehaviour):
    """A test condition: holds while the sim clock is before ``seconds``."""

    NAME = "before"
    PARAMS = {"seconds": Param(float)}

    def update(self) -> Status:
        return Status.SUCCESS if self.context.now < self.params["seconds"] else self.fail("too late")


def test_guard_checks_its_condition_every_tick_and_stops_the_child(tmp_path, house):
    # The condition holds until t = 0.35 s (ticks at 0, 0.1, 0.2, 0.3), then fails: the child, running for
    # ever, must be stopped at the fifth tick and the guard fail; while the condition holds, the child's
    # own result comes through.
    for child, expected, ticks in (("R", Status.FAILURE, 5), ("RRS", Status.SUCCESS, 3)):
        path = write(tmp_path, f"""
            task: guarded
            root:
              guard:
                condition: {{before: {{seconds: 0.35}}}}
                child: {{scripted: {{statuses: {child}, name: work}}}}
            """)
        clock = Clock()
        root = load_task(path, house).build(MissionContext(house, clock))
        tree = py_trees.trees.BehaviourTree(root)
        n = 0
        while root.status not in (Status.SUCCESS, Status.FAILURE) and n < 20:
            tree.tick()
            n += 1
            clock.t += 0.1
        assert root.status == expected and n == ticks
        work = root.children[1]
        assert work.status == (Status.INVALID if expected == Status.FAILURE else Status.SUCCESS)


def test_guard_needs_a_condition_and_a_child(tmp_path, house):
    path = write(tmp_path, """
        task: guarded
        root:
          guard: {child: {scripted: {}}}
        """)
    with pytest.raises(UserError, match=r"task.yaml:4: root.guard: expected \{condition: node, child: node\}"):
        load_task(path, house)
