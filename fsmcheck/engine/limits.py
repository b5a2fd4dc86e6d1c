"""Limits that hold: states, time and resident memory, checked cheaply and often.

Every search (the engine's, the relations', the temporal logics', the symbolic engines')
gives up in the same way: a :class:`Limits` (what the command line asked for) becomes a
:class:`Budget` when the work starts, and the work calls :meth:`Budget.check` every so
often (every thousand states, between two solver calls, inside a long loop that builds a
table before the search). ``check`` reports progress when it is due and returns the
limit reached, or ``None``; :meth:`Budget.require` raises :class:`LimitReached` instead,
for code deep inside a loop. Both cost a clock read when nothing is due; the resident
memory is read from ``/proc/self/statm`` at most every :data:`MEMORY_EVERY` seconds.

The memory limit is the process's resident set, so whatever the work holds counts:
visited sets, frontier arrays and their temporaries, automata, solver state. The command
line sets one by default, :func:`default_memory_guard`, so that a search that would
exhaust the machine ends with its statistics instead of swapping or being killed.

Examples
--------
>>> b = Budget(Limits(max_states=10))
>>> b.check(states=3) is None
True
>>> b.check(states=10)
'max-states'
>>> b.describe()
'the state limit (--max-states)'
"""

from __future__ import annotations

import os
import resource
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass

# states, depth (None: not known to the work that reports), seconds elapsed
Progress = Callable[[int | None, int | None, float], None]

MEMORY_EVERY = 0.005  # seconds between two readings of the resident memory
GUARD_SHARE = 0.8  # the default guard: this share of the memory available at start
AVAILABLE_VARIABLE = "FSMCHECK_MEMORY_AVAILABLE"  # pretend this much memory is available


@dataclass(frozen=True, slots=True)
class Limits:
    """When to give up: ``None`` means no limit.

    ``max_memory`` bounds the process's resident memory in bytes; ``memory_guard`` says
    that it is the default guard (:func:`default_memory_guard`), not a ``--max-memory``
    the user chose (the messages say which). ``max_nodes`` bounds the live nodes of the
    BDD engine's manager (``--max-nodes``).
    """

    max_states: int | None = None
    timeout: float | None = None
    progress: Progress | None = None
    progress_every: float = 1.0  # seconds between progress reports
    max_memory: int | None = None
    memory_guard: bool = False
    max_nodes: int | None = None  # live BDD nodes (--engine bdd only)


LIMIT_NAMES = ("max-states", "timeout", "max-memory", "max-nodes")


class LimitReached(Exception):
    """A limit ended the work: ``limit`` is ``max-states``, ``timeout`` or ``max-memory``;
    ``states`` and ``depth`` are what was explored when it was reached."""

    def __init__(self, limit: str, budget: Budget, states: int, depth: int):
        self.limit, self.budget, self.states, self.depth = limit, budget, states, depth
        super().__init__(f"{budget.describe(limit)} after {states:,} states")

    def statistics(self) -> Statistics:
        return self.budget.statistics(self.states, self.depth, self.limit)


@dataclass(frozen=True, slots=True)
class Statistics:
    """What a search had done when it stopped (or finished)."""

    limit: str | None
    states: int
    depth: int
    seconds: float
    resident: int  # bytes of resident memory, the largest reading during the work

    def to_json(self) -> dict[str, object]:
        return {"limit": self.limit, "states": self.states, "depth": self.depth,
                "seconds": round(self.seconds, 3), "resident_memory": self.resident}


