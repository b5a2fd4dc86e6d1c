"""Enumerated signals: a signal whose value, when present, is one of a finite set.

The seed gives every signal a type: a pure signal is present or absent; an enumerated
signal ``x : {a, b, c}`` is absent or present with one of its values. fsmcheck writes the
value of an enumerated signal as a *valued signal name*, ``x=a``, and keeps a machine's
signals a set of such names: ``x=a`` present means "x is present with value a". The
names of one signal (``x=a``, ``x=b``, ``x=c``) form an *exclusive group*: at most one of
them is present in a reaction. An ordinary identifier cannot contain ``=``, so the group
of a name is read off the name itself (the part before the first ``=``), and every piece
of code that holds a set of signal names knows the groups without further bookkeeping.

This module is the one place that knows the encoding:

- :func:`valued` and :func:`split` write and read a valued name;
- :func:`is_valid_symbol` says whether an input symbol respects the groups;
- :func:`symbols` enumerates the valid input symbols over some signals;
- :class:`Exclusion` gives the bit masks that cube-based code (the engine, refinement,
  bisimulation) needs to keep its cubes inside the valid symbols: a cube that makes one
  name of a group present must make the others absent (:meth:`Exclusion.close`).

>>> valued("x", "a"), split("x=a"), split("timeR")
('x=a', ('x', 'a'), None)
>>> is_valid_symbol(frozenset({"x=a", "go"})), is_valid_symbol(frozenset({"x=a", "x=b"}))
(True, False)
>>> [sorted(s) for s in symbols(["go", "x=a", "x=b"])]
[[], ['go'], ['x=a'], ['go', 'x=a'], ['x=b'], ['go', 'x=b']]
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Iterator, Mapping, Sequence

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def valued(signal: str, value: str) -> str:
    """The name of ``signal`` present with ``value``."""
    return f"{signal}={value}"


def split(name: str) -> tuple[str, str] | None:
    """``(signal, value)`` for a valued name, None for a pure signal."""
    signal, eq, value = name.partition("=")
    return (signal, value) if eq else None


def signal_of(name: str) -> str:
    """The signal a name belongs to: ``x`` for ``x=a``, the name itself when pure."""
    return name.partition("=")[0]


def is_valued(name: str) -> bool:
    return "=" in name


def value_text(value: str) -> str:
    """A value as the language writes it: bare when it is an identifier or a
    non-negative integer, else a double-quoted string with ``\\`` and ``"`` escaped."""
    if _IDENT.match(value) or (value.isdigit() and value.isascii()):
        return value
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'


def quoted_value(value: str) -> str:
    """A value in a message: ``'a'``, or ``"c d"`` when it needs quotes anyway."""
    text = value_text(value)
    return text if text.startswith('"') else f"'{text}'"


def name_text(name: str) -> str:
    """A signal name as the language writes it in a guard: ``x == a`` or ``go``."""
    parts = split(name)
    return name if parts is None else f"{parts[0]} == {value_text(parts[1])}"


def symbol_text(name: str) -> str:
    """A name as an input symbol shows it: ``x=a``, ``x="c d"``, ``go``."""
    parts = split(name)
    return name if parts is None else f"{parts[0]}={value_text(parts[1])}"


def groups(names: Iterable[str]) -> dict[str, tuple[str, ...]]:
    """The enumerated signals among ``names``: signal -> its valued names, in order."""
    out: dict[str, list[str]] = {}
    for n in names:
        parts = split(n)
        if parts is not None:
            out.setdefault(parts[0], []).append(n)
    return {k: tuple(v) for k, v in out.items()}


def declarations(names: Sequence[str]) -> list[tuple[str, tuple[str, ...] | None]]:
    """The signals of ``names`` as declared: ``(signal, values)`` for an enumerated
    one (at the place of its first value), ``(name, None)`` for a pure one.

    >>> declarations(["go", "x=a", "stop", "x=b"])
    [('go', None), ('x', ('a', 'b')), ('stop', None)]
    """
    out: list[tuple[str, tuple[str, ...] | None]] = []
    values: dict[str, list[str]] = {}
    for n in names:
        parts = split(n)
        if parts is None:
            out.append((n, None))
        elif parts[0] in values:
            values[parts[0]].append(parts[1])
        else:
            values[parts[0]] = [parts[1]]
            out.append((parts[0], ()))
    return [(s, tuple(values[s]) if v is not None else None) for s, v in out]


