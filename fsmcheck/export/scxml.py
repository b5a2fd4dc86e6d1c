"""A machine as W3C SCXML (``http://www.w3.org/2005/07/scxml``), ECMAScript data model.

One reaction is one ``react`` event whose data holds a boolean per input signal
(``_event.data.timeR``); a transition's guard is its ``cond``, its outputs are sent as
events to the invoking session (``<send event="sigG" target="#_parent"/>``), and its
``do`` part is ``<assign>`` elements (through temporaries, because the assignments are
simultaneous). SCXML takes the first enabled transition in document order, so a
non-deterministic machine is resolved by the order of its transitions; the file says so
in a comment. SCXML has one initial configuration, so a machine with several initial
states cannot be written.

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> from fsmcheck.model.machine import Machine
>>> m = Machine.build("T", inputs=["go"], outputs=["on"], initial=["idle"],
...     transitions=[("idle", "busy", Signal("go"), ["on"]), ("busy", "idle", None, [])])
>>> print(to_scxml(m), end="")  # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
<?xml version="1.0" encoding="utf-8"?>
<!-- T, written by 'fsmcheck export' (format scxml). ... -->
<scxml xmlns="http://www.w3.org/2005/07/scxml" version="1.0" datamodel="ecmascript"
       name="T" initial="idle">
  <state id="idle">
    <transition event="react" cond="_event.data.go" target="busy">
      <send event="on" target="#_parent" />
    </transition>
  </state>
  <state id="busy">
    <transition event="react" cond="true" target="idle" />
  </state>
</scxml>
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

from ..errors import Diagnostic, FsmUsageError
from ..model import expr as E
from ..model.machine import Machine
from ..model.signals import signal_of, split

NAMESPACE = "http://www.w3.org/2005/07/scxml"


def _js(e: E.Expr) -> str:
    if isinstance(e, E.Const):
        return "true" if e.value else "false"
    if isinstance(e, E.Signal):
        parts = split(e.name)  # an enumerated signal's data is its value (a string)
        if parts is not None:
            return f"(_event.data.{parts[0]} === {json.dumps(parts[1])})"
        return f"_event.data.{e.name}"
    if isinstance(e, E.Var):
        return e.name
    if isinstance(e, E.IntLit):
        return str(e.value) if e.value >= 0 else f"({e.value})"
    if isinstance(e, E.Neg):
        return f"(-{_js(e.arg)})"
    if isinstance(e, E.Not):
        inner = _js(e.arg)
        return f"!{inner}" if isinstance(e.arg, (E.Signal, E.Const, E.Var)) else f"!({inner})"
    if isinstance(e, E.Compare):
        op = {"==": "===", "!=": "!=="}.get(e.op, e.op)
        return f"({_js(e.left)} {op} {_js(e.right)})"
    if isinstance(e, E.Arith):
        return f"({_js(e.left)} {e.op} {_js(e.right)})"
    if isinstance(e, (E.And, E.Or)):
        op = " && " if isinstance(e, E.And) else " || "
        return "(" + op.join(_js(a) for a in e.args) + ")"
    raise TypeError(f"no ECMAScript for {e!r}")


def to_scxml(machine: Machine) -> str:
    """``machine`` as an SCXML document (see the module docstring for the mapping)."""
    if len(machine.initial) > 1:
        raise FsmUsageError(Diagnostic(
            f"cannot write {machine.name} as SCXML: it has {len(machine.initial)} initial "
            "states, and an SCXML chart starts in one"))
    root = ET.Element("scxml", {"xmlns": NAMESPACE, "version": "1.0",
                                "datamodel": "ecmascript", "name": machine.name,
                                "initial": machine.initial[0]})
    if machine.variables:
        dm = ET.SubElement(root, "datamodel")
        for v in machine.variables:
            init = str(v.initial).lower() if v.is_bool else str(v.initial)
            ET.SubElement(dm, "data", {"id": v.name, "expr": init})
            ET.SubElement(dm, "data", {"id": f"_next_{v.name}"})
    quiet = " && ".join(f"!_event.data.{s}" for s in
                        dict.fromkeys(map(signal_of, machine.inputs))) or "true"
    for s in machine.states:
        node = ET.SubElement(root, "state", {"id": s})
        if machine.stutter:  # absent: stay, emit nothing (a targetless transition)
            ET.SubElement(node, "transition", {"event": "react", "cond": quiet})
        for t in machine.transitions_from(s):
            tr = ET.SubElement(node, "transition", {"event": "react", "cond": _js(t.guard),
                                                    "target": t.target})
            for o in sorted(t.outputs, key=machine.outputs.index):
                parts = split(o)
                send = ET.SubElement(tr, "send", {"event": signal_of(o), "target": "#_parent"})
                if parts is not None:  # an enumerated output: its value as the event's data
                    ET.SubElement(send, "param", {"name": "value",
                                                  "expr": json.dumps(parts[1])})
            for a in t.assignments:
                ET.SubElement(tr, "assign", {"location": f"_next_{a.name}", "expr": _js(a.expr)})
            for a in t.assignments:
                ET.SubElement(tr, "assign", {"location": a.name, "expr": f"_next_{a.name}"})
    ET.indent(root, "  ")
    body = ET.tostring(root, encoding="unicode")
    note = (f"<!-- {machine.name}, written by 'fsmcheck export' (format scxml). One "
            "reaction is one 'react' event with a boolean per input signal in its data "
            "(an enumerated signal: its value, a string); outputs are sent to #_parent "
            "(an enumerated one with its value as the param 'value'). SCXML takes the "
            "first enabled transition in document order. -->")
    return '<?xml version="1.0" encoding="utf-8"?>\n' + note + "\n" + body + "\n"
