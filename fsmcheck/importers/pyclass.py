"""Python state machines as machines: python-statemachine classes, transitions machines.

``pkg.module:Name`` names a python-statemachine ``StateMachine`` subclass, or a
transitions ``Machine`` (or flat ``HierarchicalMachine``) object; the module is imported,
which runs its code (only where the user asked for it: see :mod:`fsmcheck.lang.loader`).
The machine is read by introspection:

- its states (in declaration order) and initial state;
- its events as pure input signals: a reaction in which exactly one event is present
  fires that event; with no event present, or several (the libraries take one event at
  a time), the machine stays where it is;
- its outputs: one pure signal per state, present in the reaction that enters the state
  or stays in it (the state the machine shows afterwards), so that a specification's
  outputs can be related to it by renaming;
- its transitions, tried in order, each with its conditions (``cond``/``unless``,
  ``conditions``/``unless``): a condition that is a *known predicate* (transitions'
  ``is_<state>``, python-statemachine's ``In('state')``) is decided from the
  source state; a condition the class computes (a method name, a boolean expression of
  names, a callable) becomes a free input signal named after it, so the model lets the
  environment choose it and over-approximates the class, and the report says so;
- an event with no transition from a state, or whose conditions all fail, blocks the
  machine (the library raises) unless the class ignores it (python-statemachine's
  ``allow_event_without_transition``, transitions' ``ignore_invalid_triggers``; a
  transitions event whose conditions fail does nothing), which the model reads as
  staying.

Compound and parallel states are refused: the libraries give them SCXML's semantics
(an event fires the innermost enabled transition only; ``done.state`` events), while in
the ``.fsm`` language's hierarchical machines (docs/statecharts.md) the refinement and
the refined state both react to one input; no translation between the two is written
yet. Callbacks
(``on_enter``, ``after``, ...) are actions, not part of the machine, and are not read.
"""

from __future__ import annotations

import importlib
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import Diagnostic, FsmUsageError
from ..model import expr as E
from ..model.fsm_text import KEYWORDS, is_identifier
from ..model.machine import Machine, Transition
from .reference import is_reference


@dataclass(frozen=True, slots=True)
class PyMachine:
    """An imported machine, what could not be imported exactly (``notes``), and whether
    the model over-approximates the class (free inputs for computed conditions)."""

    machine: Machine
    library: str
    notes: tuple[str, ...] = ()
    over_approximates: bool = False


def _refuse(ref: str, message: str, hint: str | None = None) -> FsmUsageError:
    return FsmUsageError(Diagnostic(f"cannot import {ref}: {message}", None, hint))


def resolve(ref: str) -> Any:
    """The object ``pkg.module:Name`` names (the module imported, the current directory
    first on the path)."""
    module_name, _, attr = ref.partition(":")
    cwd = str(Path.cwd())
    if cwd not in sys.path:
        sys.path.insert(0, cwd)
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise _refuse(ref, str(err), "run from the directory that holds the package") from None
    except Exception as err:
        raise _refuse(ref, f"importing {module_name} failed: {type(err).__name__}: {err}") \
            from None
    if not hasattr(module, attr):
        raise _refuse(ref, f"{module_name} has no {attr!r}")
    return getattr(module, attr)


def import_python(ref: str) -> PyMachine:
    """The machine of the python-statemachine class or transitions machine ``ref``.

    Raises
    ------
    FsmUsageError
        When the module cannot be imported, the object is neither, or it has compound or
        parallel states.
    """
    obj = resolve(ref)
    name = _identifier(ref.partition(":")[2], "M")
    if _is_statemachine_class(obj):
        return _from_statemachine(ref, name, obj)
    if _is_transitions_machine(obj):
        return _from_transitions(ref, name, obj)
    raise _refuse(ref, f"{type(obj).__name__} {obj!r:.60} is neither a python-statemachine "
                  "StateMachine class nor a transitions Machine",
                  "pip install 'fsmcheck[statemachine]' or 'fsmcheck[transitions]' for the "
                  "libraries")


def _is_statemachine_class(obj: object) -> bool:
    try:
        from statemachine import StateMachine
    except ImportError:
        return False
    return isinstance(obj, type) and issubclass(obj, StateMachine)


def _is_transitions_machine(obj: object) -> bool:
    try:
        from transitions import Machine as TMachine
    except ImportError:
        return False
    return isinstance(obj, TMachine)


def _identifier(text: str, fallback: str) -> str:
    out = re.sub(r"\W", "_", text)
    if not out or out[0].isdigit():
        out = f"{fallback}_{out}"
    return f"{out}_" if out in KEYWORDS else out


# -- the moves, library-independent ----------------------------------------------------------