class Budget:
    """A running piece of work's limits and progress reports.

    Create one when the work starts (the timeout counts from then) and share it between
    the phases of one analysis (building tables, searching, writing out evidence), so
    that the limits bound the whole of it.
    """

    __slots__ = ("_due", "deadline", "depth", "limits", "next_report", "next_sample",
                 "peak", "reached", "start")

    def __init__(self, limits: Limits | None = None, start: float | None = None):
        self.limits = limits or Limits()
        self.start = time.monotonic() if start is None else start
        self.deadline = None if self.limits.timeout is None else self.start + self.limits.timeout
        inf = float("inf")
        self.next_report = self.start + self.limits.progress_every \
            if self.limits.progress is not None else inf
        self.next_sample = self.start if self.limits.max_memory is not None else inf
        self.peak = 0
        self.depth: int | None = None  # the depth the work gave last (for progress)
        self.reached: str | None = None
        self._due = min(self.next_report, self.next_sample,
                        inf if self.deadline is None else self.deadline)

    def check(self, states: int | None = None, depth: int | None = None) -> str | None:
        """The limit reached (``max-states``, ``timeout``, ``max-memory``) or None.

        ``states`` is how many states (pairs, nodes) the work holds, checked against
        ``max_states``; progress is reported when it is due, with ``depth`` (when the
        work does not give it, the depth it gave last). Once a limit is reached, every
        later call returns it.
        """
        if self.reached is not None:
            return self.reached
        ms = self.limits.max_states
        if ms is not None and states is not None and states >= ms:
            self.reached = "max-states"
            return self.reached
        return self.tick(states, depth)

    def tick(self, states: int | None = None, depth: int | None = None) -> str | None:
        """:meth:`check` without the state count (for a search that tests
        ``max_states`` exactly itself): time, memory and progress."""
        if self.reached is not None:
            return self.reached
        if depth is not None:
            self.depth = depth
        now = time.monotonic()
        if now < self._due:
            return None
        return self._due_now(now, states, depth)

    def _due_now(self, now: float, states: int | None, depth: int | None) -> str | None:
        limits = self.limits
        if limits.progress is not None and now >= self.next_report:
            # the depth given last goes with a state count (a pulse inside a search's
            # chunk knows its states, not its depth)
            if depth is None and states is not None:
                depth = self.depth
            limits.progress(states, depth, now - self.start)
            self.next_report = now + limits.progress_every
        if self.deadline is not None and now >= self.deadline:
            self.reached = "timeout"
        elif limits.max_memory is not None and now >= self.next_sample:
            self.next_sample = now + MEMORY_EVERY
            if self.resident() > limits.max_memory:
                self.reached = "max-memory"
        self._due = min(self.next_report, self.next_sample,
                        float("inf") if self.deadline is None else self.deadline)
        return self.reached

    def restart(self, seconds: float | None) -> None:
        """Set the timeout to ``seconds`` from now (None: none): a worker of a
        partitioned search, whose clock may not be the driver's, is told at each step
        how much time is left."""
        now = time.monotonic()
        self.deadline = None if seconds is None else now + seconds
        self._due = min(self.next_report, self.next_sample,
                        float("inf") if self.deadline is None else self.deadline)

    def require(self, states: int | None = None, depth: int | None = None) -> None:
        """:meth:`check`, raising :class:`LimitReached` when a limit is reached."""
        limit = self.check(states, depth)
        if limit is not None:
            raise LimitReached(limit, self, states or 0, depth or 0)

    def stop(self, limit: str, states: int = 0, depth: int = 0) -> LimitReached:
        """Record that ``limit`` ended the work (found by the caller's own test, e.g. an
        exact state count), and the exception that says so."""
        self.reached = limit
        return LimitReached(limit, self, states, depth)

    def room(self, more: int) -> bool:
        """Whether ``more`` bytes can still be allocated within the memory limit (before
        allocating a large array: the limit then holds for it too)."""
        if self.limits.max_memory is None:
            return True
        return self.resident() + more <= self.limits.max_memory

    def resident(self) -> int:
        """The process's resident memory now, in bytes (and remember the largest)."""
        rss = resident_memory()
        self.peak = max(self.peak, rss)
        return rss

    def remaining(self) -> float | None:
        """Seconds left before the timeout (None: no timeout), never negative: what to
        give a solver call."""
        if self.deadline is None:
            return None
        return max(0.0, self.deadline - time.monotonic())

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self.start

    def describe(self, limit: str | None = None) -> str:
        """The limit (the one reached by default) as a user reads it."""
        return limit_text(limit or self.reached, self.limits)

    def statistics(self, states: int, depth: int = 0, limit: str | None = None
                   ) -> Statistics:
        return Statistics(limit or self.reached, states, depth, self.elapsed,
                          max(self.peak, resident_memory()))


