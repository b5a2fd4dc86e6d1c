"""A constant-rate hybrid automaton unrolled over its jumps, in linear real arithmetic.

Position ``i`` has the mode ``mode_i`` (an integer: the index of the mode), the values
``x_i`` at entry and the dwell time ``d_i``; the values at the end of the visit are
``x_i + r·d_i`` with the mode's rates ``r``. The encoding is the simulator's semantics
(:mod:`fsmcheck.hybrid.simulate`): the invariant holds on ``[0, d_i)`` (from the minimum
dwell time on, when regularised), no guard of the mode holds on ``[EPS, d_i)`` (urgent),
the transition taken is the first written among those enabled at ``d_i``, and its resets
give ``x_{i+1}``. Conditions that hold on an interval of a straight line are encoded by
their values at its ends where they are comparisons; others by a universal quantifier
over the instant (linear real arithmetic has quantifier elimination). Input signals are
absent at every instant.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import z3

from ..model.hybrid import (
    Affine,
    AllOf,
    AnyOf,
    CmpOp,
    Compare,
    Condition,
    HybridAutomaton,
    Not,
    Present,
    Truth,
)

Point = dict[str, Any]  # variable -> z3 real expression


def _q(x: Fraction) -> Any:
    return z3.RealVal(f"{x.numerator}/{x.denominator}")


def _affine(a: Affine, at: Point) -> Any:
    return _q(a.const) + z3.Sum([_q(c) * at[n] for n, c in a.coeffs]) if a.coeffs \
        else _q(a.const)


def _cmp(v: Any, op: CmpOp) -> Any:
    return {"<=": v <= 0, "<": v < 0, ">=": v >= 0, ">": v > 0, "==": v == 0,
            "!=": v != 0}[op]


def condition(c: Condition, at: Point) -> Any:
    """``c`` at the point ``at`` (input signals absent)."""
    if isinstance(c, Compare):
        return _cmp(_affine(c.lhs, at), c.op)
    if isinstance(c, Present):
        return z3.BoolVal(False)
    if isinstance(c, Truth):
        return z3.BoolVal(c.value)
    if isinstance(c, Not):
        return z3.Not(condition(c.arg, at))
    if isinstance(c, AllOf):
        return z3.And([condition(x, at) for x in c.args])
    assert isinstance(c, AnyOf)
    return z3.Or([condition(x, at) for x in c.args])


@dataclass
class Unrolling:
    """The first ``k + 1`` mode visits of the run, as z3 terms."""

    automaton: HybridAutomaton
    modes: list[Any]
    entries: list[Point]
    dwells: list[Any]
    solver: Any


def _on_segment(c: Condition, u: Unrolling, i: int, lo: Any, hi: Any, open_lo: bool,
                mode_index: int, name: str) -> Any:
    """``c`` holds at every instant of ``[lo, hi)`` (``(lo, hi)`` if ``open_lo``) of
    visit ``i`` in mode ``mode_index``. Along a straight line a conjunction of
    comparisons holds on such an interval iff it holds at ``lo`` and its closure holds
    at ``hi`` (the closures at both ends for an open ``lo``); anything else is said with
    a quantifier."""
    mode = u.automaton.modes[mode_index]

    def point(s: Any) -> Point:
        return {v: u.entries[i][v] + _q(mode.rate(v).const) * s for v in u.automaton.variables}

    c = _negation_inside(c)
    atoms = c.args if isinstance(c, AllOf) else (c,)
    if all(isinstance(x, Compare | Truth) for x in atoms):
        closed = AllOf(tuple(Compare(x.lhs, _closure(x.op)) if isinstance(x, Compare)
                             else x for x in atoms))
        return z3.Or(hi <= lo, z3.And(condition(closed if open_lo else c, point(lo)),
                                      condition(closed, point(hi))))
    s = z3.Real(f"{name}_{i}")
    inside = z3.And(lo < s if open_lo else lo <= s, s < hi)
    return z3.ForAll([s], z3.Implies(inside, condition(c, point(s))))


_NEGATED: dict[CmpOp, CmpOp] = {"<=": ">", "<": ">=", ">=": "<", ">": "<=", "==": "!=",
                                "!=": "=="}


def _negation_inside(c: Condition) -> Condition:
    """``c`` with a negation of comparisons moved into them (``!(x <= 0)`` is ``x > 0``)."""
    if not isinstance(c, Not):
        return c
    inner = c.arg
    if isinstance(inner, Compare):
        return Compare(inner.lhs, _NEGATED[inner.op])
    if isinstance(inner, Truth):
        return Truth(not inner.value)
    if isinstance(inner, AnyOf) and all(isinstance(x, Compare) for x in inner.args):
        return AllOf(tuple(_negation_inside(Not(x)) for x in inner.args))
    return c


def _closure(op: CmpOp) -> CmpOp:
    return {"<": "<=", ">": ">="}.get(op, op)  # type: ignore[return-value]


def unroll(a: HybridAutomaton) -> Unrolling:
    """The initial visit of the run, with its dwell time free; :func:`extend` adds the
    jump that ends the last visit and the next visit."""
    solver = z3.Solver()
    u = Unrolling(a, [], [], [], solver)
    _add_visit(u)
    solver.add(u.modes[0] == a.modes.index(a.mode(a.initial_mode)))
    solver.add(*(u.entries[0][v] == _q(x)
                 for v, x in zip(a.variables, a.initial_values, strict=True)))
    return u


def _add_visit(u: Unrolling) -> None:
    i = len(u.modes)
    u.modes.append(z3.Int(f"mode_{i}"))
    u.entries.append({v: z3.Real(f"{v}_{i}") for v in u.automaton.variables})
    u.dwells.append(z3.Real(f"d_{i}"))
    u.solver.add(u.modes[i] >= 0, u.modes[i] < len(u.automaton.modes), u.dwells[i] >= 0)


def extend(u: Unrolling) -> None:
    """One more jump: the last visit ends in a jump taken as the simulator takes it."""
    i = len(u.modes) - 1
    _add_visit(u)
    index = {m.name: n for n, m in enumerate(u.automaton.modes)}
    u.solver.add(z3.Or([z3.And(u.modes[i] == n, _visit(u, i, n, index))
                        for n in range(len(u.automaton.modes))]))


def _visit(u: Unrolling, i: int, n: int, index: dict[str, int]) -> Any:
    """Visit ``i`` in mode ``n`` ends in a jump taken as the simulator takes it."""
    a = u.automaton
    mode = a.modes[n]
    d = u.dwells[i]
    eps = _q(a.min_dwell) if a.min_dwell is not None else z3.RealVal(0)
    end = {v: u.entries[i][v] + _q(mode.rate(v).const) * d for v in a.variables}
    regularised = a.min_dwell is not None
    parts = [d >= eps, _on_segment(mode.invariant, u, i, eps if regularised else
                                   z3.RealVal(0), d, regularised, n, "inv")]
    leaving = a.leaving(mode.name)
    for j in leaving:
        parts.append(_on_segment(Not(j.guard), u, i, eps, d, False, n, "urgent"))
    choices = []
    for pos, j in enumerate(leaving):
        resets = dict(j.resets)
        after = [u.entries[i + 1][v] == (_affine(resets[v], end) if v in resets else end[v])
                 for v in a.variables]
        earlier = [z3.Not(condition(e.guard, end)) for e in leaving[:pos]]
        choices.append(z3.And(condition(j.guard, end), *earlier,
                              u.modes[i + 1] == index[j.target], *after))
    parts.append(z3.Or(choices) if choices else z3.BoolVal(False))
    return z3.And(parts)


def violation(u: Unrolling, k: int, bad: Condition) -> tuple[Any, Any]:
    """Constraints for an instant ``tau`` of visit ``k`` that the run reaches, at which
    ``bad`` holds; and ``tau``."""
    a = u.automaton
    tau = z3.Real(f"tau_{k}")
    eps = _q(a.min_dwell) if a.min_dwell is not None else z3.RealVal(0)
    options = []
    for n, mode in enumerate(a.modes):
        point = {v: u.entries[k][v] + _q(mode.rate(v).const) * tau for v in a.variables}
        regularised = a.min_dwell is not None
        reached = [_on_segment(mode.invariant, u, k, eps if regularised else z3.RealVal(0),
                               tau, regularised, n, "inv_end")]
        reached += [_on_segment(Not(j.guard), u, k, eps, tau, False, n, "urgent_end")
                    for j in a.leaving(mode.name)]
        options.append(z3.And(u.modes[k] == n, condition(bad, point), *reached))
    return z3.And(tau >= 0, z3.Or(options)), tau


def fraction(model: Any, term: Any) -> Fraction:
    """The exact rational value of ``term`` in ``model``."""
    value = model.eval(term, model_completion=True)
    return Fraction(value.as_fraction())


def mode_index(model: Any, term: Any) -> int:
    return int(model.eval(term, model_completion=True).as_long())


def check(solver: Any, extra: Any, timeout_ms: int | None = None) -> tuple[str, Any]:
    """``sat`` with the model, ``unsat`` or ``unknown`` for ``solver`` plus ``extra``."""
    solver.push()
    solver.add(extra)
    if timeout_ms is not None:
        solver.set("timeout", timeout_ms)
    result = solver.check()
    model = solver.model() if result == z3.sat else None
    solver.pop()
    return str(result), model
