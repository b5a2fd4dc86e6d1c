"""Runs of a hybrid automaton with exact event times.

Semantics (urgent, as HyVisual's modal models): in a mode the variables follow the
mode's flow; the first instant at which a leaving transition's guard holds, that
transition is taken (the first written, if several hold at that instant), its resets
give the variables their new values and its outputs are present at that instant. The
mode's invariant must hold while the automaton stays; if it stops holding and no
transition is enabled, the run is blocked there. With ``regularize EPS`` a mode is left
no sooner than EPS after it was entered, and its invariant is required only from then
on (the temporal regularisation: ``inv ∨ c <= EPS`` with a clock ``c``).

Constant-rate flows are solved in closed form: every event time is an exact rational.
Linear flows (``x' = A x + b``) are integrated by SciPy's ``solve_ivp`` (DOP853, tight
tolerances) with event location on every comparison of the guards and the invariant;
no fixed step is ever used. A run stops at a bound of time or of jumps, when it is
blocked, or when a guard's first instant does not exist (``x < 0`` holds only *after*
x reaches 0), and says which.
"""

from __future__ import annotations

import decimal
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Literal

from ..model.hybrid import (
    AllOf,
    AnyOf,
    Compare,
    Condition,
    HybridAutomaton,
    Jump,
    Mode,
    Not,
    Present,
    Truth,
    compare,
    comparisons,
    number_text,
)
from .timeset import Interval, TimeSet

Stop = Literal["time", "jumps", "blocked", "no first instant", "instant loop"]
InputEvents = Sequence[tuple[Fraction, frozenset[str]]]

# solve_ivp's tolerances for linear flows, and how close to 0 a comparison counts as 0
# at a located event (relative to the size of the state).
RTOL, ATOL = 1e-10, 1e-12
EVENT_TOL = 1e-9


@dataclass(frozen=True, slots=True)
class Segment:
    """The automaton in ``mode`` from ``start`` (values ``entry``) to ``end`` (values
    ``exit``), left by ``jump`` (None for the last segment). ``samples`` are points
    ``(t, values)`` inside, for plotting flows that are not straight lines."""

    mode: str
    start: Fraction
    end: Fraction
    entry: tuple[Fraction, ...]
    exit: tuple[Fraction, ...]
    jump: Jump | None = None
    samples: tuple[tuple[float, tuple[float, ...]], ...] = ()

    @property
    def dwell(self) -> Fraction:
        return self.end - self.start


@dataclass(frozen=True, slots=True)
class HybridRun:
    """A run: its segments (each mode visit), why it stopped, and whether its numbers are
    exact (closed form) or from the ODE solver."""

    automaton: HybridAutomaton
    segments: tuple[Segment, ...]
    stop: Stop
    reason: str
    exact: bool
    inputs: tuple[tuple[Fraction, frozenset[str]], ...] = field(default=())

    @property
    def jumps(self) -> int:
        return sum(s.jump is not None for s in self.segments)

    @property
    def end(self) -> Fraction:
        return self.segments[-1].end

    def dwell_times(self) -> list[Fraction]:
        """How long each mode visit that ended in a jump lasted."""
        return [s.dwell for s in self.segments if s.jump is not None]


def time_text(t: Fraction, exact: bool) -> str:
    """An instant or a value: exact rationals as written (``3.75``, ``1/3``), numerical
    ones to 12 significant digits."""
    if exact:
        text = number_text(t)
        if len(text) <= 24:
            return text
        with decimal.localcontext() as ctx:
            ctx.prec = 22
            ctx.rounding = decimal.ROUND_DOWN  # 4 - 2^-1000 is not written "4.000"
            return str(decimal.Decimal(t.numerator) / decimal.Decimal(t.denominator)) + "…"
    return f"{float(t):.12g}"


