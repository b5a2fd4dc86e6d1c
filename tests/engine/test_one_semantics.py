"""One reaction semantics: the simulator's answer for one (state, symbol), the
component's row (the cube that holds the symbol) and the state space's edges are the
same reactions, on every state and every input symbol of random machines with
variables, and they are the reactions a brute-force reading of the seed's definitions
gives (written here, with its own evaluator of expressions):

- a transition is enabled when its guard is satisfied by the input symbol and the
  variables; an ``else`` transition when no other guard of its state is;
- a ``stutter`` machine on ``absent`` (no input present) stays and emits nothing;
- a reaction emits its outputs and assigns simultaneously (every right-hand side reads
  the values before it); a value outside its variable's range makes it illegal.
"""

from __future__ import annotations

import itertools
import operator
from collections.abc import Callable, Iterator, Mapping

from hypothesis import given, settings

from fsmcheck.engine.component import VIOLATION, Component, signal_bits
from fsmcheck.engine.component import reactions as simulator_reactions
from fsmcheck.engine.model import StateSpace
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine, Symbol, Transition

from ..random_machines import machines_with_variables

Env = Mapping[str, int | bool]
# (target, outputs, valuation after, or None for an illegal reaction, line or None)
Expected = tuple[str, frozenset[str], tuple[tuple[str, int | bool], ...] | None, int | None]

_ARITH: dict[str, Callable[[int, int], int]] = {
    "+": operator.add, "-": operator.sub, "*": operator.mul}
_COMPARE: dict[str, Callable[[int, int], bool]] = {
    "==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
    ">": operator.gt, ">=": operator.ge}


def evaluate(e: E.Expr, present: Symbol, env: Env) -> int | bool:
    """The value of ``e`` (the expressions the random machines use)."""
    if isinstance(e, E.Const):
        return e.value
    if isinstance(e, E.Signal):
        return e.name in present
    if isinstance(e, E.Var):
        return env[e.name]
    if isinstance(e, E.IntLit):
        return e.value
    if isinstance(e, E.Neg):
        return -int(evaluate(e.arg, present, env))
    if isinstance(e, E.Not):
        return not evaluate(e.arg, present, env)
    if isinstance(e, E.Arith):
        return _ARITH[e.op](int(evaluate(e.left, present, env)),
                            int(evaluate(e.right, present, env)))
    if isinstance(e, E.Compare):
        return _COMPARE[e.op](int(evaluate(e.left, present, env)),
                              int(evaluate(e.right, present, env)))
    if isinstance(e, E.And):
        return all(evaluate(a, present, env) for a in e.args)
    if isinstance(e, E.Or):
        return any(evaluate(a, present, env) for a in e.args)
    raise AssertionError(f"unexpected expression {e!r}")


def raw_guard(m: Machine, t: Transition, x: Symbol, env: Env) -> bool:
    """Enabled: the guard as written holds; for ``else``, no other guard of the state."""
    if not t.is_else:
        return bool(evaluate(t.guard, x, env))
    return not any(evaluate(u.guard, x, env) for u in m.transitions
                   if u.source == t.source and not u.is_else)


def seed_reactions(m: Machine, state: str, x: Symbol, env: Env) -> list[Expected]:
    """The reactions of ``state`` on ``x`` with the variables at ``env``, in the order
    of the transitions, straight from the definitions."""
    order = tuple((v.name, env[v.name]) for v in m.variables)
    if m.stutter and not x:
        return [(state, frozenset(), order, None)]
    out: list[Expected] = []
    for t in m.transitions:
        if t.source != state or not raw_guard(m, t, x, env):
            continue
        new = dict(env)
        for a in t.assignments:
            new[a.name] = evaluate(a.expr, x, env)  # every right-hand side: old values
        legal = all(v.contains(new[v.name]) for v in m.variables)
        after = tuple((v.name, new[v.name]) for v in m.variables) if legal else None
        out.append((t.target, t.outputs, after, t.line))
    return out


def valuations(m: Machine) -> Iterator[dict[str, int | bool]]:
    ranges = [[False, True] if v.is_bool else range(v.low, v.high + 1) for v in m.variables]
    for values in itertools.product(*ranges):
        yield dict(zip((v.name for v in m.variables), values, strict=True))


def input_symbols(m: Machine) -> list[Symbol]:
    """Every input symbol: any pure inputs, and at most one value of ``k``."""
    pure = [s for s in m.inputs if "=" not in s]
    valued = [s for s in m.inputs if "=" in s]
    subsets = [frozenset(c) for k in range(len(pure) + 1)
               for c in itertools.combinations(pure, k)]
    return [p | v for p in subsets for v in [frozenset(), *(frozenset({s}) for s in valued)]]


def _shown(comp: Component, target: int, outputs: int, violation: str | None,
           transition: Transition, stutter: bool, names: Mapping[int, str]) -> Expected:
    after = None if target == VIOLATION else comp.decode(target)
    if after is not None:
        assert violation is None
    return (after[0] if after is not None else transition.target,
            frozenset(n for b, n in names.items() if outputs >> b & 1),
            after[1] if after is not None else None,
            None if stutter else transition.line)


@settings(max_examples=100, deadline=None)
@given(machines_with_variables())
def test_simulator_and_engine_agree_with_the_seed_on_every_state_and_symbol(
        m: Machine) -> None:
    bits = signal_bits(m)
    names = {b: s for s, b in bits.items()}
    comp = Component(m, bits)
    space = StateSpace(m)
    for mode in m.states:
        for env in valuations(m):
            valuation = tuple((v.name, env[v.name]) for v in m.variables)
            code = comp.encode(mode, valuation)
            rows = comp.cubes(code)
            for x in input_symbols(m):
                want = seed_reactions(m, mode, x, env)
                # The simulator, through the shared semantics.
                got = [(r.target, r.output, None if r.violation else r.valuation,
                        None if r.transition is None else r.transition.line)
                       for r in simulator_reactions(m, mode, x, valuation)]
                assert got == want, (mode, env, sorted(x))
                present = sum(1 << bits[s] for s in x)
                # The engine: the one cube of the row that holds the symbol.
                holding = [rs for care, value, rs in rows if not (present ^ value) & care]
                assert len(holding) == 1
                assert [_shown(comp, r.target, r.outputs, r.violation, r.transition,
                               r.stutter, names) for r in holding[0]] == want
                assert comp.react(code, present) == holding[0]
                # The state space's edges from the state (a machine alone).
                edges = [e for e in space.edges(code) if not (present ^ e.value) & e.care]
                assert sorted((e.target if e.target is not None else -1)
                              for e in edges) == sorted(r.target for r in holding[0])
