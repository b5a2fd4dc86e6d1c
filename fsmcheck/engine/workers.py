"""How many workers a search may use, and where they are: ``--workers`` and ``--scheduler``.

The command line sets them for the analyses it runs (:func:`use_workers`), as it sets the
limits; :func:`~.search.explore` reads them when its caller accepts a partitioned search
(:mod:`.parallel`). This module imports nothing heavy, so reading the setting costs a
small search nothing.

Examples
--------
>>> current_workers().count
1
>>> with use_workers(Workers(4)):
...     current_workers().distributed
True
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Any

from ..errors import Diagnostic, FsmError

AUTO_STATES = 1_000_000  # --workers auto: a space this large (packed) is searched in parallel


@dataclass(frozen=True, slots=True)
class Workers:
    """``count`` local worker processes (1: the single search), or an open Dask
    ``cluster`` (``--scheduler``), one partition per Dask worker.

    ``report`` receives the partitioned search's progress line (memory per worker, bytes
    exchanged per level); ``used`` records each search that ran partitioned (how many
    partitions, on what), so that the command line can say which searches did.
    """

    count: int = 1
    auto: bool = False  # --workers auto: ``count`` workers, for large spaces only
    report: Callable[[str], None] | None = None
    cluster: Any = None  # an open Dask cluster (.dask_cluster.DaskCluster) for --scheduler
    used: list[str] = field(default_factory=list)

    @property
    def distributed(self) -> bool:
        """Whether searches that accept it run partitioned."""
        return self.cluster is not None or self.count > 1

    def wanted(self, packed_size: int) -> bool:
        """Whether a search of a space of ``packed_size`` possible states runs partitioned:
        always when asked for explicitly; with ``auto`` only for spaces large enough to
        pay back the start of the worker processes and small enough for the shared-memory
        search (:func:`.shared.takes_size`), whose limits hold as the single search's,
        chunk by chunk (the owners' partitions test memory between levels, and on one
        machine are slower than the shared memory)."""
        if not self.distributed:
            return False
        if not self.auto:
            return True
        if packed_size < AUTO_STATES:
            return False
        from .shared import takes_size

        return takes_size(packed_size)


_WORKERS: ContextVar[Workers | None] = ContextVar("fsmcheck_workers", default=None)


def current_workers() -> Workers:
    """The workers searches may use (set by the command line with :func:`use_workers`)."""
    return _WORKERS.get() or Workers()


@contextmanager
def use_workers(workers: Workers) -> Iterator[None]:
    """Searches inside the ``with`` block may use ``workers``."""
    token = _WORKERS.set(workers)
    try:
        yield
    finally:
        _WORKERS.reset(token)


def start(parts: int, target: Callable[..., None], args: Callable[[int, Any], tuple[Any, ...]],
          name: str) -> tuple[list[Any], list[Any]]:
    """Fork ``parts`` worker processes running ``target(*args(p, connection))``, each with
    a duplex connection to the caller; returns the caller's ends and the processes. The
    caller's objects are frozen for the fork (:func:`gc.freeze`), so that the workers'
    copies of them stay shared pages."""
    import gc
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    control: list[Any] = []
    processes: list[Any] = []
    gc.freeze()
    try:
        for p in range(parts):
            mine, theirs = ctx.Pipe(duplex=True)
            w = ctx.Process(target=_deaf, args=(target, *args(p, theirs)), daemon=True,
                            name=f"{name}-{p}")
            w.start()
            theirs.close()
            control.append(mine)
            processes.append(w)
    finally:
        gc.unfreeze()
    return control, processes


def _deaf(target: Callable[..., None], *args: Any) -> None:
    """A worker process's life: ``target(*args)``, deaf to Ctrl-C (SIGINT reaches the
    whole process group; the driver, interrupted, stops its workers itself, and a
    worker must not die printing a traceback)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    target(*args)


