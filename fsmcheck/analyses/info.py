"""What ``fsmcheck info`` reports: signals, states, the reachable part and its diameter."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..engine.model import StateSpace
from ..engine.search import Limits, current_limits, explore
from ..model.machine import Machine
from ..model.system import System
from ..model.trace import state_json
from .statespace import Subject


@dataclass(frozen=True, slots=True)
class Info:
    """The size of a machine or system and of its reachable state space.

    ``states`` counts declared modes (for a system, the product of its members');
    ``reachable`` counts reachable states (modes with valuations; system states);
    ``transitions`` the reachable (state, input cube, successor) edges explored;
    ``diameter`` the largest distance, in reactions, from an initial state to a
    reachable state. ``complete`` is False when a limit stopped the exploration.
    """

    name: str
    kind: str  # "machine" or "system"
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    hidden: tuple[str, ...]
    members: tuple[tuple[str, str], ...]  # (member, machine) for a system
    variables: tuple[str, ...]
    states: int
    valuations: int
    initial: tuple[str, ...]
    reachable: int
    transitions: int
    diameter: int
    violations: int
    complete: bool
    limit: str | None
    seconds: float
    engine: str = ""  # how the engine expanded states: "per-state" or "vector (numpy ...)"
    memory: int = 0  # bytes of the search's visited set, states and parent links
    parallel: dict[str, Any] | None = None  # a partitioned search's workers and exchange
    bdd: dict[str, Any] | None = None  # ``--engine bdd``: the manager's figures

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "name": self.name, "kind": self.kind, "inputs": list(self.inputs),
            "outputs": list(self.outputs), "states": self.states,
            "initial": [state_json(s) for s in self.initial],
            "reachable": self.reachable, "transitions": self.transitions,
            "diameter": self.diameter, "variables": list(self.variables),
            "valuations": self.valuations, "range_violations": self.violations,
            "complete": self.complete, "engine": self.engine, "memory": self.memory,
        }
        if self.kind == "system":
            out["members"] = {m: machine for m, machine in self.members}
            out["hidden"] = list(self.hidden)
        if self.limit is not None:
            out["limit"] = self.limit
        if self.parallel is not None:
            out["parallel"] = self.parallel
        if self.bdd is not None:
            out["bdd"] = self.bdd
        return out


def describe(subject: Subject, limits: Limits | None = None) -> Info:
    """Explore ``subject`` completely (or up to the limits) and summarise it.

    Examples
    --------
    >>> from fsmcheck.lang.loader import load_file
    >>> i = describe(load_file("specs/intersection.fsm").systems["Intersection"])
    >>> i.states, i.reachable, i.diameter
    (24, 16, 15)
    """
    space = StateSpace(subject)
    search = explore(space, limits or current_limits(), stop_on_violation=False,
                     partitioned=True)
    return Info(**declared(subject, space), reachable=search.count,
                transitions=search.transitions, diameter=search.depth,
                violations=search.violations, complete=search.complete, limit=search.limit,
                seconds=search.seconds, engine=search.engine, memory=search.memory,
                parallel=search.parallel)


def declared(subject: Subject, space: StateSpace | None = None) -> dict[str, Any]:
    """The fields of :class:`Info` that no exploration needs: names, signals, declared
    states and valuations, the initial states."""
    space = space or StateSpace(subject)
    modes = 1
    valuations = 1
    for c in space.components:
        modes *= len(c.modes)
        valuations *= c.valuations
    initial = tuple(space.show(code)[0] for code in space.initial())
    if isinstance(subject, System):
        members = tuple((m.name, m.machine.name) for m in subject.members)
        hidden = tuple(sorted(subject.hidden))
        kind = "system"
        variables = tuple(f"{m.name}.{v.name}" for m in subject.members
                          for v in m.machine.variables)
    else:
        assert isinstance(subject, Machine)
        members, hidden, kind = (), (), "machine"
        variables = tuple(v.name for v in subject.variables)
    return {"name": subject.name, "kind": kind, "inputs": subject.inputs,
            "outputs": subject.outputs, "hidden": hidden, "members": members,
            "variables": variables, "states": modes, "valuations": valuations,
            "initial": initial}
