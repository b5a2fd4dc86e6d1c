"""A machine as a NuSMV model: ``IVAR`` inputs, ``VAR`` state, a ``TRANS`` relation.

Each NuSMV step is one reaction. The inputs are input variables (``IVAR``), chosen
freely at every step; ``state`` and the variables are state variables; each output
signal is a state variable that holds the output of the reaction just taken (``FALSE``
before the first one). ``TRANS`` is the disjunction of the transitions, so a
non-deterministic machine stays non-deterministic, and a state/input pair with no
enabled transition has no successor (NuSMV reports the deadlock). A transition whose
``do`` part leaves a variable's range has no successor either (the declared range is
the variable's type).

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> from fsmcheck.model.machine import Machine
>>> m = Machine.build("T", inputs=["go"], outputs=["on"], initial=["idle"],
...     transitions=[("idle", "busy", Signal("go"), ["on"]), ("busy", "idle", None, [])])
>>> print(to_smv(m), end="")
-- T, written by fsmcheck export --format smv
MODULE main
IVAR
    go : boolean;
VAR
    state : {idle, busy};
    on : boolean;
INIT
    state in {idle} & !on
TRANS
    (state = idle & (go) & next(state) = busy & next(on) = TRUE)
    | (state = busy & (TRUE) & next(state) = idle & next(on) = FALSE)
"""

from __future__ import annotations

from ..model import expr as E
from ..model.machine import Machine
from ..model.signals import groups
from .exprtext import NUSMV, write_expr
from .names import NameMap

# The reserved words of NuSMV (model names that are one get a "_" suffix).
_RESERVED_WORDS = """
MODULE DEFINE MDEFINE CONSTANTS VAR IVAR FROZENVAR INIT TRANS INVAR SPEC CTLSPEC LTLSPEC
PSLSPEC COMPUTE NAME INVARSPEC FAIRNESS JUSTICE COMPASSION ISA ASSIGN CONSTRAINT SIMPWFF
CTLWFF LTLWFF PSLWFF COMPWFF IN MIN MAX MIRROR PRED PREDICATES process array of boolean
integer real word word1 bool signed unsigned extend resize sizeof uwconst swconst EX AX
EF AF EG AG E F O G H X Y Z A U S V T BU EBF ABF EBG ABG case esac mod next init union
in xor xnor self TRUE FALSE count toint main state
"""
_KEYWORDS = frozenset(_RESERVED_WORDS.split())


def _expr(e: E.Expr, names: NameMap) -> str:
    return write_expr(e, names, NUSMV)


def to_smv(machine: Machine) -> str:
    """``machine`` as a NuSMV ``MODULE main`` (see the module docstring for its shape)."""
    names = NameMap(_KEYWORDS)
    # State names are symbolic constants, which must not clash with variable names:
    # one NameMap gives every name of the model a distinct NuSMV name.
    ins = [names.get(s, "signal") for s in machine.inputs]
    outs = [names.get(s, "signal") for s in machine.outputs]
    vs = [names.get(v.name, "var") for v in machine.variables]
    st = {s: names.get(s, "state") for s in machine.states}
    state = "state"  # reserved above, so no model name is renamed to it
    out = [f"-- {machine.name}, written by fsmcheck export --format smv", "MODULE main"]
    if ins:
        out += ["IVAR", *(f"    {s} : boolean;" for s in ins)]
    out += ["VAR", f"    {state} : {{{', '.join(st.values())}}};"]
    out += [f"    {s} : boolean;" for s in outs]
    for v, n in zip(machine.variables, vs, strict=True):
        out.append(f"    {n} : {'boolean' if v.is_bool else f'{v.low}..{v.high}'};")
    init = [f"{state} in {{{', '.join(st[s] for s in machine.initial)}}}"]
    init += [f"!{s}" for s in outs]
    for v, n in zip(machine.variables, vs, strict=True):
        value = ("TRUE" if v.initial else "FALSE") if v.is_bool else str(v.initial)
        init.append(f"{n} = {value}")
    out += ["INIT", "    " + " & ".join(init)]
    alts: list[str] = []
    some = " | ".join(ins)
    if machine.stutter:
        quiet = " & ".join(f"!{s}" for s in ins) or "TRUE"
        keep = [f"next({state}) = {state}", *(f"next({o}) = FALSE" for o in outs),
                *(f"next({n}) = {n}" for n in vs)]
        alts.append(f"({quiet} & " + " & ".join(keep) + ")")
    for t in machine.transitions:
        parts = [f"{state} = {st[t.source]}", f"({_expr(t.guard, names)})"]
        if machine.stutter and ins:
            parts.append(f"({some})")
        parts.append(f"next({state}) = {st[t.target]}")
        parts += [f"next({names.get(o, 'signal')}) = {'TRUE' if o in t.outputs else 'FALSE'}"
                  for o in machine.outputs]
        assigned = {a.name: a.expr for a in t.assignments}
        for v, n in zip(machine.variables, vs, strict=True):
            rhs = _expr(assigned[v.name], names) if v.name in assigned else n
            parts.append(f"next({n}) = {rhs}")
        alts.append("(" + " & ".join(parts) + ")")
    out += ["TRANS", "    " + ("\n    | ".join(alts) if alts else "FALSE")]
    for group in groups(machine.inputs).values():  # one value per enumerated signal
        if len(group) > 1:
            out += ["TRANS", "    count(" + ", ".join(names.get(n, "signal") for n in group)
                    + ") <= 1"]
    return "\n".join(out) + "\n"
