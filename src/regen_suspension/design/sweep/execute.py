"""Running a sweep: the chunks not yet in the results folder, in-process or on Dask.

One chunk of designs is one task. In-process (the default) the chunks run one after another;
``workers=N`` starts a local Dask cluster of N single-threaded worker processes; ``scheduler``
connects to an existing Dask distributed cluster (its workers need the same versions of this
package and its numerical dependencies, which each task checks). Whatever runs the chunks,
the driver writes each finished chunk into the results folder (workers need no shared disk),
so an interrupted run loses at most the chunks in flight, and a rerun of the same spec into
the same folder computes only the missing ones, and again those whose part-file is damaged
(each named on stderr). A run that could never finish for lack of memory or disk is refused
before it starts (:mod:`.budget`).

Dask (``dask[distributed]``) and pyarrow are optional dependencies (extra ``sweep``).
"""

from __future__ import annotations

import logging
import os
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from ...errors import InputError
from .spec import SweepSpec

# Chunks in flight: finished chunks the driver may hold, per thread / per Dask worker (enough
# to keep them busy, bounded memory).
IN_FLIGHT_PER_THREAD = 2
IN_FLIGHT_PER_WORKER = 4

Evaluator = Callable[[SweepSpec, int], dict]
"""Computes chunk ``chunk`` of a spec: result column name -> array (``evaluate.evaluate_chunk``)."""


class MissingDependency(InputError, RuntimeError):
    """An optional dependency of sweeps is not installed."""


def require(module: str, what: str) -> None:
    """Import ``module`` or raise MissingDependency naming the extra that provides it."""
    try:
        __import__(module)
    except ImportError:
        raise MissingDependency(
            f"{what} needs the Python package {module!r}, which is not installed; install the "
            "sweep extra: pip install 'regen-suspension[sweep]' "
            "(or: pip install 'dask[distributed]' pyarrow)"
        ) from None


@dataclass(frozen=True)
class RunSummary:
    """What a sweep run did.

    Attributes
    ----------
    out : pathlib.Path
        The results folder.
    n_designs, n_chunks : int
        Designs and chunks of the sweep.
    computed : int
        Chunks computed now (among them the ``damaged`` ones).
    skipped : int
        Chunks found finished.
    seconds : float
        Wall time [s].
    damaged : dict of int to str
        Chunk -> why its part-file was replaced.
    """

    out: Path
    n_designs: int
    n_chunks: int
    computed: int
    skipped: int
    seconds: float
    damaged: dict[int, str]


def environment() -> dict[str, str]:
    """Versions that decide the numbers; a remote worker must match the driver's exactly."""
    import casadi
    import numpy
    import scipy

    from ...version import __version__

    return {
        "regen_suspension": __version__,
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "casadi": casadi.__version__,
    }


def _default_evaluator() -> Evaluator:
    from .evaluate import evaluate_chunk

    return evaluate_chunk


def _remote_chunk(evaluator: Evaluator, spec: SweepSpec, chunk: int, env: dict) -> dict:
    """Task body on a Dask worker: refuse to compute with other library versions."""
    here = environment()
    if here != env:
        diff = ", ".join(f"{k} {here.get(k)} (driver {v})" for k, v in env.items() if here[k] != v)
        raise InputError(
            f"a Dask worker's environment differs from this machine's ({diff}); results would "
            "not be reproducible: install the same versions on the workers"
        )
    return evaluator(spec, chunk)


