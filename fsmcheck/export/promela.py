"""A machine as a Promela model for SPIN: one reaction per atomic step.

The model has one ``bool`` per input and output signal, an ``mtype`` for the state, and
one ``int`` per variable. Each step of the process, atomically: the environment picks
every input signal non-deterministically (``if :: x = true :: x = false fi``), then one
enabled transition is chosen non-deterministically (``if :: guard -> ... fi``); it sets
the outputs of the reaction and the next state. When no transition is enabled the process
blocks, which is how the seed's "no reaction" shows up in SPIN (as an invalid end state).
An assignment outside a variable's range fails an ``assert``.

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> from fsmcheck.model.machine import Machine
>>> m = Machine.build("T", inputs=["go"], outputs=["on"], initial=["idle"],
...     transitions=[("idle", "busy", Signal("go"), ["on"]), ("busy", "idle", None, [])])
>>> print(to_promela(m), end="")
/* T, written by fsmcheck export --format promela */
mtype = { S_idle, S_busy };
mtype state = S_idle;
bool go;
bool on;
<BLANKLINE>
active proctype T() {
    do
    :: atomic {
        if :: go = true :: go = false fi;
        if
        :: state == S_idle && (go) -> state = S_busy; on = true
        :: state == S_busy && (true) -> state = S_idle; on = false
        fi
    }
    od
}
"""

from __future__ import annotations

from ..model import expr as E
from ..model.machine import Machine
from ..model.signals import groups, signal_of
from .exprtext import PROMELA, write_expr
from .names import NameMap

# The reserved words of Promela (model names that are one get a "_" suffix).
_RESERVED_WORDS = """
active assert atomic bit bool break byte chan d_step D_proctype do else empty enabled
eval fi full goto hidden if init int len mtype nempty never nfull od of pc_value printf
printm priority proctype provided run short skip timeout typedef unless unsigned xr xs
true false np_ last select for in c_code c_decl c_expr c_state c_track local show trace
notrace hidden inline get_priority set_priority ltl state
"""
_KEYWORDS = frozenset(_RESERVED_WORDS.split())


def _expr(e: E.Expr, names: NameMap) -> str:
    return write_expr(e, names, PROMELA)


def to_promela(machine: Machine) -> str:
    """``machine`` as a Promela model (see the module docstring for its shape)."""
    names = NameMap(_KEYWORDS)
    st = {s: names.get("S_" + s, "state") for s in machine.states}
    proc = names.get(machine.name, "proctype")
    ins = [names.get(s, "signal") for s in machine.inputs]
    outs = [names.get(s, "signal") for s in machine.outputs]
    out = [f"/* {machine.name}, written by fsmcheck export --format promela */",
           "mtype = { " + ", ".join(st.values()) + " };",
           f"mtype state = {st[machine.initial[0]]};"]
    out += [f"bool {s};" for s in (*ins, *outs)]
    for v in machine.variables:
        init = str(v.initial).lower() if v.is_bool else str(v.initial)
        out.append(f"{'bool' if v.is_bool else 'int'} {names.get(v.name, 'var')} = {init};")
    body: list[str] = []
    if len(machine.initial) > 1:  # several initial states: the first step picks one
        body.append("    if " + " ".join(f":: state = {st[s]}" for s in machine.initial)
                    + " fi;")
    body += ["    do", "    :: atomic {"]
    enums = groups(machine.inputs)
    for group in enums.values():  # an enumerated signal: absent, or one value
        vs = [names.get(n, "signal") for n in group]
        body.append("        " + " ".join(f"{v} = false;" for v in vs))
        body.append("        if :: skip " + " ".join(f":: {v} = true" for v in vs) + " fi;")
    body += [f"        if :: {names.get(s, 'signal')} = true :: "
             f"{names.get(s, 'signal')} = false fi;"
             for s in machine.inputs if signal_of(s) not in enums]
    body.append("        if")
    if machine.stutter:
        quiet = " && ".join(f"!{s}" for s in ins) or "true"
        body.append(f"        :: {quiet} -> " + "; ".join(
            [f"{o} = false" for o in outs] or ["skip"]))
    some = " || ".join(ins)
    for t in machine.transitions:
        guard = _expr(t.guard, names)
        if machine.stutter and ins:
            guard = f"{guard} && ({some})"
        acts = [f"state = {st[t.target]}"]
        acts += [f"{names.get(o, 'signal')} = {'true' if o in t.outputs else 'false'}"
                 for o in machine.outputs]
        # Assignments are simultaneous: evaluate every right-hand side before writing.
        for a in t.assignments:
            acts.append(f"tmp_{names.get(a.name, 'var')} = {_expr(a.expr, names)}")
        for a in t.assignments:
            n = names.get(a.name, "var")
            acts.append(f"{n} = tmp_{n}")
            v = machine.variable(a.name)
            if not v.is_bool:
                acts.append(f"assert({v.low} <= {n} && {n} <= {v.high})")
        body.append(f"        :: state == {st[t.source]} && ({guard}) -> " + "; ".join(acts))
    body += ["        fi", "    }", "    od"]
    if any(t.assignments for t in machine.transitions):
        decls = [f"    {'bool' if v.is_bool else 'int'} tmp_{names.get(v.name, 'var')};"
                 for v in machine.variables]
        body = decls + body
    out += ["", f"active proctype {proc}() {{", *body, "}"]
    return "\n".join(out) + "\n"
