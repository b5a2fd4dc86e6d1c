"""``--engine auto`` on state spaces too large to enumerate: BDDs for liveness, and for
invariants a portfolio of BDD reachability and IC3 where the first answer wins.

The portfolio runs each engine in a process of its own (forked: the model is already
loaded), each under the command line's limits; the first to return ``holds`` or
``fails`` wins, and the other is terminated and joined before the result is returned
(an ``unknown`` waits for the other's answer). The traces are replayed by the engine
that found them, in its process, and replayed again here before they are returned.
Where ``fork`` is not available the engines run one after the other (BDDs first).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from typing import Any

from ..analyses.statespace import Subject, replayed
from ..engine.limits import Budget, Limits, as_budget
from ..model import expr as E
from ..model.machine import Machine
from ..results import CheckResult

Run = Callable[[], CheckResult]


def declared_size(subject: Subject) -> int:
    """Every combination of the members' modes and variable values."""
    machines = [subject] if isinstance(subject, Machine) else [m.machine for m in
                                                                 subject.members]
    out = 1
    for m in machines:
        out *= len(m.states)
        for v in m.variables:
            out *= 2 if v.is_bool else v.high - v.low + 1
    return out


def _child(run: Run, name: str, queue: Any) -> None:
    try:
        queue.put((name, run()))
    except Exception as err:  # the parent reports it as unknown, and waits for the other
        queue.put((name, CheckResult("unknown", f"{name} stopped: {err!r}")))


def first_answer(subject: Subject, runs: dict[str, Run]) -> tuple[str, CheckResult]:
    """The first conclusive result of ``runs`` (name -> engine), the losers stopped;
    if none is conclusive, the last result."""
    try:
        ctx = multiprocessing.get_context("fork")
    except ValueError:  # pragma: no cover - every Linux and macOS Python has fork
        ctx = None
    if ctx is None:
        tried = ("", CheckResult("unknown", "no engine ran"))
        for name, run in runs.items():
            tried = (name, run())
            if tried[1].status != "unknown":
                break
        return tried
    queue = ctx.Queue()
    procs = {name: ctx.Process(target=_child, args=(run, name, queue), daemon=True)
             for name, run in runs.items()}
    for p in procs.values():
        p.start()
    last: tuple[str, CheckResult] = ("", CheckResult("unknown", "no engine answered"))
    try:
        for _ in procs:
            name, r = queue.get()
            last = (name, r)
            if r.status != "unknown":
                break
    finally:
        for p in procs.values():
            if p.is_alive():
                p.terminate()
        for p in procs.values():
            p.join()
        queue.close()
    name, r = last
    if r.counterexample is not None:
        replayed(subject, r.counterexample)
    return name, r


def check_never_portfolio(subject: Subject, guard: E.Expr, limits: Limits | Budget | None,
                          text: str | None, symbolic: Run) -> CheckResult:
    """``never`` by BDD reachability and ``symbolic`` (bmc, then pdr) at once."""
    from .bdd_reach import check_never_bdd
    from .engines import with_auto_note

    budget = as_budget(limits)
    size = declared_size(subject)
    name, r = first_answer(subject, {
        "bdd": lambda: check_never_bdd(subject, guard, budget, text),
        "bmc, then pdr": symbolic})
    return with_auto_note(r, f"a portfolio of bdd and of bmc then pdr for {size:.2e} "
                             f"states; {name or 'neither'} answered first")


def check_ctl_auto(subject: Subject, run_explicit: Run, run_bdd: Run) -> CheckResult:
    """CTL under ``auto``: explicit up to :data:`~.engines.EXPLICIT_LIMIT` combinations
    of modes and values, else on BDDs (when dd is installed); the message says which."""
    from .engines import EXPLICIT_LIMIT, bdd_available, with_auto_note

    size = declared_size(subject)
    if size <= EXPLICIT_LIMIT or not bdd_available():
        return with_auto_note(run_explicit(), f"explicit, at most {size:,} states")
    return with_auto_note(run_bdd(), f"bdd for {size:.2e} states")
