"""The machine model: immutable, validated on construction.

A :class:`Machine` is the seed's five-tuple (States, Inputs, Outputs, update,
initialState) written with guards: Inputs = 2^inputs, Outputs = 2^outputs, and the update
relation given by the transitions. An input symbol is a ``frozenset`` of the present
input signals; ``frozenset()`` is ``absent``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import Diagnostic, ModelError, Span
from .expr import Expr, Signal, Var, conj, disj, negate, signals_of, variables_of

Symbol = frozenset[str]
ABSENT: Symbol = frozenset()


class ProductState(str):
    """A state of a system: one state per member, e.g. ``(run, red, pedRed)``.

    It is a ``str`` (so that code written for plain machines shows and compares it as
    a name) that also knows its parts; JSON shows it as ``{"Member": "state", ...}``
    (docs/cli.md).

    >>> s = ProductState((("TrafficLight", "red"), ("PedestrianLight", "pedRed")))
    >>> s, s.parts[0]
    ('(red, pedRed)', ('TrafficLight', 'red'))
    """

    parts: tuple[tuple[str, str], ...]

    def __new__(cls, parts: tuple[tuple[str, str], ...]) -> ProductState:
        self = super().__new__(cls, "(" + ", ".join(state for _m, state in parts) + ")")
        self.parts = tuple(parts)
        return self

    def __getnewargs__(self) -> tuple[tuple[tuple[str, str], ...]]:  # type: ignore[override]
        return (self.parts,)

    def member(self, name: str) -> str:
        """The state of member ``name``."""
        return dict(self.parts)[name]


@dataclass(frozen=True, slots=True)
class Variable:
    """``var NAME : LOW..HIGH = INIT`` or ``var NAME : bool = INIT``."""

    name: str
    low: int
    high: int
    initial: int | bool
    is_bool: bool = False

    def contains(self, value: int | bool) -> bool:
        if self.is_bool:
            return isinstance(value, bool)
        return not isinstance(value, bool) and self.low <= value <= self.high


@dataclass(frozen=True, slots=True)
class Assignment:
    """``name := expr`` in a transition's ``do`` part."""

    name: str
    expr: Expr


@dataclass(frozen=True, slots=True)
class Transition:
    """``source -> target when guard / outputs do assignments``.

    ``guard`` is the guard as written (``true`` when omitted); for an ``else``
    transition it is the resolved complement of the other guards leaving ``source``
    (see :meth:`Machine.effective_guard`), and ``is_else`` is set.
    """

    source: str
    target: str
    guard: Expr
    outputs: frozenset[str] = frozenset()
    is_else: bool = False
    assignments: tuple[Assignment, ...] = ()
    line: int = 0
    span: Span | None = field(default=None, compare=False, hash=False)
    # For a transition of a flattened system: (member, source line) of each member's part.
    origin: tuple[tuple[str, int], ...] = field(default=(), compare=False, hash=False)

    @property
    def label(self) -> str:
        """``guard / outputs`` in the seed's notation."""
        from .expr import to_text
        from .signals import symbol_text

        g = "else" if self.is_else else to_text(self.guard, style="seed")
        outs = ", ".join(map(symbol_text, sorted(self.outputs)))
        return f"{g} / {outs}" if outs else g