def values_of(names: Iterable[str]) -> list[str]:
    """The values of the valued names among ``names``, in order.

    >>> values_of(["x=a", "go", "x=c d"])
    ['a', 'c d']
    """
    return [n.partition("=")[2] for n in names if is_valued(n)]


def is_valid_symbol(symbol: Iterable[str]) -> bool:
    """At most one valued name per enumerated signal."""
    return conflict(symbol) is None


def conflict(symbol: Iterable[str]) -> tuple[str, str] | None:
    """Two names of ``symbol`` that give one signal two values, or None."""
    seen: dict[str, str] = {}
    for n in sorted(symbol):
        parts = split(n)
        if parts is not None:
            if parts[0] in seen:
                return seen[parts[0]], n
            seen[parts[0]] = n
    return None


def symbols(names: Sequence[str]) -> Iterator[frozenset[str]]:
    """Every valid input symbol over ``names``: each pure signal absent or present,
    each enumerated signal absent or present with one of its values. The absent
    symbol comes first; the first names vary fastest."""
    choices: list[tuple[tuple[str, ...], ...]] = []
    done: set[str] = set()
    for n in names:
        sig = signal_of(n)
        if sig in done:
            continue
        done.add(sig)
        if is_valued(n):
            choices.append(((), *((v,) for v in names
                                  if signal_of(v) == sig and is_valued(v))))
        else:
            choices.append(((), (n,)))
    for combo in itertools.product(*reversed(choices)):
        yield frozenset(itertools.chain.from_iterable(combo))


def count_symbols(names: Sequence[str]) -> int:
    """How many valid input symbols there are over ``names``."""
    total = 1
    for values in groups(names).values():
        total *= len(values) + 1
    pure = sum(1 for n in names if not is_valued(n))
    return total << pure


class Exclusion:
    """The exclusive groups of some signals, in a bit numbering of them.

    ``mates[b]`` is the mask of the other names in the group of bit ``b`` (0 for a pure
    signal). A cube (``pos`` present, ``neg`` absent) is *closed* when every group with a
    present name has all its other names absent; the intersection of two closed cubes
    is empty exactly when ``pos & neg`` of their union is non-zero, as for pure signals.

    >>> ex = Exclusion({"go": 0, "x=a": 1, "x=b": 2, "x=c": 3})
    >>> ex.close(0b0010, 0)   # x=a present: x=b and x=c absent
    (2, 12)
    >>> ex.valid_pos(0b0110), ex.any
    (False, True)
    """

    def __init__(self, bits: Mapping[str, int]):
        members: dict[str, int] = {}
        for name, b in bits.items():
            if is_valued(name):
                members[signal_of(name)] = members.get(signal_of(name), 0) | 1 << b
        self.group_masks = tuple(m for m in members.values() if m & (m - 1))
        self.mates: dict[int, int] = {}
        for m in self.group_masks:
            rest = m
            while rest:
                b = rest & -rest
                self.mates[b] = m & ~b
                rest ^= b
        self.any = bool(self.mates)

    def close(self, pos: int, neg: int) -> tuple[int, int]:
        """The cube with, for each present valued name, its mates made absent."""
        if not self.any:
            return pos, neg
        rest = pos
        while rest:
            b = rest & -rest
            neg |= self.mates.get(b, 0)
            rest ^= b
        return pos, neg

    def add_present(self, bit: int, neg: int) -> int:
        """``neg`` after making the single bit ``bit`` present."""
        return neg | self.mates.get(bit, 0)

    def valid_pos(self, pos: int) -> bool:
        """At most one present name per group."""
        for m in self.group_masks:
            x = pos & m
            if x & (x - 1):
                return False
        return True


__all__ = [
    "Exclusion",
    "conflict",
    "count_symbols",
    "declarations",
    "groups",
    "is_valid_symbol",
    "is_valued",
    "name_text",
    "quoted_value",
    "signal_of",
    "split",
    "symbol_text",
    "symbols",
    "value_text",
    "valued",
    "values_of",
]