def simulate(automaton: HybridAutomaton, until: Fraction, max_jumps: int = 1000,
             inputs: InputEvents = ()) -> HybridRun:
    """The run of ``automaton`` from its initial state up to time ``until`` or
    ``max_jumps`` jumps, whichever comes first. ``inputs`` are the instants at which
    input signals are present (absent at every other instant)."""
    events = tuple(sorted((Fraction(t), frozenset(s)) for t, s in inputs))
    exact = automaton.constant_rate
    mode = automaton.mode(automaton.initial_mode)
    t = Fraction(0)
    values = automaton.initial_values
    segments: list[Segment] = []
    step = _closed_form if exact else _numerical
    at_this_instant: set[tuple[str, tuple[Fraction, ...]]] = set()
    while True:
        outcome = step(automaton, mode, t, values, until, events)
        segments.append(outcome.segment)
        if outcome.stop is not None:
            return HybridRun(automaton, tuple(segments), outcome.stop, outcome.reason,
                             exact, events)
        jump = outcome.segment.jump
        assert jump is not None
        t = outcome.segment.end
        values = _reset(automaton, jump, outcome.segment.exit)
        mode = automaton.mode(jump.target)
        if outcome.segment.dwell > 0:
            at_this_instant.clear()
        if (mode.name, values) in at_this_instant:  # deterministic: it would go on forever
            segments.append(Segment(mode.name, t, t, values, values))
            return HybridRun(automaton, tuple(segments), "instant loop",
                             f"stopped at t = {time_text(t, exact)}: the jumps at this "
                             f"instant come back to {mode.name} with the same values, and "
                             "would go round without time passing forever", exact, events)
        at_this_instant.add((mode.name, values))
        if len(segments) >= max_jumps:
            segments.append(Segment(mode.name, t, t, values, values))
            return HybridRun(automaton, tuple(segments), "jumps",
                             f"stopped after {max_jumps} jumps at t = "
                             f"{time_text(t, exact)}", exact, events)


def _reset(a: HybridAutomaton, jump: Jump, values: tuple[Fraction, ...]) -> tuple[Fraction, ...]:
    after = jump.reset(dict(zip(a.variables, values, strict=True)))
    return tuple(after[v] for v in a.variables)


@dataclass(frozen=True, slots=True)
class _Outcome:
    segment: Segment
    stop: Stop | None = None
    reason: str = ""


def _blocked(a: HybridAutomaton, mode: Mode, at: Fraction, exact: bool) -> str:
    return (f"blocked at t = {time_text(at, exact)}: the invariant "
            f"{mode.invariant_text or 'true'} of mode {mode.name} stops holding and no "
            "transition is enabled")


# -- constant rates: closed form -------------------------------------------------------


def condition_times(c: Condition, start: Mapping[str, Fraction],
                    slope: Mapping[str, Fraction],
                    present: Mapping[str, list[Fraction]] | None = None) -> TimeSet:
    """The instants ``s >= 0`` at which ``c`` holds along ``x(s) = start + slope·s``;
    ``present`` gives, per input signal, the instants at which it is present."""
    if isinstance(c, Compare):
        return TimeSet.where(c.lhs.value(start), c.lhs.value(slope) - c.lhs.const, c.op)
    if isinstance(c, Present):
        return TimeSet.points((present or {}).get(c.name, []))
    if isinstance(c, Truth):
        return TimeSet.everything() if c.value else TimeSet.nothing()
    if isinstance(c, Not):
        return condition_times(c.arg, start, slope, present).complement()
    sets = [condition_times(x, start, slope, present) for x in c.args]
    out = sets[0] if sets else TimeSet.everything() if isinstance(c, AllOf) \
        else TimeSet.nothing()
    for other in sets[1:]:
        out = out.intersect(other) if isinstance(c, AllOf) else out.union(other)
    return out