@dataclass(slots=True)
class Goals:
    """What a partitioned search's driver made of the goals found: each one is decided
    by ``accept`` (True: the goal; False: not, and the search goes on past it; None:
    not, nor any later one) in the order the single search meets them; without
    ``accept`` every goal is the goal. The shared-memory search's merge asks it
    (:func:`.vector.continue_search`); the owners' partitions are told ``turned_down``
    (their ``again`` step) when one was not."""

    accept: Callable[[int], bool | None] | None = None
    rejected: list[int] = field(default_factory=list)
    looking: bool = True  # whether goals are still looked for

    def accepts(self, code: int) -> bool:
        """Whether the goal found at ``code`` is the goal; when not, it is turned down."""
        verdict = True if self.accept is None else self.accept(code)
        if verdict:
            return True
        if verdict is None:
            self.looking = False
        else:
            self.rejected.append(code)
        return False

    def first_of(self, initial: Sequence[int], state_goal: Callable[[int], bool] | None
                 ) -> int | None:
        """The position of the first initial state that is the goal (None: none is)."""
        for k, code in enumerate(initial):
            if self.looking and state_goal is not None and state_goal(code) \
                    and self.accepts(code):
                return k
        return None

    @property
    def turned_down(self) -> tuple[list[int], bool]:
        return self.rejected, self.looking

    @property
    def changed(self) -> bool:
        """Whether some goal was turned down."""
        return bool(self.rejected) or not self.looking


def worker_memory(budget: Any, parts: int) -> int | None:
    """Each of ``parts`` worker processes' share of the memory limit of ``budget`` (a
    :class:`.limits.Budget`): what the driver does not hold now, shared out equally
    (None: no limit). A worker tests it while it builds a chunk's reactions, where the
    driver, which tests the whole between levels, cannot look."""
    limit: int | None = budget.limits.max_memory
    if limit is None:
        return None
    from .limits import resident_memory

    return max(1, (limit - resident_memory()) // parts)


def messages(control: Any) -> Iterator[Any]:
    """A worker process's messages from the driver through ``control``, until the
    driver says stop (None) or is gone."""
    while True:
        try:
            message = control.recv()
        except EOFError:
            return
        if message is None:
            return
        yield message


class WorkerDied(FsmError, RuntimeError):
    """A worker process of a partitioned search is gone: killed by a signal, or by the
    system for want of memory. Not an internal error: the command says so, exit 2."""

    def __init__(self) -> None:
        super().__init__(Diagnostic(
            "a worker process of the partitioned search died (killed by a signal, or by "
            "the system for want of memory)",
            hint="--workers 1 searches in this process alone; --max-memory bounds what "
                 "the workers hold"))


def tell(conn: Any, message: Any) -> None:
    """Send ``message`` to a worker process through ``conn``.

    Raises
    ------
    WorkerDied
        When the worker is gone.
    """
    try:
        conn.send(message)
    except (BrokenPipeError, ConnectionResetError, EOFError):
        raise WorkerDied() from None


def answer(conn: Any) -> Any:
    """What a worker process of a partitioned search answered through ``conn`` (a
    :class:`multiprocessing.connection.Connection`): its value, after ``"ok"``.

    Raises
    ------
    WorkerDied
        When the worker is gone.
    RuntimeError
        When it failed (its error, as it reported it).
    """
    try:
        status, value = conn.recv()
    except (EOFError, ConnectionResetError):
        raise WorkerDied() from None
    if status != "ok":
        raise RuntimeError(f"a worker of the partitioned search failed: {value}")
    return value


def stop(control: Sequence[Any], processes: Sequence[Any]) -> None:
    """Tell each worker process to stop (None through its ``control`` connection), wait
    for it (terminate one that does not stop), and close the connections."""
    for conn in control:
        with contextlib.suppress(OSError):
            conn.send(None)
    for w in processes:
        w.join(timeout=5)
        if w.is_alive():  # pragma: no cover - a worker that does not stop
            w.terminate()
            w.join()
    for conn in control:
        conn.close()
