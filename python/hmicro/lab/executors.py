"""One executor interface for independent forward runs (a sweep's points, a fit's Jacobian
columns, the starts of a multi-start fit).

``executor=`` of :func:`hmicro.fit` and :func:`hmicro.sweep` accepts

* ``None`` or ``"processes"``: local processes (``concurrent.futures.ProcessPoolExecutor``,
  one per CPU), started for the call and shut down after it; nothing extra to install;
* ``"serial"`` (or ``1``): in this process;
* an int ``n > 1``: ``n`` local processes;
* a ``concurrent.futures.Executor`` of your own (kept open);
* a ``dask.distributed.Client`` (the ``dask`` extra), or a scheduler address
  ``"tcp://HOST:PORT"``: the same call on a Dask LocalCluster or a cluster of many machines.

Small runs are batched: the items go in contiguous batches, by default four per worker, so
that each task is much longer than its scheduling cost. Every run is a deterministic
function of its input, computed by the same compiled kernel wherever it runs, and the
results come back in the order of the items: serial, process and Dask results are
bit-identical.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import sys
from typing import Any, Callable, Sequence

from .._progress import Progress

__all__ = ["Executor", "SerialExecutor", "ProcessExecutor", "FuturesExecutor",
           "DaskExecutor", "get_executor", "progress_enabled"]


def progress_enabled(progress: bool | None) -> bool:
    """``progress`` as given, or (None) on when standard error is a terminal."""
    if progress is None:
        try:
            return sys.stderr.isatty()
        except (AttributeError, ValueError):
            return False
    return bool(progress)


def _run_batch(fn: Callable, batch: Sequence) -> list:
    return [fn(item) for item in batch]


def _batches(items: Sequence, nbatch: int) -> list[list]:
    n = len(items)
    nbatch = max(1, min(nbatch, n))
    size, extra = divmod(n, nbatch)
    out, i = [], 0
    for b in range(nbatch):
        k = size + (1 if b < extra else 0)
        out.append(list(items[i:i + k]))
        i += k
    return out


class Executor:
    """Runs ``fn(item)`` for every item and returns the results in the items' order.

    Subclasses define :meth:`_submit_batches`. ``workers`` is the parallelism used to size
    the batches; ``name`` describes the executor in reports.
    """

    workers: int = 1
    name: str = "serial"

    def map(self, fn: Callable, items: Sequence, batch: int | None = None,
            progress: bool | None = False, label: str = "") -> list:
        """Results of ``fn`` over ``items`` (ordered). ``batch``: items per task (default:
        ``len(items)`` over four tasks per worker). ``fn`` must be picklable (a module-level
        function) for processes and Dask."""
        items = list(items)
        if not items:
            return []
        if batch is None:
            nb = 4*self.workers if self.workers > 1 else 1
        else:
            nb = -(-len(items)//max(1, int(batch)))
        batches = _batches(items, nb)
        bar = Progress(len(items), enabled=progress_enabled(progress), label=label or "hmicro")
        try:
            results = self._run(fn, batches, bar)
        finally:
            bar.close()
        return [r for b in results for r in b]

    def _run(self, fn, batches, bar) -> list[list]:
        raise NotImplementedError

    def close(self) -> None:
        """Release what this object started (nothing for executors it was given)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SerialExecutor(Executor):
    """Everything in this process, one item after the other."""

    def _run(self, fn, batches, bar):
        out, done = [], 0
        for b in batches:
            out.append(_run_batch(fn, b))
            done += len(b)
            bar.update(done)
        return out


class FuturesExecutor(Executor):
    """A ``concurrent.futures.Executor`` (processes or threads) given by the caller."""

    def __init__(self, pool: cf.Executor, workers: int | None = None, own: bool = False):
        self.pool = pool
        self.workers = int(workers or getattr(pool, "_max_workers", None) or os.cpu_count() or 1)
        self.name = f"{type(pool).__name__} ({self.workers} workers)"
        self._own = own

    def _run(self, fn, batches, bar):
        futs = {self.pool.submit(_run_batch, fn, b): i for i, b in enumerate(batches)}
        out: list = [None]*len(batches)
        done = 0
        for f in cf.as_completed(futs):
            i = futs[f]
            out[i] = f.result()
            done += len(batches[i])
            bar.update(done)
        return out

    def close(self):
        if self._own:
            self.pool.shutdown(wait=True, cancel_futures=True)


