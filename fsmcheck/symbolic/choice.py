"""Which engine decides invariants: ``--engine explicit|bmc|induction|pdr|bdd|auto``.

Kept apart from :mod:`.engines` so that choosing an engine does not load z3 (nor dd).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Literal

Engine = Literal["explicit", "bmc", "induction", "pdr", "bdd", "auto"]
ENGINES: tuple[Engine, ...] = ("explicit", "bmc", "induction", "pdr", "bdd", "auto")

_ENGINE: ContextVar[Engine] = ContextVar("fsmcheck_engine", default="explicit")


def current_engine() -> Engine:
    """The engine invariants are checked with (set by ``--engine``)."""
    return _ENGINE.get()


@contextmanager
def use_engine(engine: Engine) -> Iterator[None]:
    """Check invariants with ``engine`` inside the ``with`` block."""
    token = _ENGINE.set(engine)
    try:
        yield
    finally:
        _ENGINE.reset(token)


_PROGRESS: ContextVar[Callable[[str], None] | None] = ContextVar("fsmcheck_bdd_progress",
                                                                 default=None)


def current_progress() -> Callable[[str], None] | None:
    """Where the BDD engine reports its progress lines (its figures: depth, states,
    nodes, reorderings), set by the command line; None: nowhere."""
    return _PROGRESS.get()


@contextmanager
def use_progress(report: Callable[[str], None]) -> Iterator[None]:
    """Send the BDD engine's progress lines to ``report`` inside the ``with`` block."""
    token = _PROGRESS.set(report)
    try:
        yield
    finally:
        _PROGRESS.reset(token)
