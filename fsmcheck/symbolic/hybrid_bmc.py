"""``check always|never COND up to K jumps`` on a constant-rate hybrid automaton.

Bounded model checking over linear real arithmetic (:mod:`fsmcheck.compile.z3hybrid`):
for k = 0, 1, ..., K the question is whether an instant of the k-th mode visit that the
run reaches violates the property. A violation is a timed trace (mode, entry time and
values of each visit, and the instant of the violation) that is replayed by the exact
simulator before it is reported. A property that no visit up to K violates "holds up to
K jumps": nothing is said about the run after its K-th jump, unless the run has fewer
jumps than that (then every instant of it was examined).

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.model.hybrid import Affine, Compare
>>> tanks = load_file("specs/water_tanks.fsm").hybrids["WaterTanks"]
>>> check_bounded_invariant(tanks, Compare(Affine.variable("x1"), ">="), 4).message
'holds up to 4 jumps (up to t = 3.75; input signals absent)'
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from ..compile import z3hybrid as Z
from ..hybrid.simulate import condition_times, simulate, time_text
from ..model.hybrid import Condition, HybridAutomaton, Not, holds
from ..results import CheckResult


@dataclass(frozen=True, slots=True)
class TimedStep:
    """One mode visit of a timed trace: the mode, when it was entered, the values then."""

    mode: str
    time: Fraction
    values: tuple[Fraction, ...]


@dataclass(frozen=True, slots=True)
class TimedTrace:
    """The visits up to the violation, and the violation's instant and values."""

    steps: tuple[TimedStep, ...]
    time: Fraction
    values: tuple[Fraction, ...]
    just_after: Fraction | None = None  # violated on an open interval from this instant


def check_bounded_invariant(a: HybridAutomaton, cond: Condition, jumps: int,
                            never: bool = False) -> CheckResult:
    """Whether ``cond`` holds (``never``: never holds) at every instant of the run's
    first ``jumps`` jumps and the visit after the last."""
    bad = cond if never else Not(cond)
    last_time: Fraction | None = None
    u = Z.unroll(a)
    for k in range(jumps + 1):
        if k:
            Z.extend(u)
        reachable, model = Z.check(u.solver, True)
        if reachable == "unsat":  # the run makes fewer than k jumps: all of it was seen
            return CheckResult("holds", f"holds: the run makes only {k - 1} jumps, and every "
                                        "instant of it was examined (input signals absent)")
        if reachable != "sat":
            return CheckResult("unknown", f"z3 could not decide the run's {k}th jump")
        last_time = sum((Z.fraction(model, d) for d in u.dwells[:k]), Fraction(0))
        constraint, tau = Z.violation(u, k, bad)
        status, model = Z.check(u.solver, constraint)
        if status == "sat":
            trace = _earliest(a, _trace(a, u, model, k, tau), bad)
            _replay(a, trace, bad)
            when = (f"at t = {time_text(trace.time, True)}" if trace.just_after is None else
                    f"from just after t = {time_text(trace.just_after, True)}")
            return CheckResult("fails", f"violated {when} after {k} jumps",
                               details=tuple(trace_lines(a, trace)))
        if status != "unsat":
            return CheckResult("unknown", f"z3 could not decide visit {k}: {status}")
    upto = "" if last_time is None else f"up to t = {time_text(last_time, True)}; "
    return CheckResult("holds", f"holds up to {jumps} jumps ({upto}input signals absent)")


def _trace(a: HybridAutomaton, u: Z.Unrolling, model: object, k: int, tau: object
           ) -> TimedTrace:
    steps = []
    t = Fraction(0)
    for i in range(k + 1):
        mode = a.modes[Z.mode_index(model, u.modes[i])].name
        values = tuple(Z.fraction(model, u.entries[i][v]) for v in a.variables)
        steps.append(TimedStep(mode, t, values))
        if i < k:
            t += Z.fraction(model, u.dwells[i])
    s = Z.fraction(model, tau)
    last = a.mode(steps[-1].mode)
    at = tuple(x + last.rate(v).const * s
               for v, x in zip(a.variables, steps[-1].values, strict=True))
    return TimedTrace(tuple(steps), t + s, at)


def _earliest(a: HybridAutomaton, trace: TimedTrace, bad: Condition) -> TimedTrace:
    """The same trace with its violation moved to the first instant of the last visit at
    which ``bad`` holds, if there is a first one (exactly, along the visit's straight
    line); otherwise as z3 found it."""
    last = trace.steps[-1]
    mode = a.mode(last.mode)
    start = dict(zip(a.variables, last.values, strict=True))
    slope = {v: mode.rate(v).const for v in a.variables}
    where = condition_times(bad, start, slope)
    first = where.first(Fraction(0))
    found = trace.time - last.time
    if first is None or first[0] > found:
        return trace
    s, just_after = first[0], None
    if not first[1]:
        # violated on an open interval from s on: show the point halfway to z3's instant
        # (or to the interval's end), which the run reaches since z3's instant is reached
        end = where.parts[0].hi
        just_after = last.time + s
        s = (s + (found if end is None else min(found, end))) / 2
    values = tuple(start[v] + slope[v] * s for v in a.variables)
    return TimedTrace(trace.steps, last.time + s, values, just_after)


def _replay(a: HybridAutomaton, trace: TimedTrace, bad: Condition) -> None:
    """Check that the simulator makes the same visits and reaches the violation.

    Raises
    ------
    AssertionError
        When it does not: fsmcheck never reports a trace its simulator rejects.
    """
    k = len(trace.steps) - 1
    run = simulate(a, trace.time, max_jumps=k + 1)
    problem = None
    if len(run.segments) <= k:
        problem = f"the simulation has only {len(run.segments)} visits"
    else:
        for step, seg in zip(trace.steps, run.segments, strict=False):
            if (step.mode, step.time, step.values) != (seg.mode, seg.start, seg.entry):
                problem = f"visit of {step.mode} at t = {step.time} differs"
                break
        seg = run.segments[k]
        s = trace.time - seg.start
        mode = a.mode(seg.mode)
        at = tuple(x + mode.rate(v).const * s
                   for v, x in zip(a.variables, seg.entry, strict=True))
        if problem is None and (seg.end < trace.time or at != trace.values or
                                not holds(bad, dict(zip(a.variables, at, strict=True)))):
            problem = "the simulated run does not violate the property there"
    if problem is not None:
        raise AssertionError(f"internal error: a timed counterexample of {a.name} does not "
                             f"replay through the simulator: {problem}")


def trace_lines(a: HybridAutomaton, trace: TimedTrace) -> list[str]:
    """The timed trace as lines: each visit's mode, entry time and values, then the
    violation."""
    def vals(values: tuple[Fraction, ...]) -> str:
        return ", ".join(f"{v} = {time_text(x, True)}"
                         for v, x in zip(a.variables, values, strict=True))

    lines = ["timed trace (replayed by the simulator):"]
    for i, step in enumerate(trace.steps):
        how = "initial" if i == 0 else "enters"
        lines.append(f"  t = {time_text(step.time, True)}: {how} {step.mode} with "
                     f"{vals(step.values)}")
    lines.append(f"  t = {time_text(trace.time, True)}: in {trace.steps[-1].mode}, "
                 f"{vals(trace.values)}: the property is violated")
    if trace.just_after is not None:
        lines.append(f"  (it holds until t = {time_text(trace.just_after, True)} and is "
                     "violated at every instant just after)")
    return lines
