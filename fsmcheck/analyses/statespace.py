"""What analyses share when they use the state-space engine: the subject of a check,
traces written out from a search, replay through the simulator, and summaries."""

from __future__ import annotations

import itertools

from ..engine.limits import Limits, format_size, limit_text
from ..engine.model import Edge, StateSpace
from ..engine.search import Search
from ..lang.loader import Spec
from ..model.machine import Machine
from ..model.system import System
from ..model.trace import Blocked, Step, Trace
from ..results import CheckResult
from .simulate import is_trace
from .system_replay import is_system_trace

Subject = Machine | System


def subject_of(spec: Spec, name: str) -> Subject:
    """The system called ``name``, or else the machine."""
    if name in spec.systems:
        return spec.systems[name]
    return spec.machine(name)


def subject_name(subject: Subject) -> str:
    return subject.name


def state_map(space: StateSpace, code: int) -> dict[str | None, str]:
    """Current state by member, as :func:`fsmcheck.model.expr.value_of` reads it."""
    modes = [c.decode(x)[0] for c, x in zip(space.components, space.unpack(code),
                                             strict=True)]
    out: dict[str | None, str] = {}

    def add(path: str, mode: str) -> None:
        out[path] = mode
        for sub, part in getattr(mode, "parts", ()):  # a member that is itself a system
            add(f"{path}.{sub}", part)

    for name, mode in zip(space.names, modes, strict=True):
        add(name, mode)
    if space.system is None:
        out[None] = modes[0]
    return out


def env_of(space: StateSpace, code: int) -> dict[str, int | bool]:
    return dict(space.show(code)[1])


def step_of(space: StateSpace, code: int, e: Edge) -> Step:
    state, vals = space.show(code)
    line = None
    if space.system is None and e.choice[0] is not None:
        line = e.choice[0].transition.line or None
    return Step(state, space.symbol(e.value & e.care & space.input_mask),
                space.symbol(e.outputs & space.visible_mask), vals, line)


def trace_to(search: Search, i: int, last: Edge | None = None) -> Trace:
    """The shortest trace found to state number ``i`` (then the reaction ``last``)."""
    space = search.space
    path = search.path(i)
    steps = [step_of(space, search.states[a], search.edge_between(a, b))
             for a, b in itertools.pairwise(path)]
    end = search.states[i]
    if last is None:
        final, final_vals = space.show(end)
        return Trace(tuple(steps), final, final_vals)
    step = step_of(space, end, last)
    if last.target is None:
        return Trace(tuple(steps), step.state, step.vars, None,
                     Blocked(len(steps), step.state, step.input, last.violation or ""))
    final, final_vals = space.show(last.target)
    return Trace((*steps, step), final, final_vals)


def replayed(subject: Subject, trace: Trace) -> Trace:
    """``trace``, after checking that the simulator reproduces it.

    Raises
    ------
    AssertionError
        When it does not: fsmcheck never reports a trace its simulator rejects.
    """
    if isinstance(subject, System):
        reason = is_system_trace(subject, trace)
    else:
        reason = is_trace(subject, trace)
        if reason is None and trace.blocked is not None:
            reason = _check_violation(subject, trace)
    if reason is not None:
        raise AssertionError(f"internal error: a counterexample of {subject.name} does not "
                             f"replay through the simulator: {reason}")
    return trace


def _check_violation(machine: Machine, trace: Trace) -> str | None:
    from .simulate import reactions

    assert trace.blocked is not None
    rs = reactions(machine, trace.final, trace.blocked.input, trace.final_vars)
    if not any(r.violation for r in rs):
        return "the last reaction does not leave a variable's range"
    return None


def explored(search: Search) -> str:
    """``192 states, 1,024 reactions, depth 15``."""
    return (f"{search.count:,} states, {search.transitions:,} reactions, "
            f"depth {search.depth}")


def stopped(search: Search) -> str:
    """Why a search stopped before it was complete, and what it had explored:
    ``stopped at the time limit (--timeout) after 1,024 states, 2,048 reactions, depth 9,
    in 1.00 s``."""
    limits = search.budget.limits if search.budget is not None else Limits()
    out = f"stopped at {limit_text(search.limit, limits)} after {explored(search)}"
    if search.limit == "timeout":
        out += f", in {search.seconds:.2f} s"
    elif search.limit == "max-memory":
        out += f", {format_size(search.resident)} resident"
    return out


def workers_of(search: Search) -> dict[str, object] | None:
    """A partitioned search's statistics (its workers' memory, the bytes they exchanged
    per level), for the JSON of any verdict; None for the single search."""
    return search.statistics() if search.parallel is not None else None


def unknown(search: Search, message: str) -> CheckResult:
    """The inconclusive verdict of a search a limit stopped, with its statistics."""
    return CheckResult("unknown", message, statistics=search.statistics())
