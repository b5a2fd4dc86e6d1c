"""A machine as Graphviz DOT text, written here without the graphviz package.

The shared state-diagram renderer (``fsmcheck render``) is the richer view; this writer
is the plain, dependency-free one, and its output parses back to the same graph.

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> from fsmcheck.model.machine import Machine
>>> m = Machine.build("T", inputs=["go"], outputs=["on"], initial=["idle"],
...     transitions=[("idle", "busy", Signal("go"), ["on"]), ("busy", "idle", None, [])])
>>> print(to_dot(m), end="")
digraph "T" {
    rankdir=LR;
    node [shape=circle];
    "__start0" [shape=point, label=""];
    "__start0" -> "idle";
    "idle";
    "busy";
    "idle" -> "busy" [label="go / on"];
    "busy" -> "idle" [label="true"];
}
"""

from __future__ import annotations

from ..model.machine import Machine


def quote(text: str) -> str:
    """A DOT double-quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(machine: Machine) -> str:
    """``machine`` as a DOT digraph, labels ``guard / outputs`` in the seed's notation."""
    out = [f"digraph {quote(machine.name)} {{", "    rankdir=LR;", "    node [shape=circle];"]
    for i, s in enumerate(machine.initial):
        out.append(f'    {quote(f"__start{i}")} [shape=point, label=""];')
        out.append(f'    {quote(f"__start{i}")} -> {quote(s)};')
    out += [f"    {quote(s)};" for s in machine.states]
    out += [f"    {quote(t.source)} -> {quote(t.target)} [label={quote(t.label)}];"
            for t in machine.transitions]
    return "\n".join(out) + "\n}\n"