def _closed_form(a: HybridAutomaton, mode: Mode, t0: Fraction, x0: tuple[Fraction, ...],
                 until: Fraction, events: InputEvents) -> _Outcome:
    rates = tuple(mode.rate(v).const for v in a.variables)
    env0 = dict(zip(a.variables, x0, strict=True))
    slope = dict(zip(a.variables, rates, strict=True))
    present = {s: [t - t0 for t, sig in events if s in sig and t >= t0] for s in a.inputs}

    def at(s: Fraction) -> tuple[Fraction, ...]:
        return tuple(x + r * s for x, r in zip(x0, rates, strict=True))

    def times(c: Condition) -> TimeSet:
        return condition_times(c, env0, slope, present)

    earliest = a.min_dwell or Fraction(0)
    invariant = times(mode.invariant)
    if a.min_dwell is not None:
        invariant = invariant.union(TimeSet((Interval(Fraction(0), True, a.min_dwell, True),)))
    stay = invariant.holds_until()
    best: tuple[Fraction, bool, Jump] | None = None
    for jump in a.leaving(mode.name):
        first = times(jump.guard).first(earliest)
        if first is not None and (best is None or first[0] < best[0]):
            best = (first[0], first[1], jump)
    if stay is not None and stay < 0:
        seg = Segment(mode.name, t0, t0, x0, x0)
        return _Outcome(seg, "blocked", _blocked(a, mode, t0, True))
    horizon = until - t0
    if best is not None and best[0] <= horizon and (stay is None or best[0] <= stay):
        s, attained, jump = best
        if not attained:
            seg = Segment(mode.name, t0, t0 + s, x0, at(s))
            return _Outcome(seg, "no first instant",
                            f"stopped at t = {number_text(t0 + s)}: the guard of line "
                            f"{jump.line} ({jump.text}) holds only after this instant, "
                            "never at a first one (write '<=' or '>=' to switch at the "
                            "threshold)")
        return _Outcome(Segment(mode.name, t0, t0 + s, x0, at(s), jump))
    if stay is not None and stay < horizon:
        seg = Segment(mode.name, t0, t0 + stay, x0, at(stay))
        return _Outcome(seg, "blocked", _blocked(a, mode, t0 + stay, True))
    seg = Segment(mode.name, t0, until, x0, at(horizon))
    return _Outcome(seg, "time", f"reached the time bound t = {number_text(until)}")


# -- linear flows: solve_ivp with event location ---------------------------------------


