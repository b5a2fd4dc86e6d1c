"""Machines written back as ``.fsm`` text (docs/language.md) that parses to the same machine.

Used by ``fsmcheck minimise`` (the quotient machine) and ``fsmcheck compose`` (the
flattened system). The text declares ``states`` explicitly, so that the order of the
states, and states without transitions, survive the round trip; transitions keep their
order, so that an ``else`` resolves to the same complement when the text is loaded again.

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> m = Machine.build("Blink", inputs=["tick"], outputs=["on"], states=["off", "lit"],
...                   initial=["off"],
...                   transitions=[("off", "lit", Signal("tick"), ["on"]),
...                                ("off", "off", None, []), ("lit", "off", None, [])],
...                   else_of=frozenset({1}))
>>> print(to_fsm_text(m), end="")
machine Blink {
    input tick
    output on
    states off, lit
    initial off
<BLANKLINE>
    off -> lit when tick / on
    off -> off else
    lit -> off
}
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

from ..errors import MAX_NESTING, Diagnostic, FsmUsageError, first_control
from .expr import TRUE, And, Arith, Compare, Expr, IntLit, Neg, Not, Or, Signal, to_text, walk
from .machine import Machine, Transition, Variable
from .signals import declarations, signal_of, split, value_text

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

# The words of the grammar (fsm.lark); the language reserves them all.
KEYWORDS = frozenset({
    "import", "machine", "system", "input", "output", "states", "initial", "stutter", "var",
    "bool", "true", "false", "when", "else", "do", "compose", "async", "hide", "check", "not",
    "deterministic", "receptive", "never", "always", "reachable", "refines", "simulates",
    "equivalent", "ltl", "ctl", "fair",
})


def is_identifier(name: str) -> bool:
    """Whether ``name`` can be written as a name in a ``.fsm`` file.

    >>> is_identifier("red"), is_identifier("red.pedRed"), is_identifier("else")
    (True, False, False)
    """
    return bool(_IDENT.match(name)) and name not in KEYWORDS


def _check_names(machine: Machine) -> None:
    kinds: list[tuple[str, Iterable[str]]] = [
        ("machine", [machine.name]),
        ("input", dict.fromkeys(map(signal_of, machine.inputs))),
        ("output", dict.fromkeys(map(signal_of, machine.outputs))),
        ("state", machine.states),
        ("variable", [v.name for v in machine.variables]),
    ]
    for kind, names in kinds:
        for n in names:
            if not is_identifier(n):
                why = "a reserved word" if n in KEYWORDS else "not an identifier"
                raise FsmUsageError(Diagnostic(
                    f"cannot write {machine.name!r} as .fsm text: {kind} name {n!r} is {why}",
                    None, "names are letters, digits and '_', not starting with a digit"))
    for name in (*machine.inputs, *machine.outputs):
        parts = split(name)
        k = first_control(parts[1]) if parts is not None else None
        if parts is not None and k is not None:
            what = "a line break" if parts[1][k] == "\n" else \
                f"the control character U+{ord(parts[1][k]):04X}"
            raise FsmUsageError(Diagnostic(
                f"cannot write {machine.name!r} as .fsm text: a value of {parts[0]!r} holds "
                f"{what}", None, "a value in a .fsm file is one line of printable text"))
    for t in machine.transitions:
        deepest = max((printed_nesting(e) for e in (t.guard, *(a.expr for a in t.assignments))),
                      default=0)
        if deepest > MAX_NESTING:
            raise FsmUsageError(Diagnostic(
                f"cannot write {machine.name!r} as .fsm text: the transition "
                f"{t.source} -> {t.target} nests {deepest} deep, and a .fsm file at most "
                f"{MAX_NESTING} (nested too deeply)", None,
                "its guard combines guards that were already deep; check the original "
                "machines instead"))
        for node in walk(t.guard):
            # The parser reads "-1" as Neg(IntLit(1)); IntLit(-1) would not come back equal.
            if isinstance(node, IntLit) and node.value < 0:
                raise FsmUsageError(Diagnostic(
                    f"cannot write {machine.name!r} as .fsm text: a guard holds the negative "
                    f"literal {node.value}, which would read back as -({-node.value})"))


def printed_nesting(e: Expr) -> int:
    """How deeply ``e`` nests once written by :func:`~fsmcheck.model.expr.to_text` and read
    by the parser (which refuses more than MAX_NESTING): operators count, and so do the
    ``x == a`` of a value and the ``-`` of a negative literal; an ``x != a`` is one.

    >>> from fsmcheck.model.expr import Not, Signal, conj
    >>> printed_nesting(Not(conj(Signal("a"), Signal("x=b"))))
    3
    """
    depth: dict[int, int] = {}
    stack: list[tuple[Expr, bool]] = [(e, False)]
    while stack:
        x, done = stack.pop()
        if isinstance(x, Not) and isinstance(x.arg, Signal) and "=" in x.arg.name:
            depth[id(x)] = 1
            continue
        kids: tuple[Expr, ...] = (
            (x.arg,) if isinstance(x, (Not, Neg)) else tuple(x.args) if isinstance(x, (And, Or))
            else (x.left, x.right) if isinstance(x, (Arith, Compare)) else ())
        if not kids:
            depth[id(x)] = int((isinstance(x, Signal) and "=" in x.name)
                               or (isinstance(x, IntLit) and x.value < 0))
        elif done:
            depth[id(x)] = 1 + max(depth[id(k)] for k in kids)
        else:
            stack.append((x, True))
            stack.extend((k, False) for k in kids)
    return depth[id(e)]


def _var_decl(v: Variable) -> str:
    if v.is_bool:
        return f"var {v.name} : bool = {str(bool(v.initial)).lower()}"
    return f"var {v.name} : {v.low}..{v.high} = {int(v.initial)}"


def _expr(e: Expr) -> str:
    return to_text(e, style="fsm")


def signals_text(names: Sequence[str]) -> str:
    """A signal declaration's list: ``go, x : {a, "c d"}``."""
    return ", ".join(sig if values is None else
                     f"{sig} : {{{', '.join(map(value_text, values))}}}"
                     for sig, values in declarations(names))


