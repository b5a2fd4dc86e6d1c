"""A machine as KISS2 text: the format of the MCNC/LGSynth91 benchmarks.

Importing the text again (:mod:`fsmcheck.importers.kiss2`) gives a machine with the same
states, initial state and update relation; the signal names travel in ``.ilb``/``.ob``.

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> from fsmcheck.model.machine import Machine
>>> m = Machine.build("T", inputs=["go"], outputs=["on"], initial=["idle"],
...     transitions=[("idle", "busy", Signal("go"), ["on"]), ("idle", "idle", None, []),
...                  ("busy", "idle", None, [])], else_of=frozenset({1}))
>>> print(to_kiss2(m), end="")
# T, written by fsmcheck export --format kiss2
.i 1
.o 1
.ilb go
.ob on
.p 3
.s 2
.r idle
1 idle busy 1
0 idle idle 0
- busy idle 0
.e
"""

from __future__ import annotations

import re

from ..errors import Diagnostic, FsmUsageError
from ..model import expr as E
from ..model.machine import Machine
from .cubes import cube_text, to_cubes


def _refuse(machine: Machine, why: str) -> FsmUsageError:
    return FsmUsageError(Diagnostic(f"cannot write {machine.name} as KISS2: {why}"))


def to_kiss2(machine: Machine) -> str:
    """``machine`` as KISS2 text (one row per cube of each transition's guard).

    Raises
    ------
    FsmUsageError
        For variables, several initial states, or names KISS2 cannot hold.
    """
    if machine.variables:
        raise _refuse(machine, "it has variables; KISS2 has pure signals only")
    if len(machine.initial) > 1:
        raise _refuse(machine, f"it has {len(machine.initial)} initial states; "
                               "KISS2 has one reset state")
    for s in (*machine.states, *machine.inputs, *machine.outputs):
        if not re.fullmatch(r"[^\s*#.][^\s#]*", s):
            raise _refuse(machine, f"the name {s!r} is not a KISS2 name")
    order = list(machine.inputs)
    some_input = E.disj(*(E.Signal(s) for s in order))
    rows: list[str] = []
    for t in machine.transitions:
        # A stuttering machine answers `absent` by stuttering alone (docs/language.md).
        guard = E.conj(t.guard, some_input) if machine.stutter else t.guard
        outs = "".join("1" if o in t.outputs else "0" for o in machine.outputs)
        for cube in to_cubes(guard, order):
            rows.append(" ".join(f for f in (cube_text(cube, order), t.source, t.target, outs)
                                 if f))
    if machine.stutter:
        absent = "0" * len(order)
        for s in machine.states:
            rows.append(" ".join(f for f in (absent, s, s, "0" * len(machine.outputs)) if f))
    head = [f"# {machine.name}, written by fsmcheck export --format kiss2",
            f".i {len(order)}", f".o {len(machine.outputs)}"]
    if order:
        head.append(".ilb " + " ".join(order))
    if machine.outputs:
        head.append(".ob " + " ".join(machine.outputs))
    head += [f".p {len(rows)}", f".s {len(machine.states)}", f".r {machine.initial[0]}"]
    return "\n".join([*head, *rows, ".e"]) + "\n"