def _numerical(a: HybridAutomaton, mode: Mode, t0: Fraction, x0: tuple[Fraction, ...],
               until: Fraction, events: InputEvents) -> _Outcome:
    import numpy as np
    from scipy.integrate import solve_ivp

    names = a.variables
    matrix = np.array([[float(mode.rate(v).coeff(w)) for w in names] for v in names])
    offset = np.array([float(mode.rate(v).const) for v in names])

    def rhs(_t: float, y: Any) -> Any:
        return matrix @ y + offset

    def env(y: Any) -> dict[str, float]:
        return {v: float(y[i]) for i, v in enumerate(names)}

    def value_of(c: Compare, y: Any) -> float:
        return c.lhs.fvalue(env(y))

    scale = 1.0 + float(max((abs(x) for x in x0), default=Fraction(0)))

    def holds_near(c: Condition, y: Any, present: frozenset[str]) -> bool:
        """``c`` at ``y``, with a comparison within the solver's error of 0 read as 0."""
        if isinstance(c, Compare):
            v = value_of(c, y)
            return compare(0.0 if abs(v) <= EVENT_TOL * scale else v, c.op)
        if isinstance(c, Present):
            return c.name in present
        if isinstance(c, Truth):
            return c.value
        if isinstance(c, Not):
            return not holds_near(c.arg, y, present)
        if isinstance(c, AllOf):
            return all(holds_near(x, y, present) for x in c.args)
        assert isinstance(c, AnyOf)
        return any(holds_near(x, y, present) for x in c.args)

    jumps = a.leaving(mode.name)
    atoms = [c for j in jumps for c in comparisons(j.guard)] + comparisons(mode.invariant)
    dwell_min = float(a.min_dwell or 0)
    start, y = float(t0), np.array([float(x) for x in x0])
    t_end = float(until)
    samples: list[tuple[float, tuple[float, ...]]] = [(start, tuple(y))]

    def finish(at: float, y_at: Any, jump: Jump | None, stop: Stop | None = None,
               reason: str = "") -> _Outcome:
        samples.append((at, tuple(float(v) for v in y_at)))
        exit_values = tuple(Fraction(float(v)) for v in y_at)
        seg = Segment(mode.name, t0, Fraction(at), x0, exit_values, jump, tuple(samples))
        return _Outcome(seg, stop, reason)

    def present_at(t: float) -> frozenset[str]:
        return frozenset(s for te, sig in events if abs(float(te) - t) <= 1e-12 for s in sig)

    def enabled(t: float, y_at: Any) -> Jump | None:
        if t - start < dwell_min - 1e-12:
            return None
        return next((j for j in jumps if holds_near(j.guard, y_at, present_at(t))), None)

    def invariant_ok(t: float, y_at: Any) -> bool:
        return t - start <= dwell_min + 1e-12 or holds_near(mode.invariant, y_at,
                                                           frozenset())

    if not invariant_ok(start, y):
        return finish(start, y, None, "blocked", _blocked(a, mode, t0, False))
    t, window = start, 1.0
    if dwell_min > 0:  # no guard counts before the minimum dwell time
        sol = solve_ivp(rhs, (t, min(start + dwell_min, t_end)), y, method="DOP853",
                        rtol=RTOL, atol=ATOL, dense_output=True)
        samples.extend(_dense(sol, t, float(sol.t[-1])))
        t, y = float(sol.t[-1]), sol.y[:, -1]
    jump = enabled(t, y)
    if jump is not None:
        return finish(t, y, jump)
    while t < t_end:
        stop = min(t_end, t + window)
        funcs = [_event(c, names) for c in atoms]
        sol = solve_ivp(rhs, (t, stop), y, method="DOP853", rtol=RTOL, atol=ATOL,
                        dense_output=True, events=funcs or None)
        found = sorted({float(te) for group in (sol.t_events or []) for te in group
                        if te > t} | {float(te) for te, _ in events if t < te <= stop})
        for te in found:
            y_e = sol.sol(te)
            jump = enabled(te, y_e)
            if jump is not None:
                samples.extend(_dense(sol, t, te))
                return finish(te, y_e, jump)
            after = sol.sol(min(stop, te + 1e-7 * (1 + abs(te))))
            if not invariant_ok(te, y_e) or not invariant_ok(te + 1e-7, after):
                samples.extend(_dense(sol, t, te))
                return finish(te, y_e, None, "blocked",
                              _blocked(a, mode, Fraction(te), False))
        samples.extend(_dense(sol, t, stop))
        t, y = stop, sol.y[:, -1]
        # an event exactly at the window's end is not a sign change inside it
        jump = enabled(t, y)
        if jump is not None:
            return finish(t, y, jump)
        if not invariant_ok(t, y):
            return finish(t, y, None, "blocked", _blocked(a, mode, Fraction(t), False))
        window *= 2
    return finish(t_end, y, None, "time", f"reached the time bound t = {number_text(until)}")


def _event(c: Compare, names: tuple[str, ...]) -> Any:
    coeffs = [float(c.lhs.coeff(v)) for v in names]
    const = float(c.lhs.const)

    def g(_t: float, y: Any) -> float:
        return const + sum(k * float(y[i]) for i, k in enumerate(coeffs))

    return g


def _dense(sol: Any, lo: float, hi: float, points: int = 24) -> list[tuple[float, tuple[float,
                                                                                     ...]]]:
    if hi <= lo:
        return []
    out = []
    for i in range(1, points):
        t = lo + (hi - lo) * i / points
        out.append((t, tuple(float(v) for v in sol.sol(t))))
    return out
