"""Reactions, runs and traces: the seed's update and possibleUpdates, executed.

This is the plain simulator every counterexample is replayed through. What a reaction
is (enabled transitions, ``else``, stuttering, assignments, range violations) is
defined once, in :mod:`fsmcheck.engine.component`, which the engine explores with too:
:func:`reactions` is its answer for one state and one input symbol.

Examples
--------
>>> from fsmcheck.lang.loader import load_text
>>> m = load_text('''machine T {
...   input go
...   output on
...   initial idle
...   idle -> busy when go / on
...   idle -> idle else
...   busy -> idle
... }''').machine("T")
>>> update(m, "idle", frozenset({"go"}))
('busy', frozenset({'on'}))
>>> run(m, [frozenset({"go"}), frozenset()]).seed_notation()
'({go}, idle, {on}), (absent, busy, absent)'
"""

from __future__ import annotations

import random
from collections.abc import Iterator, Sequence

from ..engine.component import Reaction, reactions
from ..errors import Diagnostic, FsmUsageError, did_you_mean
from ..model.machine import Machine, Symbol
from ..model.signals import conflict, signal_of, symbol_text
from ..model.trace import Blocked, Step, Trace, Valuation, format_symbol


class NondeterministicRunError(Exception):
    """``run`` met a reaction with several possible updates, or several initial states.

    ``reactions`` is empty and ``initial`` lists the states when the choice is the
    initial state.
    """

    def __init__(self, step: int, state: str, symbol: Symbol, reactions: Sequence[Reaction],
                 initial: Sequence[str] = (), order: Sequence[str] | None = None):
        self.step, self.state, self.symbol, self.reactions = step, state, symbol, reactions
        self.initial = tuple(initial)
        if self.initial:
            message = (f"it has {len(self.initial)} initial states "
                       f"({', '.join(self.initial)})")
        else:
            lines = [str(r.transition.line) for r in reactions if r.transition is not None]
            joined = lines[0] if len(lines) == 1 else ", ".join(lines[:-1]) + " and " + lines[-1]
            message = (f"at step {step}, update({state}, {format_symbol(symbol, order)}) has "
                       f"{len(reactions)} possible updates (lines {joined})")
        super().__init__(message)


def check_symbol(machine: Machine, symbol: Symbol) -> None:
    """Reject an input symbol naming signals that are not inputs of ``machine``."""
    unknown = sorted(symbol - set(machine.inputs))
    if unknown:
        name = unknown[0]
        hint = did_you_mean(name, machine.inputs)
        if name in machine.outputs:
            hint = f"'{name}' is an output of {machine.name}"
        elif hint is None:
            hint = (f"the inputs of {machine.name} are {', '.join(machine.inputs)}"
                    if machine.inputs else f"{machine.name} has no inputs")
        raise FsmUsageError(Diagnostic(f"'{name}' is not an input of {machine.name}", None,
                                       hint))
    clash = conflict(symbol)
    if clash is not None:  # not an input symbol: an enumerated signal has one value
        raise FsmUsageError(Diagnostic(
            f"{symbol_text(clash[0])} and {symbol_text(clash[1])} give "
            f"'{signal_of(clash[0])}' two values in one reaction"))


def possible_updates(machine: Machine, state: str, symbol: Symbol) -> frozenset[tuple[str, Symbol]]:
    """The seed's possibleUpdates(state, symbol): a set of (next state, output) pairs."""
    return frozenset((r.target, r.output) for r in reactions(machine, state, symbol,
                                                               _initial_valuation(machine)))


def update(machine: Machine, state: str, symbol: Symbol) -> tuple[str, Symbol] | None:
    """The seed's update(state, symbol) of a deterministic reaction; None if none is enabled.

    Raises
    ------
    NondeterministicRunError
        When several transitions are enabled.
    """
    rs = reactions(machine, state, symbol, _initial_valuation(machine))
    if len(rs) > 1:
        raise NondeterministicRunError(0, state, symbol, rs, order=machine.inputs)
    return (rs[0].target, rs[0].output) if rs else None


def _initial_valuation(machine: Machine) -> Valuation:
    return tuple((v.name, v.initial) for v in machine.variables)


def _blocked_reason(machine: Machine, state: str, symbol: Symbol) -> str:
    return (f"no transition of {machine.name} is enabled in state {state} on input "
            f"{format_symbol(symbol)}: the machine is not receptive there")


def run(machine: Machine, inputs: Sequence[Symbol], initial: str | None = None) -> Trace:
    """The trace of a deterministic machine on ``inputs`` (Example 1.10).

    A reaction with no enabled transition blocks the run: the trace ends there with
    ``blocked`` set. Several possible updates raise :class:`NondeterministicRunError`.
    """
    for x in inputs:
        check_symbol(machine, x)
    if initial is None:
        if len(machine.initial) > 1:
            raise NondeterministicRunError(0, machine.initial[0], frozenset(), (),
                                           initial=machine.initial)
        initial = machine.initial[0]
    state, vals = initial, _initial_valuation(machine)
    steps: list[Step] = []
    for i, x in enumerate(inputs):
        rs = reactions(machine, state, x, vals)
        if not rs:
            return Trace(tuple(steps), state, vals, None,
                         Blocked(i, state, x, _blocked_reason(machine, state, x)))
        if len(rs) > 1:
            raise NondeterministicRunError(i, state, x, rs, order=machine.inputs)
        r = rs[0]
        if r.violation:
            return Trace(tuple(steps), state, vals, None, Blocked(i, state, x, r.violation))
        steps.append(Step(state, x, r.output, vals, r.transition.line if r.transition else None))
        state, vals = r.target, r.valuation
    return Trace(tuple(steps), state, vals)


