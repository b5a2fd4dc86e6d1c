"""``--workers N|auto`` and ``--scheduler ADDRESS|local:N``: searches on several workers.

The searches of ``never``, ``always`` and ``reachable`` checks and of ``fsmcheck info``
run partitioned (fsmcheck/engine/parallel.py, docs/parallel.md) on N forked worker
processes, or on the workers of a Dask cluster; every other search runs on one worker,
and the command says so in a note.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager

from ..engine.workers import AUTO_STATES, Workers, use_workers
from ..errors import Diagnostic, FsmError
from .terminal import progress, verbosity


def add_worker_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", default="auto", metavar="N|auto",
                   help="search with N workers (never/always/reachable, safety ltl "
                        "and info; the same verdicts and counterexamples): up to 2^26 "
                        "possible states this process and N-1 worker processes sharing "
                        "its memory, else N worker processes owning states by a hash. "
                        "auto (the default): one per core, for spaces of 10^6 to 2^26 "
                        "packed states")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS|local:N",
                   help="search on the workers of the Dask cluster at ADDRESS "
                        "(tcp://host:8786), or of a LocalCluster of N processes started "
                        "here (local:N); needs the dask extra")


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextmanager
def workers_of(args: argparse.Namespace, note: bool = True) -> Iterator[Workers]:
    """The workers the options ask for, for the searches inside the block (a Dask
    cluster is opened for the block and closed after it); with ``note``, a note at the
    end says which searches ran partitioned (when any search asked).

    Raises
    ------
    FsmError
        For a number of workers that is not one, or a scheduler that cannot be reached.
    """
    raw = str(getattr(args, "workers", "auto")).strip().lower()
    scheduler = getattr(args, "scheduler", None)
    auto = raw == "auto"
    if not auto and (not raw.isdigit() or int(raw) < 1):
        raise FsmError(Diagnostic(f"--workers must be a number of workers (1 or more) or "
                                  f"auto, got {raw!r}"))
    count = cores() if auto else int(raw)
    cluster = None
    if scheduler is not None:
        from ..engine.dask_cluster import DaskCluster

        cluster = DaskCluster(scheduler)
    workers = Workers(count, auto=auto and cluster is None, report=_report, cluster=cluster)
    try:
        with use_workers(workers):
            yield workers
    finally:
        if cluster is not None:
            cluster.close()
    if note and workers.distributed and workers.used and verbosity() >= 0:  # (not after
        # an error that stopped the command before any search)
        print(f"fsmcheck: note: {_note(workers, scheduler)}", file=sys.stderr)


def _report(line: str) -> None:
    progress(f"fsmcheck: {line}")


def _note(workers: Workers, scheduler: str | None) -> str:
    where = f"the Dask cluster {scheduler}" if scheduler is not None \
        else f"{workers.count} workers"
    parted = sum(1 for u in workers.used if u.startswith("partitioned"))
    alone = sorted({u for u in workers.used if not u.startswith("partitioned")})
    text = (f"{parted} search{'' if parted == 1 else 'es'} ran partitioned on {where}; "
            "ltl liveness, ctl, refinement and the other checks run on one worker "
            "(docs/parallel.md)")
    if alone:
        text += "; on " + "; ".join(alone)
    if workers.auto:
        text += (f"; auto: spaces under {AUTO_STATES:,} or over 2^26 packed states search "
                 "on one worker")
    return text
