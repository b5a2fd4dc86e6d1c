"""Systems built from members: the reaction order and the feedback cycles, found with
the graph algorithms of :mod:`fsmcheck.compile.graph`."""

from __future__ import annotations

from ..compile.graph import find_cycles, topological_order
from ..errors import Span
from ..model.system import Member, System, composition_problems, dependencies, describe_cycle


def feedback_cycles(members: tuple[Member, ...], asynchronous: bool = False) -> list[str]:
    """Every cycle of instantaneous dependencies, named (empty for a cascade)."""
    deps = dependencies(members, asynchronous)
    cycles = find_cycles(list(range(len(members))), [(a, b) for a, b, _s in deps])
    return [describe_cycle(members, [int(i) for i in c], deps)  # type: ignore[call-overload]
            for c in cycles]


def make_system(name: str, members: tuple[Member, ...], hidden: frozenset[str] = frozenset(),
                asynchronous: bool = False, span: Span | None = None) -> System:
    """A :class:`System` with its reaction order computed.

    Raises
    ------
    ValueError
        When :func:`composition_problems` finds a problem.
    """
    problems = composition_problems(members, hidden, asynchronous)
    if problems:
        raise ValueError(problems[0][0])
    deps = dependencies(members, asynchronous)
    order = topological_order(list(range(len(members))), [(a, b) for a, b, _s in deps])
    return System(name, members, hidden, asynchronous,
                  tuple(int(i) for i in order), span,  # type: ignore[call-overload]
                  tuple(feedback_cycles(members, asynchronous)))
