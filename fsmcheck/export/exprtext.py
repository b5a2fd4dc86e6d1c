"""Guards and expressions written in another tool's syntax (Promela, NuSMV).

The tools differ only in a few spellings, so one writer serves both, given a
:class:`Dialect`.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..model import expr as E
from .names import NameMap


@dataclass(frozen=True, slots=True)
class Dialect:
    tool: str
    true: str
    false: str
    equals: str
    conj: str
    disj: str


PROMELA = Dialect("Promela", "true", "false", "==", " && ", " || ")
NUSMV = Dialect("NuSMV", "TRUE", "FALSE", "=", " & ", " | ")


def write_expr(e: E.Expr, names: NameMap, d: Dialect) -> str:
    """``e`` in dialect ``d``, fully parenthesised; names mapped through ``names``.

    >>> write_expr(E.And((E.Signal("a"), E.Not(E.Signal("b")))), NameMap(frozenset()), NUSMV)
    '(a & !(b))'
    """

    def go(x: E.Expr) -> str:
        if isinstance(x, E.Const):
            return d.true if x.value else d.false
        if isinstance(x, E.Signal):
            return names.get(x.name, "signal")
        if isinstance(x, E.Var):
            return names.get(x.name, "var")
        if isinstance(x, E.IntLit):
            return str(x.value) if x.value >= 0 else f"({x.value})"
        if isinstance(x, E.Neg):
            return f"(-{go(x.arg)})"
        if isinstance(x, E.Not):
            return f"!({go(x.arg)})"
        if isinstance(x, E.Compare):
            op = d.equals if x.op == "==" else x.op
            return f"({go(x.left)} {op} {go(x.right)})"
        if isinstance(x, E.Arith):
            return f"({go(x.left)} {x.op} {go(x.right)})"
        if isinstance(x, (E.And, E.Or)):
            sep = d.conj if isinstance(x, E.And) else d.disj
            return "(" + sep.join(go(a) for a in x.args) + ")"
        raise TypeError(f"no {d.tool} for {x!r}")

    return go(e)
