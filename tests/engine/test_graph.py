"""The reaction graph in arrays against the per-state reactions it lists.

For every state of a complete search, the entries ``first[i]:first[i+1]`` must be that
state's :meth:`StateSpace.edges`, in order (target state number, inputs present, signals
emitted), with observed inputs split, on random systems (synchronous and interleaving,
with variables and range violations), whichever way the arrays were built (frontier
chunks of any size, or state by state); the matrices hold exactly the kept reactions.
"""

from __future__ import annotations

from unittest import mock

import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from fsmcheck.engine import graph as G
from fsmcheck.engine import vector
from fsmcheck.engine.limits import Budget, LimitReached, Limits
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import Search, explore
from fsmcheck.lang.loader import load_text
from fsmcheck.model.system import System

from ..compose.test_composition_properties import EXTERNAL, systems

PHASES = tuple(p for p in Phase if p != Phase.explain)


def listed(space: StateSpace, search: Search) -> list[list[tuple[int, int, int, int]]]:
    """Per state, its reactions as the engine lists them one by one."""
    return [[(i, -1 if e.target is None else search.index[e.target],
              e.value & e.care & space.input_mask, e.outputs) for e in space.edges(code)]
            for i, code in enumerate(search.states)]


def rows(g: G.ReactionGraph) -> list[list[tuple[int, int, int, int]]]:
    out = []
    for i in range(g.count):
        lo, hi = int(g.first[i]), int(g.first[i + 1])
        out.append([(int(g.source[k]), int(g.target[k]), int(g.inputs[k]),
                     int(g.outputs[k])) for k in range(lo, hi)])
    return out


def built(space: StateSpace, search: Search, how: str, chunk: int,
          limits: Budget | None = None) -> G.ReactionGraph:
    if how == "per state":
        with mock.patch.object(G, "_vector_reason", lambda s: "forced"):
            return G.reaction_graph(space, search, limits)
    dense = (G.DENSE, G.DENSE_MIN) if how == "chunks" else (0, 0)  # or binary search
    with mock.patch.object(vector, "CHUNK", chunk), mock.patch.object(G, "DENSE", dense[0]), \
            mock.patch.object(G, "DENSE_MIN", dense[1]):
        return G.reaction_graph(space, search, limits)


@settings(max_examples=80, deadline=None, phases=PHASES)
@given(systems(), st.sets(st.sampled_from(EXTERNAL)),
       st.sampled_from(["chunks", "chunks, sorted codes", "per state"]),
       st.sampled_from([1, 3, vector.CHUNK]))
def test_the_arrays_are_the_per_state_reactions(system: System, observe: set[str], how: str,
                                                chunk: int) -> None:
    space = StateSpace(system, frozenset(observe))
    search = explore(StateSpace(system), stop_on_violation=False)
    g = built(space, search, how, chunk)
    assert rows(g) == listed(space, search)
    assert g.first[0] == 0 and g.first[-1] == g.size
    for k in range(g.size):  # each entry is the edge it stands for
        i = int(g.source[k])
        assert g.edge(k) == list(space.edges(search.states[i]))[k - int(g.first[i])]
    keep = (g.inputs & 1) == 0
    pairs = {(int(s), int(t)) for s, t, kept in zip(g.source, g.target, keep, strict=True)
             if kept and t >= 0}
    m = g.matrix(keep).tocoo()
    assert set(zip(m.row.tolist(), m.col.tolist(), strict=True)) == pairs
    r = g.matrix(keep, reverse=True, extra=[0]).tocoo()
    assert set(zip(r.row.tolist(), r.col.tolist(), strict=True)) == \
        {(t, s) for s, t in pairs} | {(g.count, 0)}


ENUMERATED = """\
machine Valve {
    input k : {on, off, auto}
    input go
    output open
    initial shut
    shut -> shut when !go
    shut -> wide when go / open
    wide -> shut when k == off
    wide -> wide else / open
}
"""


def test_observed_enumerated_inputs_split_into_valid_symbols() -> None:
    """``shut`` does not read ``k``: observed, its reactions split into k absent or one
    of its three values (never two at once), in the order of the edges."""
    machine = load_text(ENUMERATED, "<valve>").machine("Valve")
    space = StateSpace(machine, frozenset({"k=on", "k=off", "k=auto", "go"}))
    search = explore(StateSpace(machine))
    g = G.reaction_graph(space, search)
    assert rows(g) == listed(space, search)
    assert int(g.first[1]) == 2 * 4  # shut: !go and go, each with 4 values of k


class _Late:
    """The time module for the limits, past every deadline."""

    @staticmethod
    def monotonic() -> float:
        return float("inf")


def test_limits_stop_the_construction() -> None:
    machine = load_text(ENUMERATED, "<valve>").machine("Valve")
    space = StateSpace(machine)
    search = explore(space)
    for how in ("chunks", "per state"):
        budget = Budget(Limits(timeout=60))
        with mock.patch("fsmcheck.engine.limits.time", _Late), \
                pytest.raises(LimitReached) as stopped:
            built(space, search, how, 1, budget)
        assert stopped.value.limit == "timeout"
        with pytest.raises(LimitReached) as stopped:
            built(space, search, how, 1, Budget(Limits(max_memory=1)))
        assert stopped.value.limit == "max-memory" and 1 <= stopped.value.states <= 2
    with pytest.raises(ValueError, match="complete"):
        G.reaction_graph(space, explore(space, Limits(max_states=1)))


def test_the_docstring_examples() -> None:
    import doctest

    result = doctest.testmod(G, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


def test_more_than_62_signals_are_python_ints() -> None:
    """Past 62 signals the bits do not fit an int64: the arrays hold Python ints and the
    reactions are listed state by state, still exactly the edges."""
    from fsmcheck.model import expr as E
    from fsmcheck.model.machine import Machine

    inputs = [f"i{k}" for k in range(64)]
    m = Machine.build("Wide", inputs=inputs, outputs=["o"], initial=["s0"], transitions=[
        ("s0", "s1", E.Signal("i63"), ["o"]), ("s0", "s0", E.Not(E.Signal("i63")), []),
        ("s1", "s0", None, [])])
    space = StateSpace(m)
    search = explore(space)
    g = G.reaction_graph(space, search)
    assert g.wide and rows(g) == listed(space, search)
    assert sorted(int(x) for x in g.inputs[:2]) == [0, 1 << space.bits["i63"]]
