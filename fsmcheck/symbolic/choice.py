"""Which engine decides invariants: ``--engine explicit|bmc|induction|pdr|auto``.

Kept apart from :mod:`.engines` so that choosing an engine does not load z3.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Literal

Engine = Literal["explicit", "bmc", "induction", "pdr", "auto"]
ENGINES: tuple[Engine, ...] = ("explicit", "bmc", "induction", "pdr", "auto")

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
