"""Fairness constraints: which infinite runs count.

A ``fair GUARD`` declaration keeps only the runs on which ``GUARD`` holds at infinitely
many positions (reactions). Without any, every infinite run is fair. Both LTL (as extra
acceptance conditions of the product) and CTL (fair ``EG``) read them from here.

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> Fairness((Signal("isCar"),)).describe()
'fair runs only (isCar infinitely often)'
"""

from __future__ import annotations

from dataclasses import dataclass

from ..model import expr as E


@dataclass(frozen=True, slots=True)
class Fairness:
    """The guards that must each hold infinitely often on a run that counts."""

    guards: tuple[E.Expr, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.guards)

    def describe(self) -> str:
        """How a message says which runs were considered."""
        if not self.guards:
            return "every infinite run"
        shown = ", ".join(E.to_text(g) for g in self.guards)
        return f"fair runs only ({shown} infinitely often)"
