"""Guards and expressions as trees: never text that Python evaluates.

A guard is a boolean formula over the input signals of a machine (and, with extended
state, over its variables). An input symbol is the frozenset of present signals, so the
guard ``timeR && isCar`` is satisfied by ``{timeR, isCar}`` and ``{timeR, isCar, timeG}``.

Examples
--------
>>> g = And((Signal("timeR"), Signal("isCar")))
>>> holds(g, frozenset({"timeR", "isCar"}))
True
>>> holds(g, frozenset({"timeR"}))
False
>>> to_text(g, style="seed")
'timeR ∧ isCar'
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Literal

from .signals import name_text

Value = int | bool


@dataclass(frozen=True, slots=True)
class Const:
    """``true`` or ``false``."""

    value: bool


@dataclass(frozen=True, slots=True)
class Signal:
    """A pure signal: true when present in the current reaction."""

    name: str


@dataclass(frozen=True, slots=True)
class Var:
    """A variable of the extended state (integer or boolean)."""

    name: str


@dataclass(frozen=True, slots=True)
class InState:
    """The current state is ``state`` (of member ``member`` in a system)."""

    state: str
    member: str | None = None


@dataclass(frozen=True, slots=True)
class IntLit:
    value: int


@dataclass(frozen=True, slots=True)
class Arith:
    op: Literal["+", "-", "*"]
    left: Expr
    right: Expr


@dataclass(frozen=True, slots=True)
class Neg:
    arg: Expr


@dataclass(frozen=True, slots=True)
class Compare:
    op: Literal["==", "!=", "<", "<=", ">", ">="]
    left: Expr
    right: Expr


@dataclass(frozen=True, slots=True)
class Not:
    arg: Expr


@dataclass(frozen=True, slots=True)
class And:
    args: tuple[Expr, ...]


@dataclass(frozen=True, slots=True)
class Or:
    args: tuple[Expr, ...]


Expr = Const | Signal | Var | InState | IntLit | Arith | Neg | Compare | Not | And | Or

TRUE = Const(True)
FALSE = Const(False)


def conj(*args: Expr) -> Expr:
    """``a && b && ...``, flattening and dropping ``true``."""
    flat: list[Expr] = []
    for a in args:
        if isinstance(a, And):
            flat.extend(a.args)
        elif a == TRUE:
            continue
        elif a == FALSE:
            return FALSE
        else:
            flat.append(a)
    if not flat:
        return TRUE
    return flat[0] if len(flat) == 1 else And(tuple(flat))


def disj(*args: Expr) -> Expr:
    """``a || b || ...``, flattening and dropping ``false``."""
    flat: list[Expr] = []
    for a in args:
        if isinstance(a, Or):
            flat.extend(a.args)
        elif a == FALSE:
            continue
        elif a == TRUE:
            return TRUE
        else:
            flat.append(a)
    if not flat:
        return FALSE
    return flat[0] if len(flat) == 1 else Or(tuple(flat))


def negate(arg: Expr) -> Expr:
    if isinstance(arg, Const):
        return Const(not arg.value)
    if isinstance(arg, Not):
        return arg.arg
    return Not(arg)


_COMPARE = {
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
}


def value_of(
    e: Expr,
    present: frozenset[str],
    env: Mapping[str, Value] | None = None,
    state: Mapping[str | None, str] | None = None,
) -> Value:
    """The value of ``e`` in one reaction.

    Parameters
    ----------
    e
        The expression.
    present
        The present signals (an input symbol, possibly with outputs added for checks).
    env
        Values of variables.
    state
        The current state by member (``None`` for a single machine).
    """
    if isinstance(e, Const):
        return e.value
    if isinstance(e, Signal):
        return e.name in present
    if isinstance(e, Var):
        if env is None or e.name not in env:
            raise KeyError(f"no value for variable {e.name!r}")
        return env[e.name]
    if isinstance(e, InState):
        if state is None:
            raise KeyError(f"no current state for {e.state!r}")
        return state.get(e.member) == e.state
    if isinstance(e, IntLit):
        return e.value
    if isinstance(e, Neg):
        return -int(value_of(e.arg, present, env, state))
    if isinstance(e, Arith):
        a = int(value_of(e.left, present, env, state))
        b = int(value_of(e.right, present, env, state))
        return a + b if e.op == "+" else a - b if e.op == "-" else a * b
    if isinstance(e, Compare):
        return bool(
            _COMPARE[e.op](
                value_of(e.left, present, env, state), value_of(e.right, present, env, state)
            )
        )
    if isinstance(e, Not):
        return not value_of(e.arg, present, env, state)
    if isinstance(e, And):
        return all(value_of(a, present, env, state) for a in e.args)
    if isinstance(e, Or):
        return any(value_of(a, present, env, state) for a in e.args)
    raise TypeError(f"not an expression: {e!r}")


def holds(
    g: Expr,
    present: frozenset[str],
    env: Mapping[str, Value] | None = None,
    state: Mapping[str | None, str] | None = None,
) -> bool:
    """Whether guard ``g`` is satisfied by the input symbol ``present``."""
    return bool(value_of(g, present, env, state))


def walk(e: Expr) -> Iterator[Expr]:
    """Every node of ``e``, parents before children."""
    yield e
    if isinstance(e, (Not, Neg)):
        yield from walk(e.arg)
    elif isinstance(e, (And, Or)):
        for a in e.args:
            yield from walk(a)
    elif isinstance(e, (Arith, Compare)):
        yield from walk(e.left)
        yield from walk(e.right)


def signals_of(e: Expr) -> frozenset[str]:
    """The signal names that ``e`` reads."""
    return frozenset(n.name for n in walk(e) if isinstance(n, Signal))


def variables_of(e: Expr) -> frozenset[str]:
    return frozenset(n.name for n in walk(e) if isinstance(n, Var))


# Binding strength for printing: higher binds tighter.
_PREC_OR, _PREC_AND, _PREC_CMP, _PREC_ADD, _PREC_MUL, _PREC_UNARY, _PREC_ATOM = range(7)

_SYMBOLS = {
    "fsm": {"and": " && ", "or": " || ", "not": "!"},
    "seed": {"and": " ∧ ", "or": " ∨ ", "not": "¬"},
}


def to_text(e: Expr, style: Literal["fsm", "seed"] = "fsm") -> str:
    """``e`` written out: ``fsm`` style parses back; ``seed`` uses ∧ ∨ ¬ (also parses).

    >>> to_text(Or((And((Signal("a"), Not(Signal("b")))), Signal("c"))))
    'a && !b || c'
    """
    sym = _SYMBOLS[style]

    def go(x: Expr) -> tuple[str, int]:
        if isinstance(x, Const):
            return ("true" if x.value else "false"), _PREC_ATOM
        if isinstance(x, Signal) and "=" in x.name:  # a value of an enumerated signal
            return name_text(x.name), _PREC_CMP
        if isinstance(x, Not) and isinstance(x.arg, Signal) and "=" in x.arg.name:
            return name_text(x.arg.name).replace(" == ", " != ", 1), _PREC_CMP
        if isinstance(x, (Signal, Var)):
            return x.name, _PREC_ATOM
        if isinstance(x, InState):
            return (f"{x.member}.{x.state}" if x.member else x.state), _PREC_ATOM
        if isinstance(x, IntLit):
            return (str(x.value) if x.value >= 0 else f"({x.value})"), _PREC_ATOM
        if isinstance(x, Neg):
            return "-" + wrap(x.arg, _PREC_UNARY), _PREC_UNARY
        if isinstance(x, Not):
            return sym["not"] + wrap(x.arg, _PREC_UNARY), _PREC_UNARY
        if isinstance(x, Arith):
            p = _PREC_MUL if x.op == "*" else _PREC_ADD
            # Left-associative: the right operand needs parentheses at equal strength.
            return f"{wrap(x.left, p)} {x.op} {wrap(x.right, p + 1)}", p
        if isinstance(x, Compare):
            return f"{wrap(x.left, _PREC_ADD)} {x.op} {wrap(x.right, _PREC_ADD)}", _PREC_CMP
        if isinstance(x, And):
            return sym["and"].join(wrap(a, _PREC_AND + 1) for a in x.args), _PREC_AND
        if isinstance(x, Or):
            return sym["or"].join(wrap(a, _PREC_OR + 1) for a in x.args), _PREC_OR
        raise TypeError(f"not an expression: {x!r}")

    def wrap(x: Expr, need: int) -> str:
        text, prec = go(x)
        return text if prec >= need else f"({text})"

    return go(e)[0]
