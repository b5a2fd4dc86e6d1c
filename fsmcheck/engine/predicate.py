"""Guards compiled against a state space: evaluated on packed states and signal bits.

A property's atoms (signals of the reaction, ``Member.state``, variables) become closures
over the member codes and the bits of the present signals, so a search tests a property
without writing any state out. :func:`fsmcheck.model.expr.holds` is the reference
semantics; the tests compare the two.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from typing import Any

from ..model import expr as E
from .model import StateSpace

Codes = tuple[int, ...]
Compiled = Callable[[Codes, int], int | bool]

_CMP: dict[str, Callable[[int | bool, int | bool], bool]] = {
    "==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
    ">": operator.gt, ">=": operator.ge,
}


def compile_guard(e: E.Expr, space: StateSpace) -> Callable[[Codes, int], bool]:
    """``e`` as ``f(member_codes, present_bits) -> bool``.

    Examples
    --------
    >>> from fsmcheck.lang.loader import load_file
    >>> space = StateSpace(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
    >>> f = compile_guard(E.And((E.InState("red"), E.Signal("sigG"))), space)
    >>> red = space.unpack(space.initial()[0])
    >>> f(red, 1 << space.bits["sigG"]), f(red, 0)
    (True, False)
    """
    f = _compile(e, space)
    return lambda codes, bits: bool(f(codes, bits))


def _member(space: StateSpace, path: str | None) -> tuple[int, str | None]:
    """The component of ``path`` and the rest of the path inside it (nested systems)."""
    if path is None or space.system is None:
        return 0, None
    for i, name in enumerate(space.names):
        if path == name:
            return i, None
        if path.startswith(name + "."):
            return i, path[len(name) + 1:]
    raise KeyError(f"no member {path!r}")


def _part(mode: str, inner: str | None) -> str | None:
    """The state of the nested member ``inner`` in ``mode`` (``mode`` when None)."""
    if inner is None:
        return mode
    parts = dict(getattr(mode, "parts", ()))
    for name, sub in parts.items():
        if inner == name:
            return str(sub)
        if inner.startswith(name + "."):
            return _part(sub, inner[len(name) + 1:])
    return None


def _variable(space: StateSpace, name: str) -> tuple[int, int, int, int, bool]:
    """(component, divisor, radix, low, is_bool) of the variable called ``name``."""
    comps = space.components
    candidates = [(0, name)] if space.system is None else [
        (i, name[len(n) + 1:]) for i, n in enumerate(space.names) if name.startswith(n + ".")]
    for i, local in candidates:
        comp = comps[i]
        names = [v.name for v in comp.variables]
        if local in names:
            j = names.index(local)
            divisor = 1
            for r in comp.radices[j + 1:]:
                divisor *= r
            v = comp.variables[j]
            return i, divisor, comp.radices[j], v.low, v.is_bool
    raise KeyError(f"no variable {name!r}")


def _compile(e: E.Expr, space: StateSpace) -> Compiled:
    if isinstance(e, E.Const):
        value = e.value
        return lambda codes, bits: value
    if isinstance(e, E.Signal):
        if e.name not in space.bits:
            return lambda codes, bits: False
        b = 1 << space.bits[e.name]
        return lambda codes, bits: bits & b != 0
    if isinstance(e, E.InState):
        i, inner = _member(space, e.member)
        comp = space.components[i]
        modes = frozenset(k for k, mode in enumerate(comp.modes) if _part(mode, inner) == e.state)
        size = comp.valuations
        return lambda codes, bits: codes[i] // size in modes
    if isinstance(e, E.Var):
        i, div, radix, low, is_bool = _variable(space, e.name)
        if is_bool:
            return lambda codes, bits: (codes[i] // div) % radix == 1
        return lambda codes, bits: (codes[i] // div) % radix + low
    if isinstance(e, E.IntLit):
        n = e.value
        return lambda codes, bits: n
    if isinstance(e, E.Neg):
        a = _compile(e.arg, space)
        return lambda codes, bits: -int(a(codes, bits))
    if isinstance(e, E.Arith):
        left, right = _compile(e.left, space), _compile(e.right, space)
        op = {"+": operator.add, "-": operator.sub, "*": operator.mul}[e.op]
        return lambda codes, bits: op(int(left(codes, bits)), int(right(codes, bits)))
    if isinstance(e, E.Compare):
        left, right = _compile(e.left, space), _compile(e.right, space)
        cmp = _CMP[e.op]
        return lambda codes, bits: cmp(left(codes, bits), right(codes, bits))
    if isinstance(e, E.Not):
        a = _compile(e.arg, space)
        return lambda codes, bits: not a(codes, bits)
    if isinstance(e, E.And):
        args = [_compile(a, space) for a in e.args]
        return lambda codes, bits: all(f(codes, bits) for f in args)
    if isinstance(e, E.Or):
        args = [_compile(a, space) for a in e.args]
        return lambda codes, bits: any(f(codes, bits) for f in args)
    raise TypeError(f"not an expression: {e!r}")


def compile_state_guard_array(e: E.Expr, space: StateSpace) -> Callable[[Any], Any]:
    """``e`` over a numpy array of packed states at once (signals read as absent): the
    frontier-at-a-time search tests a state property on a level's new states without a
    Python call per state. Agrees with :func:`compile_guard` with no signal present.

    Examples
    --------
    >>> import numpy as np
    >>> from fsmcheck.lang.loader import load_file
    >>> space = StateSpace(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
    >>> f = compile_state_guard_array(E.InState("green"), space)
    >>> codes = np.array([space.components[0].encode(s) for s in ("red", "green")])
    >>> f(codes).tolist()
    [False, True]
    """
    f = compile_guard_array(e, space)
    return lambda codes: f(codes, codes & 0)


def compile_guard_array(e: E.Expr, space: StateSpace) -> Callable[[Any, Any], Any]:
    """``e`` as ``f(packed_states, present_bits) -> mask`` over numpy arrays (one entry
    per reaction): :func:`compile_guard` for a whole chunk of reactions at once."""
    import numpy as np  # only the vector search calls this, and it has numpy loaded

    def digits(codes: Any, i: int) -> Any:
        return (codes // space.mult[i]) % space.components[i].size

    def go(x: E.Expr) -> Callable[[Any, Any], Any]:
        if isinstance(x, E.Const | E.IntLit):
            value = x.value
            return lambda codes, bits: np.full(len(codes), value)
        if isinstance(x, E.Signal):
            if x.name not in space.bits:
                return lambda codes, bits: np.zeros(len(codes), dtype=bool)
            b = 1 << space.bits[x.name]
            return lambda codes, bits: bits & b != 0
        if isinstance(x, E.InState):
            i, inner = _member(space, x.member)
            comp = space.components[i]
            modes = np.array([k for k, mode in enumerate(comp.modes)
                              if _part(mode, inner) == x.state], dtype=np.int64)
            size = comp.valuations
            return lambda codes, bits: np.isin(digits(codes, i) // size, modes)
        if isinstance(x, E.Var):
            i, div, radix, low, is_bool = _variable(space, x.name)
            if is_bool:
                return lambda codes, bits: (digits(codes, i) // div) % radix == 1
            return lambda codes, bits: (digits(codes, i) // div) % radix + low
        if isinstance(x, E.Neg):
            a = go(x.arg)
            return lambda codes, bits: -a(codes, bits).astype(np.int64)
        if isinstance(x, E.Arith):
            left, right = go(x.left), go(x.right)
            op = {"+": operator.add, "-": operator.sub, "*": operator.mul}[x.op]
            return lambda codes, bits: op(left(codes, bits).astype(np.int64),
                                          right(codes, bits).astype(np.int64))
        if isinstance(x, E.Compare):
            left, right = go(x.left), go(x.right)
            cmp = _CMP[x.op]
            return lambda codes, bits: cmp(left(codes, bits), right(codes, bits))
        if isinstance(x, E.Not):
            a = go(x.arg)
            return lambda codes, bits: ~a(codes, bits).astype(bool)
        if isinstance(x, E.And | E.Or):
            args = [go(a) for a in x.args]
            join = np.logical_and if isinstance(x, E.And) else np.logical_or
            start = isinstance(x, E.And)

            def fold(codes: Any, bits: Any) -> Any:
                out = np.full(len(codes), start)
                for f in args:
                    out = join(out, f(codes, bits).astype(bool))
                return out
            return fold
        raise TypeError(f"not an expression: {x!r}")

    f = go(e)
    return lambda codes, bits: np.asarray(f(codes, bits)).astype(bool)