class ProcessExecutor(FuturesExecutor):
    """Local processes (``ProcessPoolExecutor``), ``workers`` of them (default: the CPUs).

    The workers are forked from this process when it runs a single thread (fast, and a
    script needs no ``if __name__ == "__main__":`` guard); otherwise (a process holding a
    Dask client, say) they start from a fork server that has imported hmicro and scipy's
    optimize and stats once, which is safe with threads (a script then needs the guard, as
    for any spawned process)."""

    def __init__(self, workers: int | None = None):
        import threading
        n = int(workers or os.cpu_count() or 1)
        methods = multiprocessing.get_all_start_methods()
        if "fork" in methods and threading.active_count() == 1:
            ctx = multiprocessing.get_context("fork")
        elif "forkserver" in methods:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(["hmicro", "scipy.optimize", "scipy.stats"])
        else:
            ctx = multiprocessing.get_context("spawn")
        super().__init__(cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx), n, own=True)
        self.name = f"local processes ({n} workers)"


class DaskExecutor(Executor):
    """A ``dask.distributed.Client`` (LocalCluster or a remote scheduler)."""

    def __init__(self, client, own: bool = False):
        self.client = client
        try:
            nw = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
        except Exception:                        # pragma: no cover - exotic clients
            nw = 1
        self.workers = max(1, int(nw))
        self.name = f"Dask {getattr(client, 'scheduler', None) and client.scheduler.address} " \
                    f"({self.workers} worker threads)"
        self._own = own

    def _run(self, fn, batches, bar):
        from distributed import as_completed
        futs = [self.client.submit(_run_batch, fn, b, pure=False) for b in batches]
        index = {f.key: i for i, f in enumerate(futs)}
        out: list = [None]*len(batches)
        done = 0
        for f in as_completed(futs):
            i = index[f.key]
            out[i] = f.result()
            done += len(batches[i])
            bar.update(done)
        return out

    def close(self):
        if self._own:
            self.client.close()


def _is_dask_client(obj) -> bool:
    return all(hasattr(obj, a) for a in ("submit", "gather", "scheduler_info"))


def get_executor(executor: Any = None) -> tuple[Executor, bool]:
    """(Executor, owned) for an ``executor=`` argument (see the module docstring); ``owned``
    says whether the caller must close it."""
    if isinstance(executor, Executor):
        return executor, False
    if executor is None or executor == "processes":
        n = os.cpu_count() or 1
        return (ProcessExecutor(n), True) if n > 1 else (SerialExecutor(), True)
    if executor == "serial" or (isinstance(executor, int) and not isinstance(executor, bool)
                                and executor <= 1):
        if isinstance(executor, int) and executor < 1:
            raise ValueError(f"executor: a number of workers must be >= 1, got {executor}")
        return SerialExecutor(), True
    if isinstance(executor, int) and not isinstance(executor, bool):
        return ProcessExecutor(executor), True
    if isinstance(executor, str) and "://" in executor:
        try:
            from distributed import Client
        except ImportError:
            raise ImportError("a Dask scheduler address needs the dask extra: "
                              "pip install 'hmicro[dask]'") from None
        return DaskExecutor(Client(executor), own=True), True
    if isinstance(executor, cf.Executor):
        return FuturesExecutor(executor), True
    if _is_dask_client(executor):
        return DaskExecutor(executor), True
    raise TypeError(f"executor must be None, 'serial', 'processes', a number of workers, a "
                    f"concurrent.futures.Executor, a dask.distributed.Client or a scheduler "
                    f"address 'tcp://HOST:PORT'; got {executor!r}")