def _progress(spec: SweepSpec, done_designs: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(
        total=spec.n_designs,
        initial=done_designs,
        unit=" designs",
        unit_scale=True,
        smoothing=0.05,
        dynamic_ncols=True,
        disable=not enabled,
        file=sys.stderr,
    )


def _run_in_process(spec, pending, evaluator, store, bar, threads: int) -> None:
    """Chunks on ``threads`` threads of this process (NumPy/LAPACK release the GIL); the
    calling thread writes each finished chunk. BLAS stays single-threaded throughout, so the
    numbers do not depend on the thread count."""
    from threadpoolctl import threadpool_limits

    def write(chunk, columns):
        store.write_chunk(chunk, columns)
        bar.update(len(spec.chunk_range(chunk)))

    with threadpool_limits(limits=1):
        if threads == 1:
            for chunk in pending:
                write(chunk, evaluator(spec, chunk))
            return
        todo = iter(pending)
        with ThreadPoolExecutor(threads, thread_name_prefix="sweep") as pool:
            running = {
                pool.submit(evaluator, spec, c): c
                for c in _take(todo, IN_FLIGHT_PER_THREAD * threads)
            }
            try:
                while running:
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in finished:
                        write(running.pop(future), future.result())
                        for c in _take(todo, 1):
                            running[pool.submit(evaluator, spec, c)] = c
            finally:
                for future in running:
                    future.cancel()


def _run_dask(spec, pending, evaluator, store, bar, client) -> None:
    from distributed import as_completed

    n_workers = max(1, len(client.scheduler_info()["workers"]))
    window = IN_FLIGHT_PER_WORKER * n_workers
    env = environment()
    [spec_future] = client.scatter([spec], broadcast=True)
    todo = iter(pending)

    def submit(chunk):
        return client.submit(
            _remote_chunk, evaluator, spec_future, chunk, env, key=f"sweep-{spec.hash[:16]}-{chunk}"
        )

    futures = {submit(c): c for c in _take(todo, window)}
    queue = as_completed(list(futures))
    try:
        for future in queue:
            chunk = futures.pop(future)
            store.write_chunk(chunk, future.result())
            future.release()
            bar.update(len(spec.chunk_range(chunk)))
            for c in _take(todo, 1):
                new = submit(c)
                futures[new] = c
                queue.add(new)
    finally:
        for future in futures:
            future.cancel()


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _take(iterator: Iterable[int], n: int) -> list[int]:
    return [c for _, c in zip(range(n), iterator, strict=False)]


def _dask_client(workers: int | None, scheduler: str | None):
    require("distributed", "running a sweep on Dask")
    from distributed import Client, LocalCluster

    if scheduler is not None:
        return Client(scheduler, timeout="30s"), None
    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    return Client(cluster), cluster


def run_sweep(
    spec: SweepSpec,
    out: str | os.PathLike,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    threads: int | None = None,
    progress: bool = True,
    evaluator: Evaluator | None = None,
) -> RunSummary:
    """Compute every chunk of ``spec`` missing from the results folder ``out``.

    Parameters
    ----------
    spec : SweepSpec
        The sweep (:func:`~regen_suspension.design.sweep.spec.load_spec`).
    out : str or os.PathLike
        The Parquet results folder; finished chunks there are kept (resumable).
    workers : int, optional
        Local Dask cluster of that many processes (>= 1).
    scheduler : str, optional
        Address of an existing Dask scheduler (e.g. "tcp://host:8786").
    threads : int, optional
        In-process threads (neither ``workers`` nor ``scheduler``); default: the usable cores.
    progress : bool
        Show a progress bar.
    evaluator : callable, optional
        Evaluates one chunk; default
        :func:`~regen_suspension.design.sweep.evaluate.evaluate_chunk`.

    Returns
    -------
    RunSummary
        Chunks computed and reused, designs, time.

    Raises
    ------
    SweepTooLarge
        The sweep does not fit the machine's memory or disk.
    MissingDependency
        Dask or pyarrow is not installed (the ``sweep`` extra).
    """
    if workers is not None and scheduler is not None:
        raise InputError("give workers (a local cluster) or scheduler (an existing one), not both")
    if workers is not None and workers < 1:
        raise InputError(f"workers must be >= 1, got {workers}")
    if threads is not None and threads < 1:
        raise InputError(f"threads must be >= 1, got {threads}")
    require("pyarrow", "writing sweep results")
    from .evaluate import result_schema
    from .store import ResultStore

    evaluator = evaluator or _default_evaluator()
    start = time.perf_counter()
    threads = threads or _cores()
    check_budget(spec, out, evaluator, workers=workers, scheduler=scheduler, threads=threads)
    with ResultStore(out, spec, result_schema(spec)) as store:
        done, damaged = store.scan()
        for chunk in sorted(damaged):
            print(f"{damaged[chunk]}: computing chunk {chunk} again", file=sys.stderr)
        pending = [c for c in range(spec.n_chunks) if c not in done]
        done_designs = sum(len(spec.chunk_range(c)) for c in done)
        with _progress(spec, done_designs, progress) as bar:
            if pending and (workers is not None or scheduler is not None):
                client, cluster = _dask_client(workers, scheduler)
                try:
                    _run_dask(spec, pending, evaluator, store, bar, client)
                finally:
                    client.close()
                    if cluster is not None:
                        cluster.close()
            else:
                _run_in_process(spec, pending, evaluator, store, bar, threads)
    return RunSummary(
        Path(out),
        spec.n_designs,
        spec.n_chunks,
        len(pending),
        len(done),
        time.perf_counter() - start,
        damaged,
    )


def check_budget(
    spec: SweepSpec,
    out: str | os.PathLike,
    evaluator: Evaluator,
    *,
    workers: int | None,
    scheduler: str | None,
    threads: int,
):
    """Refuse (:class:`.budget.SweepTooLarge`) a run whose estimated memory or disk need
    exceeds this machine's, before anything is written; returns the :class:`.budget.Budget`.

    What runs at once on this machine follows the executors here: in-process, ``threads``
    chunks evaluating and twice that many finished; a local cluster, one chunk per worker
    process and its in-flight window of finished ones; a remote cluster, one result at a time.
    """
    from .budget import SweepTooLarge, estimate
    from .evaluate import result_schema
    from .store import part_chunks

    folder = Path(out)
    present = len(part_chunks(folder, spec.n_chunks))
    if scheduler is not None:
        processes, at_once, waiting = 0, 0, 1
    elif workers is not None:
        processes, at_once, waiting = workers, workers, IN_FLIGHT_PER_WORKER * workers
    else:
        processes, at_once, waiting = 1, threads, IN_FLIGHT_PER_THREAD * threads
    budget = estimate(
        spec,
        folder,
        evaluator,
        result_schema(spec),
        pending_chunks=spec.n_chunks - present,
        evaluating_processes=processes,
        evaluating_at_once=at_once,
        waiting_chunks=waiting,
    )
    if not budget.fits:
        raise SweepTooLarge(budget.message(spec.source))
    return budget
