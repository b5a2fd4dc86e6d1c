"""A machine as a Mermaid ``stateDiagram-v2`` (GitHub renders it in Markdown).

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> from fsmcheck.model.machine import Machine
>>> m = Machine.build("T", inputs=["go"], outputs=["on"], initial=["idle"],
...     transitions=[("idle", "busy", Signal("go"), ["on"]), ("busy", "idle", None, [])])
>>> print(to_mermaid(m), end="")
---
title: T
---
stateDiagram-v2
    [*] --> idle
    idle --> busy : go / on
    busy --> idle : true
"""

from __future__ import annotations

from ..model.machine import Machine
from .names import NameMap

# Words Mermaid's state-diagram grammar reads as its own.
_RESERVED = {"end", "state", "note", "direction", "class", "classDef", "click", "style",
             "as", "left", "right", "of", "over", "fork", "join", "choice"}


def _label(text: str) -> str:
    # ';' ends a statement and '#' starts an entity code in Mermaid labels.
    return text.replace(";", ",").replace("#", "＃")


def to_mermaid(machine: Machine) -> str:
    """``machine`` as Mermaid text; labels use the seed's notation (``guard / outputs``)."""
    ids = NameMap(_RESERVED)
    lines = ["---", f"title: {_label(machine.name)}", "---", "stateDiagram-v2"]
    for s in machine.states:
        sid = ids.get(s)
        if sid != s:
            lines.append(f'    state "{_label(s)}" as {sid}')
    lines += [f"    [*] --> {ids.get(s)}" for s in machine.initial]
    lines += [f"    {ids.get(t.source)} --> {ids.get(t.target)} : {_label(t.label)}"
              for t in machine.transitions]
    if machine.stutter:
        lines.append("    note right of " + ids.get(machine.initial[0])
                     + " : stutter: on absent every state stays and emits absent")
    return "\n".join(lines) + "\n"
