"""Small random pure-signal machines for the refinement laws and the writer round trip."""

from __future__ import annotations

from collections.abc import Sequence

from hypothesis import strategies as st

from fsmcheck.model.expr import FALSE, TRUE, Expr, Signal, conj, disj, negate
from fsmcheck.model.machine import Machine

INPUTS = ("a", "b")
OUTPUTS = ("x", "y")


def guards(inputs: Sequence[str], depth: int = 2) -> st.SearchStrategy[Expr]:
    """Boolean formulas over ``inputs``, built with the model's own smart constructors."""
    atoms: st.SearchStrategy[Expr] = st.sampled_from(
        [TRUE, FALSE, *(Signal(s) for s in inputs)]) if inputs else st.just(TRUE)
    if depth == 0 or not inputs:
        return atoms
    sub = guards(inputs, depth - 1)
    return st.one_of(
        atoms, atoms,
        sub.map(negate),
        st.tuples(sub, sub).map(lambda ab: conj(*ab)),
        st.tuples(sub, sub).map(lambda ab: disj(*ab)),
    )


@st.composite
def machines(draw: st.DrawFn, inputs: Sequence[str] = INPUTS,
             outputs: Sequence[str] = OUTPUTS, max_states: int = 4, name: str = "M",
             allow_stutter: bool = True, allow_else: bool = True) -> Machine:
    """A random, possibly non-deterministic, possibly non-receptive machine."""
    n = draw(st.integers(1, max_states))
    states = [f"s{i}" for i in range(n)]
    initial = draw(st.lists(st.sampled_from(states), min_size=1, max_size=2, unique=True))
    transitions: list[tuple[str, str, Expr | None, list[str]]] = []
    else_of: set[int] = set()
    for s in states:
        k = draw(st.integers(0, 3))
        for j in range(k):
            target = draw(st.sampled_from(states))
            outs = draw(st.lists(st.sampled_from(list(outputs)), unique=True)) if outputs else []
            if allow_else and j == k - 1 and k > 1 and draw(st.booleans()):
                else_of.add(len(transitions))
                transitions.append((s, target, None, outs))
            else:
                transitions.append((s, target, draw(guards(inputs)), outs))
    stutter = allow_stutter and draw(st.integers(0, 4)) == 0
    return Machine.build(name, inputs=list(inputs), outputs=list(outputs), states=states,
                         initial=initial, transitions=transitions, stutter=stutter,
                         else_of=frozenset(else_of))


@st.composite
def deterministic_machines(draw: st.DrawFn, inputs: Sequence[str] = INPUTS,
                           outputs: Sequence[str] = OUTPUTS, max_states: int = 4,
                           name: str = "D") -> Machine:
    """A random deterministic machine: disjoint guards (a minterm split), one initial state."""
    n = draw(st.integers(1, max_states))
    states = [f"s{i}" for i in range(n)]
    transitions: list[tuple[str, str, Expr | None, list[str]]] = []
    symbols = [frozenset(s for k, s in enumerate(inputs) if m >> k & 1)
               for m in range(2 ** len(inputs))]
    for s in states:
        for sym in symbols:
            if draw(st.integers(0, 5)) == 0:
                continue  # not receptive here: no reaction to this symbol
            lits = [Signal(i) if i in sym else negate(Signal(i)) for i in inputs]
            outs = draw(st.lists(st.sampled_from(list(outputs)), unique=True)) if outputs else []
            transitions.append((s, draw(st.sampled_from(states)), conj(*lits), outs))
    return Machine.build(name, inputs=list(inputs), outputs=list(outputs), states=states,
                         initial=[states[0]], transitions=transitions)
