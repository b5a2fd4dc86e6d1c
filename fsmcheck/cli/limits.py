"""The limit options every searching sub-command takes, and their :class:`Limits`.

``--max-states N``, ``--timeout SECONDS`` and ``--max-memory SIZE|none`` stop a search
with the verdict unknown (exit code 3) and what was explored; progress goes to stderr
every second. Without ``--max-memory`` the default guard holds
(:func:`~fsmcheck.engine.limits.default_memory_guard`): 80% of the memory available at
start, so that a search too large for the machine ends with its statistics instead of
swapping.
"""

from __future__ import annotations

import argparse

from ..engine.limits import (
    AVAILABLE_VARIABLE,
    GUARD_SHARE,
    LimitReached,
    Limits,
    default_memory_guard,
    format_size,
    parse_size,
)
from ..errors import Diagnostic, FsmError
from .terminal import progress

MEMORY_HELP = (
    "stop when the process's resident memory passes SIZE (K, M, G suffixes; verdict "
    f"unknown, exit 3). Default: a guard at {GUARD_SHARE * 100:.0f}%% of the memory "
    f"available at start (MemAvailable; {AVAILABLE_VARIABLE}=SIZE pretends SIZE is "
    "available), so that a search too large ends before the machine swaps; 'none' turns "
    "it off")


def add_limit_options(p: argparse.ArgumentParser, *, states: str | None = None,
                      default_states: int | None = None) -> None:
    """``--max-states``, ``--timeout`` and ``--max-memory`` (``states``: what
    ``--max-states`` counts, when not states)."""
    counted = states or ("stop a search after N states (verdict unknown, exit 3)")
    p.add_argument("--max-states", type=int, default=default_states, metavar="N",
                   help=counted)
    p.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                   help="stop a search after SECONDS (verdict unknown, exit 3)")
    add_max_memory(p)


def add_max_memory(p: argparse.ArgumentParser) -> None:
    p.add_argument("--max-memory", default=None, metavar="SIZE", help=MEMORY_HELP)


def limits_of(args: argparse.Namespace) -> Limits:
    """The limits the options ask for, with progress on stderr for long searches.

    Raises
    ------
    FsmError
        For a limit that is not positive, or a size that is not one.
    """
    max_states = getattr(args, "max_states", None)
    timeout = getattr(args, "timeout", None)
    if max_states is not None and max_states < 1:
        raise FsmError(Diagnostic(f"--max-states must be at least 1, got {max_states}"))
    if timeout is not None and not 0 < timeout < float("inf"):
        raise FsmError(Diagnostic(f"--timeout must be a positive number of seconds, got "
                                  f"{timeout}"))
    raw = getattr(args, "max_memory", None)
    guard = raw is None
    if raw is None:
        memory = default_memory_guard()
    elif raw.strip().lower() == "none":
        memory = None
    else:
        try:
            memory = parse_size(raw)
        except ValueError:
            raise FsmError(Diagnostic(f"--max-memory must be a positive size such as 512M or "
                                      f"2G, or none, got {raw!r}")) from None
    return Limits(max_states, timeout, progress=print_progress, max_memory=memory,
                  memory_guard=guard and memory is not None)


def print_progress(states: int | None, depth: int | None, seconds: float) -> None:
    """A progress report on stderr: one line rewritten in place on a terminal, a line
    each time in a log (``-q``: none). What the work does not say (a state count, a
    depth) is left out, never shown as 0."""
    if states is None:
        at = "" if depth is None else f"depth {depth}, "
        progress(f"fsmcheck: working: {at}{seconds:,.0f} s")
        return
    rate = states / seconds if seconds > 0 else 0.0
    at = "" if depth is None else f" depth {depth},"
    progress(f"fsmcheck: exploring: {states:,} states,{at} {rate:,.0f} states/s")


def stopped_text(stop: LimitReached) -> str:
    """``stopped at the time limit (--timeout) after 1,024 states, depth 9, in 1.00 s,
    212.0 MB resident``: a limit that ended a command's work, with its statistics."""
    stats = stop.statistics()
    return (f"stopped at {stop.budget.describe(stop.limit)} after {stats.states:,} states, "
            f"depth {stats.depth}, in {stats.seconds:.2f} s, {format_size(stats.resident)} "
            "resident")
