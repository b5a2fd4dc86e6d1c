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

import re

from ..model.machine import Machine
from .names import NameMap

# Words Mermaid's state-diagram grammar reads as its own.
_RESERVED = {"end", "state", "note", "direction", "class", "classDef", "click", "style",
             "as", "left", "right", "of", "over", "fork", "join", "choice"}


# Characters written as Mermaid entity codes (``#59;``) in labels: ';' ends a statement,
# '#' starts an entity code, '<', '>' and '&' would be read as HTML, and a line break or
# another control character would end the line (or act on a terminal); in a state's
# description '"' too. Mermaid shows each code as its character: labels read as written.
_ENTITY = re.compile("[;#<>&\x00-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028-\u202e"
                     "\u2066-\u2069]")


def _label(text: str) -> str:
    """``text`` for a Mermaid label or description.

    >>> _label('x == "a;b" / <script>#1')
    'x == "a#59;b" / #60;script#62;#35;1'
    """
    return _ENTITY.sub(lambda m: f"#{ord(m.group())};", text)


def _description(text: str) -> str:
    """``text`` inside a state's ``"..."`` description."""
    return _label(text).replace('"', "#34;")


def to_mermaid(machine: Machine) -> str:
    """``machine`` as Mermaid text; labels use the seed's notation (``guard / outputs``)."""
    ids = NameMap(_RESERVED)
    lines = ["---", f"title: {_label(machine.name)}", "---", "stateDiagram-v2"]
    for s in machine.states:
        sid = ids.get(s)
        if sid != s:
            lines.append(f'    state "{_description(s)}" as {sid}')
    lines += [f"    [*] --> {ids.get(s)}" for s in machine.initial]
    lines += [f"    {ids.get(t.source)} --> {ids.get(t.target)} : {_label(t.label)}"
              for t in machine.transitions]
    if machine.stutter:
        lines.append("    note right of " + ids.get(machine.initial[0])
                     + " : stutter: on absent every state stays and emits absent")
    return "\n".join(lines) + "\n"