@dataclass
class _Move:
    source: str
    target: str | None  # None: stays (an internal transition)
    event: str
    conditions: list[tuple[object, bool]]  # (condition, expected value)
    where: str  # for the notes: "melt (solid -> liquid)"


@dataclass
class _Builder:
    ref: str
    states: list[str]
    events: list[str]
    known: dict[str, str]  # condition name -> the state it tests (known predicates)
    free: dict[str, str] = field(default_factory=dict)  # condition text -> input signal
    notes: list[str] = field(default_factory=list)

    def condition(self, cond: object, source: str, where: str) -> E.Expr:
        """A condition as a guard: known predicates decided from ``source``, names as
        free inputs, anything else one free input."""
        if isinstance(cond, str):
            parsed = self._expression(cond, source, where)
            if parsed is not None:
                return parsed
            return self._free(cond, f"cond_{len(self.free) + 1}", where)
        label = getattr(cond, "__name__", None)
        base = label if isinstance(label, str) and is_identifier(label) else None
        return self._free(f"<code {id(cond)}>", base or f"cond_{len(self.free) + 1}", where,
                          shown=label or repr(cond))

    def _free(self, key: str, base: str, where: str, shown: str | None = None) -> E.Expr:
        signal = self.free.get(key)
        if signal is None:
            signal = base
            taken = {*self.states, *self.events, *self.free.values()}
            while signal in taken or signal in KEYWORDS:
                signal = f"cond_{signal}"
            self.free[key] = signal
            self.notes.append(
                f"condition {shown or key!r} of {where} is computed by the class: it is the "
                f"free input '{signal}', so the model over-approximates {self.ref}")
        return E.Signal(signal)

    def _expression(self, text: str, source: str, where: str) -> E.Expr | None:
        """``a and not (b or c)`` over names, as python-statemachine reads condition
        strings; None when it is not one."""
        tokens = re.findall(r"\(|\)|'[^']*'|\"[^\"]*\"|[A-Za-z_][\w.]*|\S", text)
        pos = 0

        def atom() -> E.Expr | None:
            nonlocal pos
            if pos >= len(tokens):
                return None
            tok = tokens[pos]
            pos += 1
            if tok == "not" or tok == "!":
                inner = atom()
                return None if inner is None else E.negate(inner)
            if tok == "(":
                inner = disjunction()
                if inner is None or pos >= len(tokens) or tokens[pos] != ")":
                    return None
                pos += 1
                return inner
            if tok == "In" and tokens[pos:pos + 1] == ["("] and pos + 2 < len(tokens) \
                    and tokens[pos + 2] == ")" and tokens[pos + 1][:1] in "'\"":
                state = f"In:{tokens[pos + 1][1:-1]}"
                pos += 3
                if state not in self.known:
                    return None
                return E.conj() if self.known[state] == source else E.disj()
            if tok in ("True", "False"):
                return E.conj() if tok == "True" else E.disj()
            if tok in self.known:
                return E.conj() if self.known[tok] == source else E.disj()
            if is_identifier(tok) and tok not in ("and", "or"):
                return self._free(tok, tok, where)
            return None

        def conjunction() -> E.Expr | None:
            nonlocal pos
            parts = [atom()]
            while pos < len(tokens) and tokens[pos] in ("and", "&&"):
                pos += 1
                parts.append(atom())
            kept = [p for p in parts if p is not None]
            return E.conj(*kept) if len(kept) == len(parts) else None

        def disjunction() -> E.Expr | None:
            nonlocal pos
            parts = [conjunction()]
            while pos < len(tokens) and tokens[pos] in ("or", "||"):
                pos += 1
                parts.append(conjunction())
            kept = [p for p in parts if p is not None]
            return E.disj(*kept) if len(kept) == len(parts) else None

        result = disjunction()
        return result if result is not None and pos == len(tokens) else None

    def build(self, name: str, initial: str, moves: Sequence[_Move], *, stays_unhandled: bool,
              stays_failed: bool) -> Machine:
        """The machine: per state, each event's moves in order (a move fires when its
        conditions hold and no earlier one's do), and staying without an event."""
        ev = [E.Signal(e) for e in self.events]

        def only(i: int) -> E.Expr:
            return E.conj(ev[i], *(E.negate(o) for j, o in enumerate(ev) if j != i))

        guards_of: dict[tuple[str, str], list[tuple[str, E.Expr]]] = {}
        for mv in moves:
            g = E.conj(*(self.condition(c, mv.source, mv.where) if want else
                         E.negate(self.condition(c, mv.source, mv.where))
                         for c, want in mv.conditions))
            guards_of.setdefault((mv.source, mv.event), []).append(
                (mv.target or mv.source, g))
        out: list[Transition] = []
        for s in self.states:
            no_event = E.negate(E.disj(*(only(i) for i in range(len(ev))))) if ev else E.conj()
            out.append(Transition(s, s, no_event, frozenset({s})))
            for i, e in enumerate(self.events):
                listed = guards_of.get((s, e), [])
                earlier: list[E.Expr] = []
                for target, g in listed:
                    out.append(Transition(s, target, E.conj(only(i), g,
                                                            *(E.negate(x) for x in earlier)),
                                          frozenset({target})))
                    earlier.append(g)
                stays = stays_failed if listed else stays_unhandled
                if stays and (not listed or any(g != E.conj() for _t, g in listed)):
                    out.append(Transition(s, s, E.conj(only(i),
                                                       *(E.negate(x) for x in earlier)),
                                          frozenset({s})))
        inputs = (*self.events, *self.free.values())
        return Machine(name, inputs, tuple(self.states), tuple(self.states), (initial,),
                       tuple(out))