def iter_traces(machine: Machine, inputs: Sequence[Symbol]) -> Iterator[Trace]:
    """Every trace of ``machine`` on ``inputs``, depth first, in transition order.

    Traces that block (no reaction, or an illegal one) are yielded too, ending where they
    block, with ``blocked`` set.
    """
    for x in inputs:
        check_symbol(machine, x)
    n = len(inputs)

    def go(i: int, state: str, vals: Valuation, steps: tuple[Step, ...]) -> Iterator[Trace]:
        if i == n:
            yield Trace(steps, state, vals)
            return
        x = inputs[i]
        rs = reactions(machine, state, x, vals)
        if not rs:
            yield Trace(steps, state, vals, None,
                        Blocked(i, state, x, _blocked_reason(machine, state, x)))
            return
        for r in rs:
            if r.violation:
                yield Trace(steps, state, vals, None, Blocked(i, state, x, r.violation))
                continue
            step = Step(state, x, r.output, vals, r.transition.line if r.transition else None)
            yield from go(i + 1, r.target, r.valuation, (*steps, step))

    for s0 in machine.initial:
        yield from go(0, s0, _initial_valuation(machine), ())


def all_traces(machine: Machine, inputs: Sequence[Symbol],
               max_traces: int = 10_000) -> tuple[list[Trace], bool]:
    """At most ``max_traces`` traces, and whether more exist (truncated)."""
    out: list[Trace] = []
    for t in iter_traces(machine, inputs):
        if len(out) == max_traces:
            return out, True
        out.append(t)
    return out, False


def random_trace(machine: Machine, inputs: Sequence[Symbol], seed: int) -> Trace:
    """One trace, each non-deterministic choice drawn from ``random.Random(seed)``.

    The same seed gives the same trace on every platform.
    """
    for x in inputs:
        check_symbol(machine, x)
    rng = random.Random(seed)
    state = machine.initial[rng.randrange(len(machine.initial))]
    vals = _initial_valuation(machine)
    steps: list[Step] = []
    for i, x in enumerate(inputs):
        rs = reactions(machine, state, x, vals)
        if not rs:
            return Trace(tuple(steps), state, vals, None,
                         Blocked(i, state, x, _blocked_reason(machine, state, x)))
        r = rs[rng.randrange(len(rs))]
        if r.violation:
            return Trace(tuple(steps), state, vals, None, Blocked(i, state, x, r.violation))
        steps.append(Step(state, x, r.output, vals, r.transition.line if r.transition else None))
        state, vals = r.target, r.valuation
    return Trace(tuple(steps), state, vals)


def behaviors(machine: Machine, inputs: Sequence[Symbol]) -> frozenset[tuple[Symbol, ...]]:
    """The output sequences ``y`` such that ``(inputs, y)`` is a behavior (full length only)."""
    return frozenset(t.outputs for t in iter_traces(machine, inputs) if t.blocked is None)


def is_trace(machine: Machine, trace: Trace) -> str | None:
    """Replay ``trace`` through the simulator: None if it is a trace of ``machine``,
    else the reason it is not.

    Every counterexample fsmcheck reports passes through here first.
    """
    if not trace.steps:
        if trace.final not in machine.initial:
            return f"{trace.final} is not an initial state"
        return None
    if trace.steps[0].state not in machine.initial:
        return f"step 0: {trace.steps[0].state} is not an initial state of {machine.name}"
    if dict(trace.steps[0].vars) != dict(_initial_valuation(machine)):
        return "step 0: the variables do not start at their initial values"
    for i, step in enumerate(trace.steps):
        unknown = step.input - set(machine.inputs)
        if unknown:
            return f"step {i}: {sorted(unknown)[0]!r} is not an input"
        clash = conflict(step.input)
        if clash is not None:
            return f"step {i}: {clash[0]!r} and {clash[1]!r} are two values of one signal"
        nxt = trace.steps[i + 1] if i + 1 < len(trace.steps) else None
        target = nxt.state if nxt else trace.final
        target_vals = nxt.vars if nxt else (trace.final_vars or None)
        ok = any(
            r.target == target and r.output == step.output and r.violation is None
            and (target_vals is None or dict(r.valuation) == dict(target_vals))
            for r in reactions(machine, step.state, step.input, step.vars)
        )
        if not ok:
            return (f"step {i}: ({target}, {format_symbol(step.output)}) is not a possible "
                    f"update of ({step.state}, {format_symbol(step.input)})")
    return None


__all__ = [
    "NondeterministicRunError",
    "Reaction",
    "all_traces",
    "behaviors",
    "check_symbol",
    "is_trace",
    "iter_traces",
    "possible_updates",
    "random_trace",
    "reactions",
    "run",
    "update",
]
