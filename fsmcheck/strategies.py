"""Hypothesis strategies for property-based tests of, and with, state machines.

- :func:`machines` generates :class:`~fsmcheck.model.machine.Machine` values, optionally
  guaranteed deterministic and/or receptive (or guaranteed not), with or without
  variables. Examples shrink towards fewer states and fewer transitions.
- :func:`input_sequences` generates input sequences for a machine; :func:`traces`
  generates traces of a machine (every one replays through the simulator).
- :func:`conformance_machine` builds a :class:`~hypothesis.stateful.RuleBasedStateMachine`
  that drives an implementation (any object with ``react(inputs) -> outputs``) with
  inputs, follows the set of states the specification machine could be in, and fails
  as soon as an output is one the specification cannot produce; hypothesis shrinks the
  failure, and the message shows a locally minimal input sequence (:func:`minimal_inputs`).

``st.from_type(Machine)`` draws from ``machines()`` (registered when hypothesis starts,
through fsmcheck's ``hypothesis`` entry point, :mod:`fsmcheck.hypothesis_hook`, and again
when this module is imported).

Examples
--------
>>> from hypothesis import given
>>> from fsmcheck.analyses.determinacy import check_deterministic
>>> @given(machines(max_states=3, deterministic=True))
... def test_generated_machines_are_deterministic(m):
...     assert check_deterministic(m).holds
>>> test_generated_machines_are_deterministic()
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any, Protocol

# Installs made before the hook moved to its own module name it here, and hypothesis
# looks it up while this module is still importing hypothesis: it must exist first.
from .hypothesis_hook import _hypothesis_setup_hook  # noqa: F401

# isort: split
from hypothesis import assume
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, rule

from .analyses.configurations import Configuration, Configurations
from .analyses.simulate import check_symbol, reactions
from .model import expr as E
from .model.machine import Assignment, Machine, Symbol, Transition, Variable
from .model.signals import count_symbols, groups, signal_of, valued
from .model.signals import symbols as valid_symbols
from .model.trace import Step, Trace, Valuation, format_symbol

INPUT_NAMES = ("a", "b", "c", "d", "e", "f", "g", "h")
OUTPUT_NAMES = ("x", "y", "z", "u", "v", "w", "p", "q")
VARIABLE_NAMES = ("n", "k")

# Up to this many input signals the conformance test draws only input symbols that the
# specification can react to (found by enumeration); beyond, it draws any and assumes.
_ENUMERATE_INPUTS = 10


# -- argument checking ------------------------------------------------------------------

def _check_int(name: str, value: object, low: int, high: int | None = None) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise TypeError(f"expected an int for {name} but got {name}={value!r} "
                        f"({type(value).__name__})")
    if value < low or (high is not None and value > high):
        bound = f"between {low} and {high}" if high is not None else f"at least {low}"
        raise ValueError(f"expected {name} {bound} but got {name}={value!r}")
    return value


def _check_range(lo_name: str, lo: int, hi_name: str, hi: int) -> None:
    if lo > hi:
        raise ValueError(f"expected {lo_name} <= {hi_name} but got {lo_name}={lo!r} and "
                         f"{hi_name}={hi!r}")


def _check_flag(name: str, value: object) -> bool | None:
    if value is not None and not isinstance(value, bool):
        raise TypeError(f"expected True, False or None for {name} but got {name}={value!r} "
                        f"({type(value).__name__})")
    return value


def _check_machine(value: object) -> Machine:
    if not isinstance(value, Machine):
        raise TypeError(f"expected a Machine for machine but got machine={value!r} "
                        f"({type(value).__name__})")
    return value


# -- machines ---------------------------------------------------------------------------

@st.composite
def _partition(draw: st.DrawFn, atoms: Sequence[tuple[E.Expr, E.Expr]],
               depth: int) -> list[E.Expr]:
    """Disjoint guards that together cover every input (and valuation): a decision tree
    over ``atoms`` (pairs of a condition and its complement). Not splitting is the
    simplest example, so the tree shrinks to one leaf: one transition."""
    if depth == 0 or not atoms or not draw(st.booleans()):
        return [E.TRUE]
    i = draw(st.integers(0, len(atoms) - 1))
    yes, no = atoms[i]
    rest = [a for j, a in enumerate(atoms) if j != i]
    left = draw(_partition(rest, depth - 1))
    right = draw(_partition(rest, depth - 1))
    return [E.conj(yes, g) for g in left] + [E.conj(no, g) for g in right]


@st.composite
def _cube(draw: st.DrawFn, inputs: Sequence[str]) -> E.Expr:
    """A conjunction of literals (``true`` when empty, which is where it shrinks)."""
    lits: list[E.Expr] = []
    for s in inputs:
        choice = draw(st.sampled_from(("skip", "pos", "neg")))
        if choice == "pos":
            lits.append(E.Signal(s))
        elif choice == "neg":
            lits.append(E.Not(E.Signal(s)))
    return E.conj(*lits)


@st.composite
def _guard(draw: st.DrawFn, inputs: Sequence[str], variables: Sequence[Variable]) -> E.Expr:
    parts = [draw(_cube(inputs))]
    if len(variables) > 0 and draw(st.booleans()):
        v = draw(st.sampled_from(list(variables)))
        parts.append(_var_condition(v, draw(st.integers(v.low, v.high)))[0])
    if draw(st.booleans()):
        parts = [E.disj(E.conj(*parts), draw(_cube(inputs)))]
    return E.conj(*parts)


def _var_condition(v: Variable, c: int) -> tuple[E.Expr, E.Expr]:
    if v.is_bool:
        return E.Var(v.name), E.Not(E.Var(v.name))
    return (E.Compare("<=", E.Var(v.name), E.IntLit(c)),
            E.Compare(">", E.Var(v.name), E.IntLit(c)))


@st.composite
def _assignments(draw: st.DrawFn, variables: Sequence[Variable]) -> tuple[Assignment, ...]:
    out: list[Assignment] = []
    for v in variables:
        if not draw(st.booleans()):
            continue
        if v.is_bool:
            out.append(Assignment(v.name, E.Const(draw(st.booleans()))))
        else:  # constants within the range: a generated machine never leaves it
            out.append(Assignment(v.name, E.IntLit(draw(st.integers(v.low, v.high)))))
    return tuple(out)


@st.composite
def _variables(draw: st.DrawFn) -> tuple[Variable, ...]:
    out: list[Variable] = []
    for name in VARIABLE_NAMES[: draw(st.integers(1, len(VARIABLE_NAMES)))]:
        if draw(st.booleans()):
            out.append(Variable(name, 0, 1, draw(st.booleans()), is_bool=True))
        else:
            high = draw(st.integers(1, 3))
            out.append(Variable(name, 0, high, draw(st.integers(0, high))))
    return tuple(out)


def machines(*, min_states: int = 1, max_states: int = 4, min_inputs: int = 0,
             max_inputs: int = 3, min_outputs: int = 0, max_outputs: int = 2,
             deterministic: bool | None = None, receptive: bool | None = None,
             variables: bool = False, enumerated: bool = False,
             name: str = "M") -> st.SearchStrategy[Machine]:
    """Machines with pure signals ``a, b, ...`` (inputs) and ``x, y, ...`` (outputs).

    Parameters
    ----------
    min_states, max_states
        Bounds on the number of states ``s0, s1, ...``; ``s0`` is initial.
    min_inputs, max_inputs, min_outputs, max_outputs
        Bounds on the numbers of input and output signals (at most 8 each).
    deterministic, receptive
        ``True``: every example has the property; ``False``: none has it; ``None``
        (default): any.
    variables
        Give the machines bounded integer or boolean variables, read by guards and
        assigned by transitions.
    enumerated
        Also give them an enumerated input ``k : {k0, k1, ...}`` (1 to 3 values, read by
        guards as ``k == k0``) and an enumerated output ``r : {r0, r1}``.
    name
        The machines' name.

    Examples
    --------
    >>> from hypothesis import find
    >>> find(machines(deterministic=True, receptive=True), lambda m: True)
    Machine('M', states=['s0'], inputs=[], outputs=[])
    """
    min_states = _check_int("min_states", min_states, 1)
    max_states = _check_int("max_states", max_states, 1)
    _check_range("min_states", min_states, "max_states", max_states)
    min_inputs = _check_int("min_inputs", min_inputs, 0, len(INPUT_NAMES))
    max_inputs = _check_int("max_inputs", max_inputs, 0, len(INPUT_NAMES))
    _check_range("min_inputs", min_inputs, "max_inputs", max_inputs)
    min_outputs = _check_int("min_outputs", min_outputs, 0, len(OUTPUT_NAMES))
    max_outputs = _check_int("max_outputs", max_outputs, 0, len(OUTPUT_NAMES))
    _check_range("min_outputs", min_outputs, "max_outputs", max_outputs)
    det = _check_flag("deterministic", deterministic)
    rec = _check_flag("receptive", receptive)
    for flag, value in (("variables", variables), ("enumerated", enumerated)):
        if not isinstance(value, bool):
            raise TypeError(f"expected a bool for {flag} but got {flag}={value!r} "
                            f"({type(value).__name__})")
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"expected an identifier for name but got name={name!r}")

    @st.composite
    def build(draw: st.DrawFn) -> Machine:
        n = draw(st.integers(min_states, max_states))
        states = [f"s{i}" for i in range(n)]
        inputs = list(INPUT_NAMES[: draw(st.integers(min_inputs, max_inputs))])
        outputs = list(OUTPUT_NAMES[: draw(st.integers(min_outputs, max_outputs))])
        if enumerated:
            inputs += [valued("k", f"k{i}") for i in range(draw(st.integers(1, 3)))]
            outputs += [valued("r", "r0"), valued("r", "r1")]
        vs = draw(_variables()) if variables else ()
        atoms: list[tuple[E.Expr, E.Expr]] = [(E.Signal(s), E.Not(E.Signal(s)))
                                              for s in inputs]
        for v in vs:
            atoms.append(_var_condition(v, draw(st.integers(v.low, max(v.low, v.high - 1)))))

        def transition(src: str, guard: E.Expr) -> Transition:
            dst = states[draw(st.integers(0, n - 1))]
            drawn = draw(st.lists(st.sampled_from(outputs), unique=True)) if outputs else []
            # One value per enumerated output: the first one drawn.
            outs = frozenset(o for i, o in enumerate(drawn)
                             if not any(signal_of(p) == signal_of(o) for p in drawn[:i]))
            return Transition(src, dst, guard, outs, assignments=draw(_assignments(vs)))

        ts: list[Transition] = []
        for src in states:
            if det is True or rec is True:
                leaves = draw(_partition(atoms, 3))
                for g in leaves:
                    # deterministic only: a leaf may go without a transition (a gap)
                    if rec is True or draw(st.booleans()):
                        ts.append(transition(src, g))
            if det is not True:
                extra = draw(st.lists(_guard(inputs, vs), max_size=3))
                ts.extend(transition(src, g) for g in extra)
        gap: str | None = None
        if rec is False:
            # A state with no transition reacts to nothing: receptiveness fails there.
            gap = states[draw(st.integers(0, n - 1))]
            ts = [t for t in ts if t.source != gap]
        if det is False:
            others = [s for s in states if s != gap]
            if others:  # two transitions enabled on every input: determinacy fails
                src = others[draw(st.integers(0, len(others) - 1))]
                ts += [transition(src, E.TRUE), transition(src, E.TRUE)]
            else:
                # The gap is the only state: overlap on one input, leave the rest uncovered
                # (impossible without inputs, where absent is the only symbol).
                assume(bool(inputs))
                g = E.Signal(inputs[0])
                assert gap is not None
                ts += [transition(gap, g), transition(gap, g)]
        ts = [Transition(t.source, t.target, t.guard, t.outputs, False, t.assignments,
                         line=i + 1) for i, t in enumerate(ts)]
        return Machine(name, tuple(inputs), tuple(outputs), tuple(states), (states[0],),
                       tuple(ts), variables=vs)

    strategy: st.SearchStrategy[Machine] = build()
    return strategy


# -- inputs and traces ------------------------------------------------------------------

def symbols(machine: Machine) -> st.SearchStrategy[Symbol]:
    """Input symbols of ``machine``: sets of its input signals (``frozenset()`` is absent),
    with at most one value of each enumerated signal; they shrink towards absent."""
    machine = _check_machine(machine)
    if not machine.inputs:
        return st.just(frozenset())
    enums = groups(machine.inputs)
    pure = [n for n in machine.inputs if signal_of(n) not in enums]
    parts: list[st.SearchStrategy[frozenset[str]]] = []
    if pure:
        parts.append(st.frozensets(st.sampled_from(pure)))
    for values in enums.values():
        parts.append(st.sampled_from([frozenset(), *(frozenset({v}) for v in values)]))
    return st.tuples(*parts).map(lambda xs: frozenset().union(*xs))


def input_sequences(machine: Machine, max_len: int = 8,
                    min_len: int = 0) -> st.SearchStrategy[list[Symbol]]:
    """Lists of input symbols of ``machine``, of length ``min_len`` to ``max_len``.

    Examples
    --------
    >>> from hypothesis import find
    >>> m = Machine.build("T", inputs=["go"], outputs=[], initial=["s"], transitions=[])
    >>> find(input_sequences(m, max_len=3), lambda xs: frozenset({"go"}) in xs)
    [frozenset({'go'})]
    """
    machine = _check_machine(machine)
    max_len = _check_int("max_len", max_len, 0)
    min_len = _check_int("min_len", min_len, 0)
    _check_range("min_len", min_len, "max_len", max_len)
    return st.lists(symbols(machine), min_size=min_len, max_size=max_len)


def traces(machine: Machine, max_len: int = 8) -> st.SearchStrategy[Trace]:
    """Traces of ``machine`` (as :func:`fsmcheck.analyses.simulate.is_trace` accepts them).

    Each step draws an input symbol and one of the possible updates; a trace stops early
    where the machine has no (legal) reaction.
    """
    machine = _check_machine(machine)
    max_len = _check_int("max_len", max_len, 0)
    init_vals: Valuation = tuple((v.name, v.initial) for v in machine.variables)

    @st.composite
    def build(draw: st.DrawFn) -> Trace:
        state = draw(st.sampled_from(machine.initial))
        vals = init_vals
        steps: list[Step] = []
        for _ in range(draw(st.integers(0, max_len))):
            x = draw(symbols(machine))
            options = [r for r in reactions(machine, state, x, vals) if r.violation is None]
            if not options:
                break
            r = draw(st.sampled_from(options))
            steps.append(Step(state, x, r.output, vals,
                              r.transition.line if r.transition is not None else None))
            state, vals = r.target, r.valuation
        return Trace(tuple(steps), state, vals)

    return build()


# -- conformance of an implementation ---------------------------------------------------

class Implementation(Protocol):
    """What :func:`conformance_machine` drives: one reaction per call."""

    def react(self, inputs: frozenset[str]) -> Iterable[str]:
        """Take the present input signals, return the present output signals."""
        ...


def _all_symbols(inputs: Sequence[str]) -> list[Symbol]:
    return sorted(valid_symbols(inputs), key=len)


_Possible = frozenset[Configuration]


def _step(track: Configurations, possible: _Possible, x: Symbol,
          got: Symbol) -> tuple[_Possible, set[Symbol]]:
    """The specification states after ``x``/``got``, and the outputs it allowed."""
    moves = track.moves(possible, x)
    return moves.after(got), set(moves.outputs)


def _replay(spec: Machine, factory: Callable[[], Implementation],
            inputs: Sequence[Symbol]) -> str | None:
    """Drive a fresh implementation with ``inputs``: the explanation of its first
    non-conforming output, or None (it conforms, or the specification cannot take an
    input, so the sequence says nothing)."""
    impl = factory()
    track = Configurations(spec)
    possible = track.start
    history: list[tuple[Symbol, Symbol]] = []
    for x in inputs:
        if not track.moves(possible, x).reacts:
            return None
        got = frozenset(impl.react(x))
        history.append((x, got))
        nxt, allowed = _step(track, possible, x, got)
        if not nxt:
            return _explain(spec, history, possible, allowed)
        possible = nxt
    return None


def minimal_inputs(spec: Machine, factory: Callable[[], Implementation],
                   inputs: Sequence[Symbol]) -> list[Symbol]:
    """A sub-sequence of ``inputs`` (fewer reactions, then fewer present signals) on
    which a fresh implementation still fails to conform; locally minimal: dropping any
    one reaction or signal more makes it conform."""
    best = list(inputs)
    changed = True
    while changed:
        changed = False
        for i in range(len(best)):
            cand = best[:i] + best[i + 1:]
            if _replay(spec, factory, cand) is not None:
                best, changed = cand, True
                break
        if changed:
            continue
        for i, x in enumerate(best):
            for sig in sorted(x):
                cand = [*best[:i], x - {sig}, *best[i + 1:]]
                if _replay(spec, factory, cand) is not None:
                    best, changed = cand, True
                    break
            if changed:
                break
    return best


class ConformanceFailure(AssertionError):
    """The implementation produced an output the specification cannot produce.

    The message shows a locally minimal failing input sequence (see
    :func:`minimal_inputs`), computed when the message is first shown, on top of
    hypothesis's own shrinking.
    """

    def __init__(self, spec: Machine, factory: Callable[[], Implementation],
                 inputs: Sequence[Symbol], explanation: str):
        super().__init__(explanation)
        self.spec, self.factory = spec, factory
        self.inputs = tuple(inputs)
        self._found = explanation
        self._text: str | None = None

    def __str__(self) -> str:
        if self._text is None:
            try:
                shortest = minimal_inputs(self.spec, self.factory, self.inputs)
                self._text = _replay(self.spec, self.factory, shortest) or self._found
            except Exception:  # an implementation that misbehaves on replay
                self._text = self._found
        return self._text


def conformance_machine(spec: Machine, factory: Callable[[], Implementation], *,
                        name: str | None = None) -> type[RuleBasedStateMachine]:
    """A hypothesis state machine testing that ``factory()`` behaves as ``spec`` allows.

    Each step draws an input symbol that ``spec`` can react to from some state it could
    be in, calls ``react`` on the implementation, and keeps the specification states
    that can produce the same output (a non-deterministic ``spec`` allows any of its
    behaviors). When none can, the test fails with the behavior so far; hypothesis
    shrinks it to a minimal input sequence.

    Parameters
    ----------
    spec
        The specification machine.
    factory
        Called once per test case: a fresh implementation object with a
        ``react(inputs: frozenset[str]) -> Iterable[str]`` method.
    name
        The class name (default ``Conform<Spec>``).

    Examples
    --------
    In a test module::

        TestLight = conformance_machine(spec, TrafficLightController).TestCase
        TestLight.settings = settings(max_examples=100, stateful_step_count=20)

    Once a failure is found, hypothesis's ``explain`` phase replays it many times to say
    which steps matter; leave ``Phase.explain`` out of ``phases`` to skip it.
    """
    spec = _check_machine(spec)
    if not callable(factory):
        raise TypeError(f"expected a callable for factory but got factory={factory!r} "
                        f"({type(factory).__name__})")
    track = Configurations(spec)
    enumerable = count_symbols(spec.inputs) <= 1 << _ENUMERATE_INPUTS
    every = _all_symbols(spec.inputs) if enumerable else []

    def react_rule(self: Any, inputs: Symbol, data: st.DataObject) -> None:
        possible: _Possible = self.possible
        x = inputs
        if not track.moves(possible, x).reacts:
            if not enumerable:
                assume(False)
            # Only when the specification cannot react to the drawn symbol: one of those
            # it can react to (drawn second, so that shrinking prefers the first).
            choices = [y for y in every if track.moves(possible, y).reacts]
            if not choices:
                return  # the specification has no reaction left to compare with
            x = data.draw(st.sampled_from(choices), label="inputs the specification takes")
        check_symbol(spec, x)
        got = frozenset(self.impl.react(x))
        self.history.append((x, got))
        nxt, allowed = _step(track, possible, x, got)
        if not nxt:
            raise ConformanceFailure(spec, factory, [a for a, _b in self.history],
                                     _explain(spec, self.history, possible, allowed))
        self.possible = nxt

    def init(self: Any) -> None:
        RuleBasedStateMachine.__init__(self)
        self.impl = factory()
        self.possible = track.start
        self.history = []

    # One boolean per signal: each shrinks to absent on its own.
    bits = st.tuples(*(st.booleans() for _ in spec.inputs)).map(
        lambda flags: frozenset(s for s, on in zip(spec.inputs, flags, strict=True) if on))
    namespace = {"__init__": init, "react": rule(inputs=bits, data=st.data())(react_rule),
                 "__doc__": f"Conformance of an implementation to {spec.name}."}
    cls = type(name or f"Conform{spec.name}", (RuleBasedStateMachine,), namespace)
    return cls


def _explain(spec: Machine, history: Sequence[tuple[Symbol, Symbol]],
             possible: _Possible, allowed: set[Symbol]) -> str:
    i = len(history) - 1
    x, got = history[-1]
    states = ", ".join(sorted({s for s, _v in possible}))
    want = " or ".join(sorted(format_symbol(y, spec.outputs) for y in allowed))
    lines = [f"the implementation does not conform to {spec.name}: at step {i}, on input "
             f"{format_symbol(x, spec.inputs)} it output {format_symbol(got, spec.outputs)}, "
             f"but from {states} the specification outputs {want}",
             "behavior so far (step, input, output):"]
    lines += [f"  {k}  {format_symbol(a, spec.inputs)}  {format_symbol(b, spec.outputs)}"
              for k, (a, b) in enumerate(history)]
    return "\n".join(lines)


# Also registered by fsmcheck's hypothesis entry point (fsmcheck/hypothesis_hook.py);
# here too, for a checkout that is on the path but not installed.
st.register_type_strategy(Machine, machines())

__all__ = [
    "INPUT_NAMES",
    "OUTPUT_NAMES",
    "ConformanceFailure",
    "Implementation",
    "conformance_machine",
    "input_sequences",
    "machines",
    "minimal_inputs",
    "symbols",
    "traces",
]