def as_budget(limits: Limits | Budget | None) -> Budget:
    """``limits`` as a budget: a budget is shared as it is, limits start a new one, and
    None starts one from :func:`current_limits` (what the command line asked for)."""
    if isinstance(limits, Budget):
        return limits
    return Budget(limits if limits is not None else current_limits())


def limit_text(limit: str | None, limits: Limits) -> str:
    """``the time limit (--timeout)``: which limit stopped a search, for messages."""
    if limit == "max-memory" and limits.memory_guard:
        size = format_size(limits.max_memory or 0)
        return (f"the memory guard ({size} resident, {GUARD_SHARE:.0%} of the memory "
                "available at start; --max-memory SIZE or none to change it)")
    return {"max-states": "the state limit (--max-states)",
            "timeout": "the time limit (--timeout)",
            "max-memory": "the memory limit (--max-memory)",
            "max-nodes": "the BDD node limit (--max-nodes)"}.get(limit or "", "a limit")


# -- the process's memory -------------------------------------------------------------------

_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096
_statm: list[int] = []  # the open /proc/self/statm, once opened


def resident_memory() -> int:
    """The resident set size of this process in bytes: ``/proc/self/statm`` where there
    is one (a read of a file kept open: a few microseconds), else the peak from
    ``getrusage``."""
    if not _statm:
        try:
            _statm.append(os.open("/proc/self/statm", os.O_RDONLY))
        except OSError:
            _statm.append(-1)
    fd = _statm[0]
    if fd >= 0:
        return int(os.pread(fd, 128, 0).split()[1]) * _PAGE
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak if sys.platform == "darwin" else peak * 1024  # bytes there, KiB here


def available_memory() -> int | None:
    """The memory the system can give without swapping (``MemAvailable`` of
    ``/proc/meminfo``), or what :data:`AVAILABLE_VARIABLE` says; None when unknown."""
    forced = os.environ.get(AVAILABLE_VARIABLE)
    if forced:
        return parse_size(forced)
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def default_memory_guard() -> int | None:
    """The resident memory the command line allows when no ``--max-memory`` is given:
    what the process holds now plus :data:`GUARD_SHARE` of the memory available
    (``FSMCHECK_MEMORY_AVAILABLE=SIZE`` pretends there is SIZE available)."""
    available = available_memory()
    if available is None:
        return None
    return resident_memory() + int(GUARD_SHARE * available)


_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def parse_size(text: str) -> int:
    """``512M`` -> bytes (``K``/``M``/``G``/``T`` are powers of 1024; ``B`` optional).

    Raises
    ------
    ValueError
        For anything but a positive size.

    >>> parse_size("1.5K"), parse_size("2GiB")
    (1536, 2147483648)
    """
    t = text.strip().upper().removesuffix("IB").removesuffix("B")
    unit = t[-1:] if t[-1:] in _UNITS else ""
    number = t[:len(t) - len(unit)]
    try:
        value = float(number)
    except ValueError:
        value = -1.0
    if not value > 0 or value == float("inf"):
        raise ValueError(f"not a positive size: {text!r}")
    return int(value * _UNITS[unit])


def format_size(n: int) -> str:
    """``1.5 GB``: a size in bytes, for messages (powers of 1024)."""
    for unit, size in (("TB", 1 << 40), ("GB", 1 << 30), ("MB", 1 << 20), ("KB", 1 << 10)):
        if n >= size:
            return f"{n / size:.1f} {unit}"
    return f"{n} bytes"


# -- the limits of the command line -----------------------------------------------------------

_LIMITS: ContextVar[Limits | None] = ContextVar("fsmcheck_limits", default=None)


def current_limits() -> Limits:
    """The limits analyses work with (set by the command line with :func:`use_limits`)."""
    return _LIMITS.get() or Limits()


@contextmanager
def use_limits(limits: Limits) -> Iterator[None]:
    """Work with ``limits`` inside the ``with`` block.

    >>> with use_limits(Limits(max_states=10)):
    ...     current_limits().max_states
    10
    """
    token = _LIMITS.set(limits)
    try:
        yield
    finally:
        _LIMITS.reset(token)