# -- python-statemachine ---------------------------------------------------------------------


def _from_statemachine(ref: str, name: str, cls: Any) -> PyMachine:
    states = list(cls.states)
    for st in states:
        if getattr(st, "parallel", False) or list(getattr(st, "states", []) or []):
            kind = "parallel" if st.parallel else "compound"
            raise _refuse(ref, f"state {st.id!r} is {kind}: compound and parallel states "
                          "are not supported", "their semantics (SCXML's) is not translated "
                          "to the .fsm language's hierarchical machines yet; import a flat "
                          "machine")
    ids = [_identifier(st.id, "s") for st in states]
    events = [_identifier(e.id, "e") for e in cls.events]
    known = {f"In:{st.id}": i for st, i in zip(states, ids, strict=True)}
    b = _Builder(ref, ids, events, known)
    id_of = {st.id: i for st, i in zip(states, ids, strict=True)}
    moves: list[_Move] = []
    for st in states:
        for t in st.transitions:
            # A condition named by a string (an attribute, or a boolean expression of
            # names), or the callable itself; expected_value False is an ``unless``.
            conds = [(spec.attr_name if spec.reference.name == "NAME" else spec.func,
                      bool(spec.expected_value))
                     for spec in t.cond.list if spec.group.name == "COND"]
            for e in t.events:
                target = None if t.internal else id_of[t.target.id]
                moves.append(_Move(id_of[st.id], target, _identifier(e.id, "e"), conds,
                                   f"{e.id} ({st.id} -> {t.target.id})"))
    initial = next((i for st, i in zip(states, ids, strict=True) if st.initial), ids[0])
    allow = bool(getattr(cls, "allow_event_without_transition", False))
    machine = b.build(name, initial, moves, stays_unhandled=allow, stays_failed=allow)
    return PyMachine(machine, "python-statemachine", tuple(b.notes), bool(b.free))


# -- transitions -----------------------------------------------------------------------------


def _from_transitions(ref: str, name: str, m: Any) -> PyMachine:
    for s in m.states.values():
        if getattr(s, "states", None):
            raise _refuse(ref, f"state {s.name!r} is compound: nested states are not "
                          "supported", "their semantics is not translated to the .fsm "
                          "language's hierarchical machines yet; import a flat machine")
    names = list(m.states)
    ids = [_identifier(n, "s") for n in names]
    id_of = dict(zip(names, ids, strict=True))
    auto = {f"to_{n}" for n in names} if getattr(m, "auto_transitions", False) else set()
    events = [e for e in m.events if e not in auto]
    notes: list[str] = []
    if auto:
        notes.append("the auto transitions to_<state> are not imported (they jump anywhere)")
    known = {f"is_{n}": i for n, i in zip(names, ids, strict=True)}
    b = _Builder(ref, ids, [_identifier(e, "e") for e in events], known)
    moves: list[_Move] = []
    for e in events:
        for source, ts in m.events[e].transitions.items():
            for t in ts:
                conds = [(c.func, bool(c.target)) for c in t.conditions]
                dest = None if t.dest is None else id_of[t.dest]
                moves.append(_Move(id_of[source], dest, _identifier(e, "e"), conds,
                                   f"{e} ({source} -> {t.dest})"))
    initial = id_of.get(m.initial, ids[0])
    ignore = bool(getattr(m, "ignore_invalid_triggers", False))
    machine = b.build(name, initial, moves, stays_unhandled=ignore, stays_failed=True)
    return PyMachine(machine, "transitions", tuple(notes + b.notes), bool(b.free))


__all__ = ["PyMachine", "import_python", "is_reference", "resolve"]
