"""Sets of times ``s >= 0`` as unions of intervals with exact rational ends.

Along a constant-rate flow every comparison ``a + b·s OP 0`` holds on an interval of
``s``; a guard (and, or, not of comparisons and input events) holds on a finite union
of intervals. The first instant at which a guard holds is then exact.

>>> half = TimeSet.where(Fraction(-2), Fraction(1), ">=")     # s >= 2
>>> str(half), str(half.complement())
('[2, inf)', '[0, 2)')
>>> half.first(Fraction(0))
(Fraction(2, 1), True)
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from ..model.hybrid import CmpOp, compare, number_text

_FLIP: dict[CmpOp, CmpOp] = {"<=": ">=", "<": ">", ">=": "<=", ">": "<", "==": "==",
                             "!=": "!="}


@dataclass(frozen=True, slots=True)
class Interval:
    """From ``lo`` to ``hi`` (None: unbounded), each end in the set or not."""

    lo: Fraction
    lo_in: bool
    hi: Fraction | None
    hi_in: bool

    @property
    def empty(self) -> bool:
        if self.hi is None:
            return False
        return self.hi < self.lo or (self.hi == self.lo and not (self.lo_in and self.hi_in))

    def __str__(self) -> str:
        hi = "inf)" if self.hi is None else number_text(self.hi) + ("]" if self.hi_in else ")")
        return ("[" if self.lo_in else "(") + number_text(self.lo) + ", " + hi


ZERO = Fraction(0)


@dataclass(frozen=True, slots=True)
class TimeSet:
    """Disjoint intervals of ``[0, inf)`` in increasing order."""

    parts: tuple[Interval, ...]

    @staticmethod
    def everything() -> TimeSet:
        return TimeSet((Interval(ZERO, True, None, False),))

    @staticmethod
    def nothing() -> TimeSet:
        return TimeSet(())

    @staticmethod
    def points(times: list[Fraction]) -> TimeSet:
        return TimeSet(tuple(Interval(t, True, t, True) for t in sorted(set(times)) if t >= 0))

    @staticmethod
    def where(a: Fraction, b: Fraction, op: CmpOp) -> TimeSet:
        """The ``s >= 0`` with ``a + b·s OP 0``."""
        if b == 0:
            return TimeSet.everything() if compare(a, op) else TimeSet.nothing()
        root = -a / b
        if b < 0:
            op = _FLIP[op]  # a + b·s OP 0  <=>  s FLIP(OP) root
        if op == "==":
            return TimeSet.points([root])
        if op == "!=":
            return TimeSet.points([root]).complement()
        if op in ("<=", "<"):
            return TimeSet._clip(Interval(ZERO, True, root, op == "<="))
        return TimeSet._clip(Interval(root, op == ">=", None, False))

    @staticmethod
    def _clip(i: Interval) -> TimeSet:
        if i.lo < 0:
            i = Interval(ZERO, True, i.hi, i.hi_in)
        return TimeSet(() if i.empty else (i,))

    def complement(self) -> TimeSet:
        out: list[Interval] = []
        lo, lo_in = ZERO, True
        for p in self.parts:
            gap = Interval(lo, lo_in, p.lo, not p.lo_in)
            if not gap.empty:
                out.append(gap)
            if p.hi is None:
                return TimeSet(tuple(out))
            lo, lo_in = p.hi, not p.hi_in
        out.append(Interval(lo, lo_in, None, False))
        return TimeSet(tuple(i for i in out if not i.empty))

    def intersect(self, other: TimeSet) -> TimeSet:
        out: list[Interval] = []
        for p in self.parts:
            for q in other.parts:
                lo, lo_in = max((p.lo, p.lo_in), (q.lo, q.lo_in), key=lambda e: (e[0], not e[1]))
                if p.hi is None or q.hi is None:
                    hi, hi_in = (q.hi, q.hi_in) if p.hi is None else (p.hi, p.hi_in)
                else:
                    hi, hi_in = min((p.hi, p.hi_in), (q.hi, q.hi_in), key=lambda e: (e[0], e[1]))
                i = Interval(lo, lo_in, hi, hi_in)
                if not i.empty:
                    out.append(i)
        return TimeSet(tuple(sorted(out, key=lambda i: (i.lo, not i.lo_in))))

    def union(self, other: TimeSet) -> TimeSet:
        return self.complement().intersect(other.complement()).complement()

    def first(self, after: Fraction) -> tuple[Fraction, bool] | None:
        """The first instant ``>= after`` in the set, and whether it is in it (False: the
        set holds only just after it, as ``x < 0`` just after x reaches 0); None if none."""
        for p in self.parts:
            if p.hi is not None and (p.hi < after or (p.hi == after and not p.hi_in)):
                continue
            if p.lo >= after:
                return p.lo, p.lo_in
            return after, True
        return None

    def holds_until(self) -> Fraction | None:
        """How long from 0 on every instant is in the set (None: forever); -1 if 0 is not."""
        if not self.parts or self.parts[0].lo != 0 or not self.parts[0].lo_in:
            return Fraction(-1)
        return self.parts[0].hi

    def __str__(self) -> str:
        return " ∪ ".join(map(str, self.parts)) or "∅"
