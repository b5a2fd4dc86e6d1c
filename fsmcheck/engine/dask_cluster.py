"""The partitioned search on a Dask cluster (``--scheduler``): one partition per worker.

The only module of fsmcheck that imports Dask (``dask.distributed``, the optional extra
``dask``), and only when a cluster is opened, so no other command pays for the import.

Each partition (:class:`.parallel.Partition`) lives on its Dask worker for the whole
search, in this module's table of partitions in the worker's process: nothing of it
goes back to the client between levels. A step of a level is one task per partition,
pinned to that partition's worker; a step that exchanges returns its parcels, one per
destination, and each parcel becomes a future of its own (a task on the same worker
that picks it out), given to the destination's next task: Dask moves it from worker to
worker, never through the client, which gathers only the steps' small summaries. That
is the frontier exchange as a shuffle of numpy arrays between Dask workers.

``--scheduler local:N`` starts a ``LocalCluster`` of N worker processes (one thread
each) on this machine for the command; any other address joins a running scheduler
(``tcp://host:8786``), whose workers must have fsmcheck installed.
"""

from __future__ import annotations

import logging
import uuid
from collections.abc import Sequence
from typing import Any

from ..errors import Diagnostic, FsmError
from .parallel import EXCHANGING, Partition, Step, Summary, Task

CONNECT_TIMEOUT = 30  # seconds to reach a scheduler given by --scheduler ADDRESS

_PARTITIONS: dict[tuple[str, int], Partition] = {}  # on a worker: its partitions, by search
_OUTBOX: dict[tuple[str, int], list[Any]] = {}  # and the parcels of their last step


class DaskCluster:
    """An open Dask cluster for the searches of one command: a client and its workers."""

    def __init__(self, scheduler: str):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise FsmError(Diagnostic(
                "--scheduler needs Dask, which is not installed", None,
                hint="pip install 'fsmcheck[dask]' (dask and distributed)")) from None
        self.cluster: Any = None
        if scheduler.startswith("local:"):
            count = scheduler.removeprefix("local:")
            if not count.isdigit() or int(count) < 1:
                raise FsmError(Diagnostic(f"--scheduler local:N needs a number of workers "
                                          f"N >= 1, got {scheduler!r}"))
            self.cluster = LocalCluster(n_workers=int(count), threads_per_worker=1,
                                        processes=True, dashboard_address=":0", host="127.0.0.1",
                                        silence_logs=logging.ERROR)  # type: ignore[no-untyped-call]
            self.client: Any = Client(self.cluster)  # type: ignore[no-untyped-call]
        else:
            try:
                self.client = Client(scheduler, timeout=CONNECT_TIMEOUT)  # type: ignore[no-untyped-call]
            except (OSError, TimeoutError, ValueError) as err:
                raise FsmError(Diagnostic(f"cannot reach the Dask scheduler at "
                                          f"{scheduler!r}: {err}")) from None
        self.workers: list[str] = sorted(self.client.scheduler_info()["workers"])
        if not self.workers:
            self.close()
            raise FsmError(Diagnostic(f"the Dask scheduler at {scheduler!r} has no workers"))
        self.parts = len(self.workers)

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class DaskExchange:
    """The partitions of one search on the workers of ``cluster`` (module docstring)."""

    kind = "dask"

    def __init__(self, task: Task, cluster: DaskCluster):
        self.client, self.workers = cluster.client, cluster.workers
        self.parts = len(self.workers)
        if task.parts != self.parts:
            raise ValueError("one partition per Dask worker")
        self.search = uuid.uuid4().hex
        self.inbox: list[list[Any]] = [[] for _ in self.workers]  # parcel futures
        shared = self.client.scatter(task, broadcast=True)
        self.client.gather([self._submit(p, _start, self.search, shared, p)
                            for p in range(self.parts)])

    def _submit(self, part: int, fn: Any, *args: Any) -> Any:
        return self.client.submit(fn, *args, workers=[self.workers[part]],
                                  allow_other_workers=False, pure=False)

    def run(self, steps: Sequence[Step]) -> list[list[Summary]]:
        return [self._call(method, args) for method, args in steps]

    def _call(self, method: str, args: tuple[Any, ...]) -> list[Summary]:
        steps = [self._submit(p, _step, self.search, p, method, tuple(args),
                              *self.inbox[p]) for p in range(self.parts)]
        self.inbox = [[] for _ in self.workers]
        if method in EXCHANGING:  # each parcel a future, on its sender until needed
            for p, step in enumerate(steps):
                for q in range(self.parts):
                    self.inbox[q].append(self._submit(p, _parcel, self.search, p, q, step))
        summaries: list[Summary] = self.client.gather(steps)
        return summaries

    def call_one(self, part: int, method: str, *args: Any) -> Summary:
        summary: Summary = self.client.gather(
            self._submit(part, _step, self.search, part, method, args))
        return summary

    def close(self) -> None:
        self.inbox = []
        self.client.gather([self._submit(p, _stop, self.search, p)
                            for p in range(self.parts)])


# -- on the workers -----------------------------------------------------------------------

def _start(search: str, task: Task, part: int) -> None:
    _PARTITIONS[search, part] = Partition(task, part)


def _step(search: str, part: int, method: str, args: tuple[Any, ...],
          *inbox: Any) -> Summary:
    """One step on this worker's partition, after delivering the parcels sent to it;
    the parcels it posts wait in the worker's outbox for :func:`_parcel`."""
    partition = _PARTITIONS[search, part]
    if inbox:
        partition.deliver(list(inbox))
    summary: Summary
    summary, parcels = getattr(partition, method)(*args)
    if method in EXCHANGING:
        _OUTBOX[search, part] = parcels if parcels is not None else [()] * partition.parts
    return summary


def _parcel(search: str, part: int, q: int, _step: Summary) -> Any:
    """The parcel for partition ``q`` of the last step (``_step``: that step's summary,
    so that this runs after it)."""
    box = _OUTBOX[search, part]
    parcel, box[q] = box[q], ()
    return parcel


def _stop(search: str, part: int) -> None:
    _PARTITIONS.pop((search, part), None)
    _OUTBOX.pop((search, part), None)
