"""Guards over pure signals as sums of cubes: the form KISS2 rows need.

A cube maps some input signals to present (``True``) or absent (``False``); the rest are
don't cares. :func:`to_cubes` covers exactly the input symbols that satisfy a guard;
complements use the cube "sharp" operation, so the cubes of an ``else`` guard are
disjoint and their number stays proportional to the other guards' cubes.

Examples
--------
>>> from fsmcheck.model.expr import Signal, Not, Or
>>> to_cubes(Or((Signal("a"), Signal("b"))), ["a", "b"])
[{'a': True}, {'b': True}]
>>> to_cubes(Not(Or((Signal("a"), Signal("b")))), ["a", "b"])
[{'a': False, 'b': False}]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..errors import Diagnostic, FsmUsageError
from ..model import expr as E
from ..model.signals import groups, is_valid_symbol, is_valued, signal_of

Cube = dict[str, bool]


def _intersect(a: Cube, b: Cube) -> Cube | None:
    out = dict(a)
    for k, v in b.items():
        if out.get(k, v) != v:
            return None
        out[k] = v
    return out


def _sharp(a: Cube, b: Cube, order: Sequence[str]) -> list[Cube]:
    """``a`` minus ``b`` as disjoint cubes."""
    if _intersect(a, b) is None:
        return [a]
    out: list[Cube] = []
    prefix = dict(a)
    for k in order:
        if k in b and k not in a:
            piece = dict(prefix)
            piece[k] = not b[k]
            out.append(piece)
            prefix[k] = b[k]
    return out


def complement(cubes: Sequence[Cube], order: Sequence[str]) -> list[Cube]:
    """The input symbols that no cube in ``cubes`` covers, as disjoint cubes."""
    result: list[Cube] = [{}]
    for c in cubes:
        result = [piece for r in result for piece in _sharp(r, c, order)]
        if not result:
            break
    return result


def _valid(c: Cube) -> bool:
    """No enumerated signal has two values present (model/signals.py)."""
    return is_valid_symbol(k for k, v in c.items() if v)


def to_cubes(guard: E.Expr, order: Sequence[str]) -> list[Cube]:
    """The cubes whose union is the set of input symbols satisfying ``guard``; a value
    of an enumerated signal present makes its other values absent in the cube.

    >>> from fsmcheck.model.expr import Signal, Not
    >>> to_cubes(Not(Signal("x=a")), ["x=a", "x=b"])
    [{'x=a': False}]
    >>> to_cubes(Signal("x=a"), ["x=a", "x=b"])
    [{'x=a': True, 'x=b': False}]
    """
    # A present value makes the others absent, in the literal and again after the
    # complements and intersections; a cube with two values present holds no symbol.
    mates = groups(order)
    out = []
    for c in _to_cubes(guard, order, mates):
        if _valid(c):
            for k in [k for k, v in c.items() if v and is_valued(k)]:
                c.update({m: False for m in mates[signal_of(k)] if m != k})
            out.append(c)
    return out


def _to_cubes(guard: E.Expr, order: Sequence[str],
              mates: Mapping[str, tuple[str, ...]]) -> list[Cube]:
    """The cubes whose union is the set of input symbols satisfying ``guard``.

    Raises
    ------
    FsmUsageError
        When the guard reads a variable or a state (KISS2 has pure inputs only).
    """
    if isinstance(guard, E.Const):
        return [{}] if guard.value else []
    if isinstance(guard, E.Signal):
        others = mates.get(signal_of(guard.name), ()) if is_valued(guard.name) else ()
        return [{guard.name: True, **{m: False for m in others if m != guard.name}}]
    if isinstance(guard, E.Not):
        return [c for c in complement(_to_cubes(guard.arg, order, mates), order)
                if _valid(c)]
    if isinstance(guard, E.Or):
        return [c for a in guard.args for c in _to_cubes(a, order, mates)]
    if isinstance(guard, E.And):
        acc: list[Cube] = [{}]
        for a in guard.args:
            parts = _to_cubes(a, order, mates)
            acc = [x for p in acc for q in parts if (x := _intersect(p, q)) is not None]
            if not acc:
                break
        return acc
    raise FsmUsageError(Diagnostic(
        f"the guard {E.to_text(guard)} reads variables or states, which a cube over pure "
        "input signals cannot express"))


def cube_text(cube: Cube, order: Sequence[str]) -> str:
    """``cube`` as a KISS2 input field: ``1``, ``0`` or ``-`` per signal of ``order``."""
    return "".join("-" if s not in cube else "1" if cube[s] else "0" for s in order)
