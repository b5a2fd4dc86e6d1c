"""Compiled guards agree with the reference semantics (expr.holds) on reachable states."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.statespace import env_of, state_map
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.predicate import compile_guard, compile_state_guard_array
from fsmcheck.engine.search import explore
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E

from ..compose.helpers import intersection, lights_text

NESTED = load_text(lights_text(2, 2) + """
machine Watch {
    input sigG1
    var seen : bool = false
    initial w
    w -> w when sigG1 do seen := true
    w -> w else
}
system Both {
    compose Lights, Watch
}
""").systems["Both"]
SUBJECTS = [intersection().systems["Intersection"], NESTED,
            intersection().machine("Environment")]


def atoms(space: StateSpace) -> list[E.Expr]:
    out: list[E.Expr] = [E.Signal(s) for s in space.signals]
    for name, comp in zip(space.names, space.components, strict=True):
        member = name if space.system is not None else None
        for mode in comp.modes:
            out.append(E.InState(mode, member))
            for sub, part in getattr(mode, "parts", ()):
                out.append(E.InState(part, f"{name}.{sub}"))
        for v in comp.variables:
            var = E.Var(f"{name}.{v.name}" if member else v.name)
            out.append(var if v.is_bool else E.Compare(">=", E.Arith("+", var, E.IntLit(1)),
                                                      E.IntLit(2)))
    return out


@settings(max_examples=60)
@given(st.data())
def test_compiled_guards_agree_with_holds(data: st.DataObject) -> None:
    subject = data.draw(st.sampled_from(SUBJECTS))
    space = StateSpace(subject)
    leaf = st.sampled_from(atoms(space))
    g = data.draw(st.recursive(leaf, lambda sub: st.one_of(
        sub.map(E.Not), st.lists(sub, min_size=2, max_size=3).map(lambda x: E.And(tuple(x))),
        st.lists(sub, min_size=2, max_size=3).map(lambda x: E.Or(tuple(x)))), max_leaves=5))
    f = compile_guard(g, space)
    search = explore(space)
    for code in search.states[:40]:
        bits = data.draw(st.integers(0, (1 << len(space.signals)) - 1))
        present = space.symbol(bits)
        assert f(space.unpack(code), bits) == E.holds(g, present, env_of(space, code),
                                                      state_map(space, code))


@settings(max_examples=40)
@given(st.data())
def test_array_guards_agree_with_the_scalar_ones(data: st.DataObject) -> None:
    import numpy as np

    subject = data.draw(st.sampled_from(SUBJECTS))
    space = StateSpace(subject)
    leaf = st.sampled_from(atoms(space))
    g = data.draw(st.recursive(leaf, lambda sub: st.one_of(
        sub.map(E.Not), st.lists(sub, min_size=2, max_size=3).map(lambda x: E.And(tuple(x))),
        st.lists(sub, min_size=2, max_size=3).map(lambda x: E.Or(tuple(x)))), max_leaves=5))
    f = compile_guard(g, space)
    codes = list(explore(space).states)
    got = compile_state_guard_array(g, space)(np.array(codes, dtype=np.int64)).tolist()
    assert got == [f(space.unpack(c), 0) for c in codes]
