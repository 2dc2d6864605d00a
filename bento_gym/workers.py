"""A local process pool whose workers die with their driver and whose dead workers are retried.

:func:`run_pool` calls one function on many argument tuples in worker processes, one task per
worker at a time, so the driver always knows which task a worker holds:

* A worker that dies (``os._exit``, a segfault, the OOM killer's SIGKILL) is replaced and its
  task is run again, at most ``retries`` more times; then the task is reported as failed
  (``on_failed``) and the others go on.
* Workers exit when the driver dies, even by SIGKILL: ``prctl(PR_SET_PDEATHSIG, SIGKILL)``
  on Linux, and a thread that watches the parent pid (any POSIX system) as a fallback.
* Ctrl-C or an exception in a callback stops every worker before it propagates.
"""

from __future__ import annotations

import contextlib
import ctypes
import gc
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from multiprocessing.connection import Connection, wait
from typing import Any

__all__ = ["Background", "die_with_parent", "run_pool"]

_PR_SET_PDEATHSIG = 1
_WATCH_SECONDS = 0.5
_POLL_SECONDS = 0.05


def die_with_parent(parent: int) -> None:
    """Make this process exit when the process ``parent`` (its parent) dies.

    Args:
        parent: The parent's pid, as seen by the parent before it started this process.
    """
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # died before the prctl took effect
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(_WATCH_SECONDS)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _serve(conn: Connection, parent: int, fn: Callable[..., Any]) -> None:
    """A worker's loop: receive ``(index, args)``, send back ``(index, fn(*args))``."""
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the driver handles Ctrl-C and stops us
    while True:
        try:
            item = conn.recv()
        except EOFError:
            return
        if item is None:
            return
        index, args = item
        conn.send((index, fn(*args)))


@contextlib.contextmanager
def _frozen_heap() -> Iterator[None]:
    """Keep the objects alive now out of a forked child's garbage collections.

    A child's collections would otherwise traverse every object it inherited (numba's
    registries, pandas, MuJoCo: about 270,000) and write their GC headers, copying the pages:
    a compiling child spends about half as long collecting (0.1 s against 0.26 s) and
    shares more memory. This process collects them again afterwards (``gc.unfreeze``).
    """
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


class _Worker:
    def __init__(self, ctx: Any, fn: Callable[..., Any]) -> None:
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child, os.getpid(), fn), daemon=True)
        with _frozen_heap():
            self.process.start()
        child.close()
        self.task: int | None = None

    def stop(self) -> None:
        with contextlib.suppress(OSError):
            self.conn.close()
        if self.process.is_alive():
            self.process.kill()
        self.process.join()


def _next(queue: list[int], ready: Callable[[int], bool] | None) -> int | None:
    """Take the first ready task off ``queue`` (kept in reverse order), or None to wait."""
    if ready is None:
        return queue.pop()
    for position in range(len(queue) - 1, -1, -1):
        if ready(queue[position]):
            return queue.pop(position)
    return None


def run_pool(
    fn: Callable[..., Any],
    tasks: Sequence[tuple[Any, ...]],
    jobs: int,
    on_done: Callable[[int, Any], None],
    on_failed: Callable[[int, str], None],
    *,
    retries: int = 2,
    ready: Callable[[int], bool] | None = None,
) -> None:
    """Run ``fn(*tasks[i])`` for every ``i`` in ``jobs`` worker processes.

    Args:
        fn: A picklable function (a module-level one); exceptions it raises end the pool, so
            catch what should not (see :func:`bento_gym.experiment.tasks` callers).
        tasks: Argument tuples.
        jobs: Worker processes (>= 1).
        on_done: ``(i, result)``, called in this process as each task finishes.
        on_failed: ``(i, message)``, called when task ``i``'s worker died ``retries + 1`` times.
        retries: Further attempts of a task whose worker died.
        ready: Whether task ``i`` may start now; an idle worker takes the first ready task
            in order, or waits, asking again every 50 ms. Every task must become ready
            eventually. Default: every task is ready.
    """
    ctx = mp.get_context()
    queue = list(range(len(tasks)))[::-1]
    deaths = [0] * len(tasks)
    workers: list[_Worker] = []

    def give(worker: _Worker) -> None:
        """Send an idle ``worker`` the first ready task, if any."""
        if worker.task is None and queue:
            worker.task = _next(queue, ready)
            if worker.task is not None:
                worker.conn.send((worker.task, tasks[worker.task]))

    try:
        while queue or any(w.task is not None for w in workers):
            for worker in [w for w in workers if w.task is None and not w.process.is_alive()]:
                worker.stop()  # died after sending its last result
                workers.remove(worker)
            while queue and len(workers) < min(jobs, len(tasks)):
                workers.append(_Worker(ctx, fn))
            for worker in workers:
                give(worker)
            busy = {w.conn: w for w in workers if w.task is not None}
            busy |= {w.process.sentinel: w for w in workers if w.task is not None}
            if not busy:  # every queued task waits to be ready
                time.sleep(_POLL_SECONDS)
                continue
            for signalled in wait(list(busy), None if ready is None else _POLL_SECONDS):
                worker = busy[signalled]
                if worker.task is None:  # its pipe and its sentinel were both ready
                    continue
                try:
                    index, result = worker.conn.recv()
                except (EOFError, OSError):
                    index, worker.task = worker.task, None
                    worker.stop()
                    code = worker.process.exitcode
                    workers.remove(worker)
                    deaths[index] += 1
                    if deaths[index] > retries:
                        on_failed(index, f"its worker died {deaths[index]} times (exit {code})")
                    else:
                        queue.append(index)
                    continue
                worker.task = None
                give(worker)  # before on_done: the worker runs while its result is handled
                on_done(index, result)
        for worker in workers:
            with contextlib.suppress(OSError):
                worker.conn.send(None)
    finally:
        for worker in workers:
            worker.stop()


class Background:
    """Tasks started now, each in a worker process of its own; poll :meth:`done` later.

    For work that overlaps the caller's own (no thread, so nothing forks while one runs):
    the result is discarded, and a worker that dies counts as done. As a context manager, it
    stops the workers on leaving.
    """

    def __init__(self, fn: Callable[..., Any], tasks: Sequence[tuple[Any, ...]]) -> None:
        ctx = mp.get_context()
        self._workers = [_Worker(ctx, fn) for _ in tasks]
        for index, (worker, args) in enumerate(zip(self._workers, tasks, strict=True)):
            worker.task = index
            worker.conn.send((index, args))

    def done(self, index: int) -> bool:
        """Whether task ``index`` has finished (its worker is then stopped)."""
        worker = self._workers[index]
        if worker.task is not None and (worker.conn.poll() or not worker.process.is_alive()):
            worker.task = None
            worker.stop()
        return worker.task is None

    def stop(self) -> None:
        """Stop every worker, finished or not."""
        for worker in self._workers:
            worker.task = None
            worker.stop()

    def __enter__(self) -> Background:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