def emit_text(name: str) -> str:
    """An output as a transition emits it: ``on``, or ``y = p`` for a value."""
    parts = split(name)
    return name if parts is None else f"{parts[0]} = {value_text(parts[1])}"


def transition_text(t: Transition) -> str:
    """One transition line: ``src -> dst [when g | else] [/ o, ...] [do x := e, ...]``."""
    parts = [f"{t.source} -> {t.target}"]
    if t.is_else:
        parts.append("else")
    elif t.guard != TRUE:
        parts.append(f"when {_expr(t.guard)}")
    if t.outputs:
        parts.append("/ " + ", ".join(emit_text(o) for o in sorted(t.outputs)))
    if t.assignments:
        parts.append("do " + ", ".join(f"{a.name} := {_expr(a.expr)}" for a in t.assignments))
    return " ".join(parts)


def to_fsm_text(machine: Machine, comments: Sequence[str] = (), indent: str = "    ") -> str:
    """``machine`` as a ``machine`` block of ``.fsm`` text, ending with a newline.

    ``comments`` are written as ``#`` lines above the block (e.g. which states a
    minimised machine merged).

    Raises
    ------
    FsmUsageError
        When a name cannot be written in the language (not an identifier, or a keyword).
    """
    _check_names(machine)
    out = [f"# {c}" if c else "#" for c in comments]
    out.append(f"machine {machine.name} {{")
    if machine.inputs:
        out.append(f"{indent}input {signals_text(machine.inputs)}")
    if machine.outputs:
        out.append(f"{indent}output {signals_text(machine.outputs)}")
    out.extend(f"{indent}{_var_decl(v)}" for v in machine.variables)
    out.append(f"{indent}states {', '.join(machine.states)}")
    out.append(f"{indent}initial {', '.join(machine.initial)}")
    if machine.stutter:
        out.append(f"{indent}stutter")
    if machine.transitions:
        out.append("")
        out.extend(f"{indent}{transition_text(t)}" for t in machine.transitions)
    out.append("}")
    return "\n".join(out) + "\n"


def without_lines(machine: Machine) -> Machine:
    """``machine`` with every transition's source line set to 0: equality up to layout.

    A machine written by :func:`to_fsm_text` and loaded again equals the original up to
    the line numbers of its transitions.
    """
    from dataclasses import replace

    return replace(machine, transitions=tuple(replace(t, line=0) for t in machine.transitions))


__all__ = ["KEYWORDS", "emit_text", "is_identifier", "signals_text", "to_fsm_text",
           "transition_text", "without_lines"]
