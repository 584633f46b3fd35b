"""Executors: run a scenario's pending tasks serially, on local processes, or on Dask.

Every executor calls the same :func:`~ideomotor_ctrl.compare.runner.run_task` on the same plain
task dicts and hands each result back to the calling process as soon as it finishes, where it
is written to the store; so the numbers do not depend on the executor, and a killed sweep loses
only the runs in flight.

``serial``
    In this process, one run after the other.
``process``
    :class:`concurrent.futures.ProcessPoolExecutor` with ``jobs`` workers, started with
    ``spawn`` (no state inherited from the parent; modules in the scenario's ``imports`` are
    imported by the task itself).  The workers end with their parent: each watches that its
    parent is alive (:func:`watch_parent`, every 0.5 s) and exits when it is gone, a
    ``SIGKILL`` of the parent included; they ignore ``SIGINT`` (a Ctrl-C reaches the whole
    process group: the parent stops them); on ``SIGTERM``, ``SIGINT`` or any error the parent
    cancels the pending runs and terminates the workers before it returns.
``dask``
    ``dask.distributed``: the scheduler at ``scheduler`` (an address such as
    ``tcp://10.0.0.5:8786``), or a ``LocalCluster`` on 127.0.0.1 started for the run with
    ``jobs`` single-threaded workers (``dask_processes=False``: worker threads in this process)
    and closed at the end.  Needs the ``distributed`` extra.

Examples
--------
>>> from ideomotor_ctrl.compare.scenario import loads
>>> tasks = loads('[scenario]\\nname="t"\\nsteps=30\\nseeds=2\\n[[plants]]\\n'
...               'name="linear-oscillator"\\n[[controllers]]\\nname="idrnn"\\n').tasks()
>>> sorted(r["key"] for r in execute(tasks, "serial"))
['linear-oscillator--idrnn--seed0000', 'linear-oscillator--idrnn--seed0001']
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager

from ..validation import check_choice, check_int
from .runner import run_task

EXECUTORS = ("serial", "process", "dask")


def execute(tasks: list[dict], executor: str = "serial", *, jobs: int = 1,
            scheduler: str | None = None, dask_processes: bool = True,
            on_result: Callable[[dict], None] | None = None,
            progress: bool | None = False) -> Iterator[dict]:
    """Run ``tasks``; yield each result as it finishes (after ``on_result(result)``).

    Parameters
    ----------
    tasks : list of dict
        From :meth:`Scenario.tasks` (usually only the pending ones).
    executor : {"serial", "process", "dask"}
        Where the runs go (module docstring).
    jobs : int
        Worker processes (``process``) or workers of the local Dask cluster.
    scheduler : str, optional
        Address of a running Dask scheduler (``dask`` only; not empty); else a local cluster.
    dask_processes : bool
        Local Dask cluster with worker processes (True) or threads in this process.
    on_result : callable, optional
        Called in this process with each result as soon as it arrives (the store's ``write``).
    progress : bool or None
        Show a tqdm progress bar (``None``: only on a terminal).
    """
    check_choice("executor", executor, EXECUTORS)
    jobs = check_int("jobs", jobs, low=1)
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        what = "an empty address" if isinstance(scheduler, str) else "not an address (a string)"
        raise ValueError(f"scheduler={scheduler!r} is {what}: give the address of a running "
                         "Dask scheduler, such as tcp://127.0.0.1:8786, or none for a local "
                         "cluster (on the command line: leave out --scheduler)")
    if scheduler is not None and executor != "dask":
        raise ValueError(f"scheduler={scheduler!r} is only used with executor='dask', "
                         f"not {executor!r}")
    from tqdm.auto import tqdm

    bar = tqdm(total=len(tasks), unit="run", disable=None if progress is None else not progress,
               desc=f"{executor} x{jobs}")
    try:
        for result in _SOURCES[executor](tasks, jobs, scheduler, dask_processes):
            if on_result is not None:
                on_result(result)
            bar.set_postfix_str(result["key"][-40:], refresh=False)
            bar.update()
            yield result
    finally:
        bar.close()


def _serial(tasks, jobs, scheduler, dask_processes):
    for task in tasks:
        yield run_task(task)


PARENT_POLL_SECONDS = 0.5
"""How often a worker checks that its parent is still alive."""


def watch_parent(parent: int, interval: float = PARENT_POLL_SECONDS) -> threading.Thread:
    """Start a daemon thread that ends this process (``os._exit``) as soon as ``parent`` (a
    PID) is no longer its parent: what the ``process`` executor's workers run first.

    Examples
    --------
    >>> watch_parent(os.getppid(), interval=60).daemon
    True
    """
    def watch() -> None:
        event = threading.Event()
        while not event.wait(interval):
            if os.getppid() != parent:
                os._exit(70)  # the parent is gone: nobody will read this worker's results

    thread = threading.Thread(target=watch, name="watch-parent", daemon=True)
    thread.start()
    return thread


def _worker_start(parent: int) -> None:
    """Initializer of a worker: ignore SIGINT (the parent stops its workers), watch the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    watch_parent(parent)


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """Inside the block, SIGTERM raises ``SystemExit`` (so that the workers are stopped)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what is pending and terminate the workers (a run in flight is lost)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=5)
        if proc.is_alive():  # pragma: no cover - a worker stuck in C code ignoring SIGTERM
            proc.kill()


def _process(tasks, jobs, scheduler, dask_processes):
    if not tasks:
        return
    ctx = multiprocessing.get_context("spawn")
    with _sigterm_raises():
        pool = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=ctx,
                                   initializer=_worker_start, initargs=(os.getpid(),))
        finished = False
        try:
            futures = [pool.submit(run_task, t) for t in tasks]
            for fut in as_completed(futures):
                yield fut.result()
            finished = True
        finally:
            if finished:
                pool.shutdown(wait=True)
            else:
                _stop_pool(pool)


def _dask(tasks, jobs, scheduler, dask_processes):
    if not tasks:
        return
    try:
        from distributed import Client, LocalCluster
        from distributed import as_completed as dask_completed
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ValueError("executor='dask' needs dask.distributed: pip install "
                         "'ideomotor-ctrl[distributed]'") from exc
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=dask_processes,
                               host="127.0.0.1", protocol="tcp", dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = client.map(run_task, tasks, key=[f"run-{t['key']}-{t['config_hash']}"
                                                   for t in tasks], pure=False)
        for fut in dask_completed(futures):
            yield fut.result()
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


_SOURCES = {"serial": _serial, "process": _process, "dask": _dask}