@dataclass(frozen=True, slots=True)
class Machine:
    """A (possibly non-deterministic) finite-state machine with pure signals.

    Parameters
    ----------
    name
        The machine's name.
    inputs, outputs
        Pure input and output signal names, in declaration order.
    states
        The states (modes), in order.
    initial
        The initial states; more than one makes the machine non-deterministic.
    transitions
        The transitions, ``else`` guards already resolved.
    stutter
        The Lee–Varaiya convention: on ``absent`` stay and emit absent.
    variables
        Extended state: bounded integer and boolean variables.

    Examples
    --------
    >>> from fsmcheck.model.expr import Signal, TRUE
    >>> m = Machine.build("Toggle", inputs=["t"], outputs=["on"], states=["off", "on_"],
    ...     initial=["off"], transitions=[("off", "on_", Signal("t"), ["on"]),
    ...                                  ("on_", "off", Signal("t"), [])])
    >>> m.states
    ('off', 'on_')
    """

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    states: tuple[str, ...]
    initial: tuple[str, ...]
    transitions: tuple[Transition, ...]
    stutter: bool = False
    variables: tuple[Variable, ...] = ()
    span: Span | None = field(default=None, compare=False, hash=False)
    # the transitions of each state, in order (transitions_from is called per state:
    # a scan of every transition each time made a machine of 20,000 states quadratic)
    _leaving: dict[str, tuple[Transition, ...]] = field(
        init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        self._validate_names()
        self._validate_states()
        self._validate_transitions()
        leaving: dict[str, list[Transition]] = {}
        for t in self.transitions:
            leaving.setdefault(t.source, []).append(t)
        object.__setattr__(self, "_leaving", {s: tuple(ts) for s, ts in leaving.items()})

    # -- construction -----------------------------------------------------------------

    @classmethod
    def build(
        cls,
        name: str,
        *,
        inputs: list[str] | tuple[str, ...],
        outputs: list[str] | tuple[str, ...],
        states: list[str] | tuple[str, ...] | None = None,
        initial: list[str] | tuple[str, ...],
        transitions: list[tuple[str, str, Expr | None, list[str] | tuple[str, ...]]],
        stutter: bool = False,
        else_of: frozenset[int] = frozenset(),
    ) -> Machine:
        """A machine from plain tuples ``(source, target, guard or None, outputs)``.

        ``guard`` ``None`` means ``true``; indices in ``else_of`` mark ``else``
        transitions, whose guards are resolved here.
        """
        if states is None:
            seen: dict[str, None] = dict.fromkeys(initial)
            for src, dst, _g, _o in transitions:
                seen.setdefault(src)
                seen.setdefault(dst)
            states = list(seen)
        raw = [
            Transition(
                src,
                dst,
                g if g is not None else conj(),
                frozenset(o),
                is_else=i in else_of,
                line=0,
            )
            for i, (src, dst, g, o) in enumerate(transitions)
        ]
        return cls(
            name,
            tuple(inputs),
            tuple(outputs),
            tuple(states),
            tuple(initial),
            resolve_else(raw),
            stutter,
        )

    # -- validation ----------------------------------------------------------------------

    def _fail(self, message: str) -> None:
        raise ModelError(Diagnostic(f"machine {self.name!r}: {message}", self.span))

    def _validate_names(self) -> None:
        for kind, names in (("input", self.inputs), ("output", self.outputs),
                            ("state", self.states)):
            if len(set(names)) != len(names):
                dup = next(n for n in names if names.count(n) > 1)
                self._fail(f"{kind} {dup!r} is declared twice")
        both = set(self.inputs) & set(self.outputs)
        if both:
            self._fail(f"signal {sorted(both)[0]!r} is both an input and an output")
        var_names = [v.name for v in self.variables]
        if len(set(var_names)) != len(var_names):
            self._fail("a variable is declared twice")
        for v in self.variables:
            if not v.contains(v.initial):
                self._fail(f"variable {v.name!r} starts at {v.initial!r}, outside its range")

    def _validate_states(self) -> None:
        if not self.initial:
            self._fail("no initial state")
        for s in self.initial:
            if s not in self.states:
                self._fail(f"initial state {s!r} is not a state")

    def _validate_transitions(self) -> None:
        states, inputs, outputs = set(self.states), set(self.inputs), set(self.outputs)
        var_names = {v.name for v in self.variables}
        else_sources: set[str] = set()
        for t in self.transitions:
            if t.source not in states or t.target not in states:
                self._fail(f"transition {t.source} -> {t.target} names an unknown state")
            unknown = signals_of(t.guard) - inputs
            if unknown:
                self._fail(f"guard reads {sorted(unknown)[0]!r}, which is not an input")
            if variables_of(t.guard) - var_names:
                self._fail(f"guard reads an unknown variable in {t.source} -> {t.target}")
            if t.outputs - outputs:
                self._fail(f"transition emits {sorted(t.outputs - outputs)[0]!r}, "
                           "which is not an output")
            for a in t.assignments:
                if a.name not in var_names:
                    self._fail(f"assignment to unknown variable {a.name!r}")
            if t.is_else:
                if t.source in else_sources:
                    self._fail(f"two else transitions leave {t.source!r}")
                else_sources.add(t.source)

    # -- queries -------------------------------------------------------------------------

    @property
    def is_extended(self) -> bool:
        return bool(self.variables)

    def transitions_from(self, state: str) -> tuple[Transition, ...]:
        return self._leaving.get(state, ())

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def initial_valuation(self) -> dict[str, int | bool]:
        return {v.name: v.initial for v in self.variables}

    def __repr__(self) -> str:
        return (f"Machine({self.name!r}, states={list(self.states)!r}, "
                f"inputs={list(self.inputs)!r}, outputs={list(self.outputs)!r})")


def resolve_else(transitions: list[Transition] | tuple[Transition, ...]) -> tuple[Transition, ...]:
    """Replace each ``else`` guard by the complement of the other guards of its source.

    The seed: ``else`` covers "all other input symbols" of the state. A source with only
    an ``else`` transition gets ``true``.
    """
    out: list[Transition] = []
    for t in transitions:
        if not t.is_else:
            out.append(t)
            continue
        others = [u.guard for u in transitions if u.source == t.source and not u.is_else]
        out.append(
            Transition(t.source, t.target, negate(disj(*others)), t.outputs, True,
                       t.assignments, t.line, t.span)
        )
    return tuple(out)


__all__ = [
    "ABSENT",
    "Assignment",
    "Machine",
    "ProductState",
    "Signal",
    "Symbol",
    "Transition",
    "Var",
    "Variable",
    "resolve_else",
]


def member_transitions(m: Machine, state: str) -> list[Transition]:
    """The transitions of ``m`` from ``state``, with stuttering made explicit.

    A ``stutter`` machine gets a self-loop on "no input present" (no outputs, no
    assignments), and its own transitions are restricted to "some input present".
    """
    own = list(m.transitions_from(state))
    if not m.stutter:
        return own
    some = disj(*(Signal(s) for s in m.inputs))
    loop = Transition(state, state, negate(some), frozenset(), False, (), 0)
    return [loop, *(Transition(t.source, t.target, conj(t.guard, some), t.outputs,
                               t.is_else, t.assignments, t.line, t.span) for t in own)]
