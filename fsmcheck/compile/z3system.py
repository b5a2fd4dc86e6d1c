"""A machine or a synchronous system as a z3 transition relation: the symbolic engines'
only view of a model.

A state is one integer per member for its mode (the index in ``machine.states``) and one
z3 term per variable; a reaction adds one boolean per signal and one integer per member
for the transition it takes (``-1``: the Lee–Varaiya stutter). Outputs are defined by
the transitions taken, and an output drives the same-named inputs in the same reaction
(cascade). The valued names of an enumerated input (``x=a``, ``x=b``) are exclusive:
at most one is present in a reaction. Systems with feedback loops (a constructive fixed
point) and interleaving systems are not encoded: :class:`Unsupported` says so.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> enc = Encoding(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
>>> enc.state_size
3
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import z3

from ..model import expr as E
from ..model.machine import Machine, ProductState
from ..model.signals import groups
from ..model.system import System
from ..model.trace import Step, Valuation


class Unsupported(Exception):
    """A model or property the symbolic encoding does not cover (with the reason)."""


@dataclass(frozen=True, slots=True)
class Frame:
    """The z3 constants of one state: ``modes[j]`` and ``vars[j][name]`` per member."""

    modes: tuple[Any, ...]
    vars: tuple[dict[str, Any], ...]

    def flat(self) -> list[Any]:
        return [*self.modes, *(v for vs in self.vars for v in vs.values())]


@dataclass(frozen=True, slots=True)
class Reaction:
    """The z3 constants of one reaction: a boolean per signal, a choice per member."""

    signals: dict[str, Any]
    choices: tuple[Any, ...]


class Encoding:
    """The transition relation of ``subject`` (a machine or a synchronous system)."""

    def __init__(self, subject: Machine | System):
        if isinstance(subject, System):
            if subject.asynchronous:
                raise Unsupported("interleaving (async) systems are not encoded")
            if subject.cycles:
                raise Unsupported("systems with feedback loops are not encoded")
            self.names: tuple[str, ...] | None = tuple(m.name for m in subject.members)
            self.machines = tuple(m.machine for m in subject.members)
            self.inputs = tuple(subject.inputs)
            hidden = subject.hidden
        else:
            self.names = None
            self.machines = (subject,)
            self.inputs = tuple(subject.inputs)
            hidden = frozenset()
        for m in self.machines:
            if any(isinstance(s, ProductState) for s in m.states):
                raise Unsupported("members that are systems themselves are not encoded")
        self.outputs = tuple(o for m in self.machines for o in m.outputs)
        self.visible = tuple(o for o in self.outputs if o not in hidden)
        self.signals = tuple(dict.fromkeys([*self.inputs, *self.outputs]))
        self.driver = {o: j for j, m in enumerate(self.machines) for o in m.outputs}
        self.state_size = 1
        for m in self.machines:
            self.state_size *= len(m.states)
            for v in m.variables:
                self.state_size *= 2 if v.is_bool else v.high - v.low + 1

    # -- constants ---------------------------------------------------------------------

    def frame(self, tag: str) -> Frame:
        modes = tuple(z3.Int(f"{tag}!mode{j}") for j in range(len(self.machines)))
        vs = tuple({v.name: (z3.Bool if v.is_bool else z3.Int)(f"{tag}!{j}!{v.name}")
                    for v in m.variables} for j, m in enumerate(self.machines))
        return Frame(modes, vs)

    def reaction(self, tag: str) -> Reaction:
        return Reaction({s: z3.Bool(f"{tag}!sig!{s}") for s in self.signals},
                        tuple(z3.Int(f"{tag}!choice{j}") for j in range(len(self.machines))))

    # -- formulas ----------------------------------------------------------------------

    def valid(self, s: Frame) -> Any:
        """``s`` is a state: modes and variables in their ranges."""
        out = []
        for j, m in enumerate(self.machines):
            out += [s.modes[j] >= 0, s.modes[j] < len(m.states)]
            for v in m.variables:
                if not v.is_bool:
                    x = s.vars[j][v.name]
                    out += [x >= v.low, x <= v.high]
        return z3.And(out)

    def init(self, s: Frame) -> Any:
        return z3.And(self.init_parts(s))

    def init_parts(self, s: Frame) -> list[Any]:
        """The initial condition of each constant of :meth:`Frame.flat`, in its order."""
        out = [z3.Or([s.modes[j] == m.states.index(i) for i in m.initial])
               for j, m in enumerate(self.machines)]
        for j, m in enumerate(self.machines):
            out += [s.vars[j][v.name] == v.initial for v in m.variables]
        return out

    def react(self, s: Frame, x: Reaction) -> Any:
        """Some reaction from ``s`` with signals and choices ``x``."""
        out = []
        for j, m in enumerate(self.machines):
            c = x.choices[j]
            options = []
            quiet = z3.And([z3.Not(x.signals[i]) for i in m.inputs] or [z3.BoolVal(True)])
            for k, t in enumerate(m.transitions):
                en = z3.And(c == k, s.modes[j] == m.states.index(t.source),
                            self._term(t.guard, j, s, x.signals))
                options.append(z3.And(en, z3.Not(quiet)) if m.stutter else en)
            if m.stutter:
                options.append(z3.And(c == -1, quiet))
            out.append(z3.Or(options) if options else z3.BoolVal(False))
            for o in m.outputs:
                emitted = [c == k for k, t in enumerate(m.transitions) if o in t.outputs]
                out.append(x.signals[o] == (z3.Or(emitted) if emitted else z3.BoolVal(False)))
        # an enumerated input is present with one value at most (its valued names)
        for names in groups(self.inputs).values():
            if len(names) > 1:
                out.append(z3.AtMost(*(x.signals[n] for n in names), 1))
        return z3.And(out)

    def _next_values(self, j: int, s: Frame, x: Reaction) -> tuple[Any, dict[str, Any]]:
        m = self.machines[j]
        c = x.choices[j]
        mode: Any = s.modes[j]  # the stutter keeps everything
        vals = dict(s.vars[j])
        for k in reversed(range(len(m.transitions))):
            t = m.transitions[k]
            mode = z3.If(c == k, m.states.index(t.target), mode)
            assigned = {a.name: a.expr for a in t.assignments}
            for v in m.variables:
                if v.name in assigned:
                    vals[v.name] = z3.If(c == k, self._term(assigned[v.name], j, s, x.signals),
                                         vals[v.name])
        return mode, vals

    def successor(self, s: Frame, x: Reaction) -> Frame:
        """The state after the reaction ``x`` from ``s``, as terms over both."""
        nexts = [self._next_values(j, s, x) for j in range(len(self.machines))]
        return Frame(tuple(m for m, _ in nexts), tuple(vs for _, vs in nexts))

    def domains(self) -> list[tuple[int, int] | None]:
        """The range of each constant of :meth:`Frame.flat` (None: a boolean)."""
        out: list[tuple[int, int] | None] = [(0, len(m.states) - 1) for m in self.machines]
        for m in self.machines:
            out += [None if v.is_bool else (v.low, v.high) for v in m.variables]
        return out

    def initial_values(self) -> list[set[int]]:
        """The initial values of each constant of :meth:`Frame.flat` (booleans as 0/1,
        modes as state indices): the initial states are their product."""
        out = [{m.states.index(i) for i in m.initial} for m in self.machines]
        for m in self.machines:
            out += [{int(v.initial)} for v in m.variables]
        return out

    def flat_values(self, state: str, vals: Valuation) -> list[int]:
        """A state as the simulator writes it (:meth:`state_of`), as the values of the
        constants of :meth:`Frame.flat`."""
        if self.names is None:
            modes = [state]
        else:
            parts = dict(getattr(state, "parts", ()))
            modes = [parts[n] for n in self.names]
        values = dict(vals)
        out = [m.states.index(q) for m, q in zip(self.machines, modes, strict=True)]
        for j, m in enumerate(self.machines):
            for v in m.variables:
                key = v.name if self.names is None else f"{self.names[j]}.{v.name}"
                out.append(int(values[key]))
        return out

    def step(self, s: Frame, x: Reaction, t: Frame) -> Any:
        """A reaction from ``s`` (``x``) to ``t``, every variable staying in its range."""
        out = [self.react(s, x)]
        for j, m in enumerate(self.machines):
            mode, vals = self._next_values(j, s, x)
            out.append(t.modes[j] == mode)
            for v in m.variables:
                out.append(t.vars[j][v.name] == vals[v.name])
        out.append(self.valid(t))
        return z3.And(out)

    def violation(self, s: Frame, x: Reaction) -> Any:
        """A reaction from ``s`` whose assignments leave a variable's range."""
        out = []
        for j, m in enumerate(self.machines):
            _mode, vals = self._next_values(j, s, x)
            for v in m.variables:
                if not v.is_bool:
                    out.append(z3.Or(vals[v.name] < v.low, vals[v.name] > v.high))
        return z3.And(self.react(s, x), z3.Or(out)) if out else z3.BoolVal(False)

    def prop(self, e: E.Expr, s: Frame, x: Reaction | None) -> Any:
        """A property's guard at state ``s`` (and reaction ``x`` when it reads signals)."""
        return self._term(e, None, s, x.signals if x is not None else None)

    def _term(self, e: E.Expr, j: int | None, s: Frame,
              sig: dict[str, Any] | None) -> Any:
        """``e`` over state ``s`` and signals ``sig``; ``j`` is the member whose guard it
        is (local names), None for a property (``Member.name`` in a system)."""
        if isinstance(e, E.Const):
            return z3.BoolVal(e.value)
        if isinstance(e, E.Signal):
            if sig is None:
                raise Unsupported("a signal outside a reaction")
            visible = j is not None or e.name in self.inputs or e.name in self.visible
            return sig[e.name] if e.name in sig and visible else z3.BoolVal(False)
        if isinstance(e, E.InState):
            k = self._member(e.member) if j is None else j
            m = self.machines[k]
            if e.state not in m.states:
                return z3.BoolVal(False)
            return s.modes[k] == m.states.index(e.state)
        if isinstance(e, E.Var):
            k, name = (j, e.name) if j is not None else self._variable(e.name)
            return s.vars[k][name]
        if isinstance(e, E.IntLit):
            return z3.IntVal(e.value)
        if isinstance(e, E.Neg):
            return -self._term(e.arg, j, s, sig)
        if isinstance(e, E.Arith):
            a, b = self._term(e.left, j, s, sig), self._term(e.right, j, s, sig)
            return a + b if e.op == "+" else a - b if e.op == "-" else a * b
        if isinstance(e, E.Compare):
            a, b = self._term(e.left, j, s, sig), self._term(e.right, j, s, sig)
            ops: dict[str, Callable[[Any, Any], Any]] = {
                "==": lambda p, q: p == q, "!=": lambda p, q: p != q,
                "<": lambda p, q: p < q, "<=": lambda p, q: p <= q,
                ">": lambda p, q: p > q, ">=": lambda p, q: p >= q}
            return ops[e.op](a, b)
        if isinstance(e, E.Not):
            return z3.Not(self._term(e.arg, j, s, sig))
        if isinstance(e, (E.And, E.Or)):
            args = [self._term(a, j, s, sig) for a in e.args]
            return z3.And(args) if isinstance(e, E.And) else z3.Or(args)
        raise TypeError(f"not an expression: {e!r}")

    def _member(self, name: str | None) -> int:
        if self.names is None:
            if name is None:
                return 0
            raise Unsupported(f"'{name}' is not a member")
        if name in self.names:
            return self.names.index(name)
        raise Unsupported(f"'{name}' is not a member (nested members are not encoded)")

    def _variable(self, name: str) -> tuple[int, str]:
        if self.names is None:
            return 0, name
        member, _, local = name.partition(".")
        return self._member(member), local

    # -- reading models ----------------------------------------------------------------

    def state_of(self, model: Any, s: Frame) -> tuple[str, Valuation]:
        """The state and variables of ``s`` in ``model``, as the simulator writes them."""
        modes = [m.states[model.eval(s.modes[j], model_completion=True).as_long()]
                 for j, m in enumerate(self.machines)]
        vals: list[tuple[str, int | bool]] = []
        for j, m in enumerate(self.machines):
            for v in m.variables:
                raw = model.eval(s.vars[j][v.name], model_completion=True)
                value: int | bool = z3.is_true(raw) if v.is_bool else raw.as_long()
                vals.append((v.name if self.names is None else f"{self.names[j]}.{v.name}",
                             value))
        if self.names is None:
            return modes[0], tuple(vals)
        return ProductState(tuple(zip(self.names, modes, strict=True))), tuple(vals)

    def step_of(self, model: Any, s: Frame, x: Reaction) -> Step:
        state, vals = self.state_of(model, s)

        def present(names: Sequence[str]) -> frozenset[str]:
            return frozenset(n for n in names
                             if z3.is_true(model.eval(x.signals[n], model_completion=True)))

        return Step(state, present(self.inputs), present(self.visible), vals)



def solver(timeout_ms: int | None = None) -> Any:
    """A fresh z3 solver (callers outside this module never touch z3 themselves)."""
    out = z3.Solver()
    if timeout_ms is not None:
        out.set(timeout=timeout_ms)
    return out


def is_sat(result: Any) -> bool:
    return bool(result == z3.sat)


def is_unsat(result: Any) -> bool:
    return bool(result == z3.unsat)


def conj(*args: Any) -> Any:
    return z3.And(list(args))


def disj(*args: Any) -> Any:
    return z3.Or(list(args))


def negation(a: Any) -> Any:
    return z3.Not(a)


def distinct_states(a: Frame, b: Frame) -> Any:
    return z3.Or([p != q for p, q in zip(a.flat(), b.flat(), strict=True)])


def is_true_in(model: Any, formula: Any) -> bool:
    """Whether ``formula`` evaluates to true in ``model``."""
    return bool(z3.is_true(model.eval(formula, model_completion=True)))
