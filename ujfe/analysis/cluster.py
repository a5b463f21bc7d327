"""Where parallel work runs: a Dask client on a local cluster of processes, or on an existing one.

The local default needs no set-up: ``workers`` processes (default: the core count) with one
thread each, and one BLAS thread per worker (OPENBLAS/OMP/MKL_NUM_THREADS=1 in each worker's
environment), so that a task computes exactly what the same call computes serially on one BLAS
thread, and two workers do not fight over two cores. ``scheduler`` (``tcp://host:port``)
connects to a running ``dask.distributed`` scheduler instead; the same client code then runs
there.
"""
from __future__ import annotations

import contextlib
import logging
import os
import sys
from typing import TYPE_CHECKING, Callable, Iterator

from ujfe.errors import InputError

if TYPE_CHECKING:
    from distributed import Client

ONE_BLAS_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                         "MKL_NUM_THREADS")}


def check_workers(workers: int | None) -> int:
    """The worker count: a positive integer (default, None: the core count)."""
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"workers: an integer >= 1, got {workers!r}")
    return workers


def check_scheduler(scheduler: object) -> str:
    """A scheduler address ``tcp://host:port`` (``tls://``, ``inproc://`` also), else
    InputError; not yet whether anything answers there."""
    if not isinstance(scheduler, str) or not scheduler.startswith(("tcp://", "tls://", "inproc://")):
        raise InputError(f"scheduler: an address tcp://host:port, got {scheduler!r}")
    return scheduler


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None) -> Iterator:
    """A ``distributed.Client``: on ``scheduler`` when given, else on a local cluster of
    ``workers`` single-threaded processes; closed (and the local cluster stopped) on exit."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        check_scheduler(scheduler)
        try:
            client = Client(scheduler, timeout="10s")
        except OSError as error:
            raise InputError(f"scheduler: a running dask scheduler, {scheduler} did not "
                             f"answer ({error})") from None
        with client:
            yield client
        return
    n = check_workers(workers)
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                      env=ONE_BLAS_THREAD, silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


def map_tasks(client: Client, function: Callable, arguments: list, *, retries: int = 2,
              progress: bool | None = None) -> list[tuple[str, object]]:
    """``function(argument)`` for every argument on the cluster, in their order: per task
    ("ok", result) or ("error", "<Type>: <message>"). A failing task costs only itself; a
    worker lost mid-run has its tasks rerun elsewhere (``retries``). ``progress`` (default:
    stderr is a terminal) draws a counter on stderr."""
    from distributed import as_completed

    futures = client.map(function, arguments, pure=False, retries=retries)
    index = {future.key: k for k, future in enumerate(futures)}
    outcome: list = [None] * len(futures)
    show = sys.stderr.isatty() if progress is None else progress
    for done, future in enumerate(as_completed(futures), start=1):
        k = index[future.key]
        if future.status == "finished":
            outcome[k] = ("ok", future.result())
        else:
            error = future.exception()
            outcome[k] = ("error", f"{type(error).__name__}: {error}")
        if show:
            sys.stderr.write(f"\r{done}/{len(futures)} tasks")
            sys.stderr.flush()
    if show:
        sys.stderr.write("\n")
    return outcome
