"""Will a sweep fit? Its memory and disk needs, estimated before anything is allocated.

A sweep is refused up front (:class:`SweepTooLarge`) when its estimated peak memory exceeds
this machine's physical memory (or the cgroup limit of the process, if lower), or when the
part-files still to be written exceed the free space of the results folder's file system: such
a run could never finish, it would be killed or fill the disk after hours of work.

The estimate is measured, not guessed: the sampler and the chunk evaluation are run on a few
small sizes with ``tracemalloc`` tracing NumPy's allocations, and their peaks extrapolated
linearly (every array they allocate grows linearly in the number of designs); the size of a
row in memory (Arrow) comes from the probe's rows, and a part-file is taken as its fixed
overhead (measured) plus its rows uncompressed (an upper bound for Parquet).
What it adds up (all in bytes):

- the sampler's unit cube for ``lhs``/``sobol`` (n x d float64, held for the run, about 3x that
  while scipy generates it), once per process that evaluates chunks;
- one chunk's evaluation per thread or local Dask worker evaluating at the same time;
- the finished chunks waiting to be written (the in-flight window of the executor);
- with ``[pareto]`` objectives, every result row read back, its columns as NumPy arrays and
  the objectives' working copies.
"""

from __future__ import annotations

import os
import shutil
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from ...errors import InputError
from .spec import SweepSpec

GIB = 2.0**30
_PROBE_ROWS = (16, 64)  # chunk sizes of the evaluation probe
_PROBE_SAMPLES = (1024, 4096)  # sample counts of the sampler probe (powers of 2 for Sobol)
# Margin on the evaluation peak's bound, for the allocator and array growth: the bound below
# is within 1.1x of the measured peak at full size (tests/design/test_sweep_damage.py), the
# margin makes it an upper bound by at least 15 % more.
_EVALUATION_MARGIN = 1.15


class SweepTooLarge(InputError):
    """A sweep whose estimated memory or disk need exceeds what this machine has."""


@dataclass(frozen=True)
class Budget:
    """A run's estimated needs [bytes] and what this machine offers [bytes]."""

    n_designs: int
    pending_designs: int
    memory: float
    disk: float
    memory_available: float
    disk_free: float
    disk_folder: Path

    @property
    def fits(self) -> bool:
        return self.memory <= self.memory_available and self.disk <= self.disk_free

    def message(self, source: str) -> str:
        over = []
        if self.memory > self.memory_available:
            over.append(
                f"about {self.memory / GIB:.1f} GiB of memory, more than the "
                f"{self.memory_available / GIB:.1f} GiB this machine has"
            )
        if self.disk > self.disk_free:
            over.append(
                f"about {self.disk / GIB:.1f} GiB of disk for its results, more than the "
                f"{self.disk_free / GIB:.1f} GiB free in {self.disk_folder}"
            )
        return (
            f"{source}: the sweep has {self.n_designs} designs ({self.pending_designs} still to "
            f"compute) and needs {' and '.join(over)}; it could never finish. Use fewer samples "
            "or grid points, a smaller chunk_size, or split it into several sweeps "
            f"(estimate: {self.memory / GIB:.2f} GiB memory, {self.disk / GIB:.2f} GiB disk)"
        )


def physical_memory() -> float:
    """Bytes of memory this process may use: physical memory, or the cgroup v2 limit if lower."""
    total = float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
    except OSError:
        return total
    return min(total, float(limit)) if limit.isdigit() else total


def free_disk(folder: Path) -> tuple[float, Path]:
    """Free bytes on the file system that holds (or will hold) ``folder``, and the folder
    that was asked (its nearest existing ancestor)."""
    anchor = Path(os.path.abspath(folder))
    while not anchor.exists():
        anchor = anchor.parent
    return float(shutil.disk_usage(anchor).free), anchor


def _traced_peak(action: Callable[[], object]) -> tuple[float, object]:
    """Peak bytes NumPy/Python allocate while ``action()`` runs, above what was live before."""
    started = not tracemalloc.is_tracing()
    if started:
        tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        before = tracemalloc.get_traced_memory()[0]
        result = action()
        return float(tracemalloc.get_traced_memory()[1] - before), result
    finally:
        if started:
            tracemalloc.stop()


def _linear(sizes: tuple[int, int], values: tuple[float, float], at: int) -> float:
    """The line through (sizes, values) at ``at`` (never below the larger measured value)."""
    (n1, n2), (v1, v2) = sizes, values
    slope = max(0.0, (v2 - v1) / (n2 - n1))
    return max(v2, v2 + slope * (at - n2))


def sampler_bytes(spec: SweepSpec) -> float:
    """Peak memory of generating the spec's unit cube (0 for a grid, which has none)."""
    from .sampling import _unit_cube

    s = spec.sampling
    if s.method == "grid":
        return 0.0
    generate = _unit_cube.__wrapped__  # uncached: the probe must not fill the run's cache
    d = len(spec.parameters)
    peaks = tuple(
        _traced_peak(lambda n=n: generate(s.method, d, n, s.seed))[0] for n in _PROBE_SAMPLES
    )
    return _linear(_PROBE_SAMPLES, peaks, s.samples)


@dataclass(frozen=True)
class ChunkCost:
    """One chunk's peak evaluation memory, its rows in memory (Arrow) and its part-file size."""

    evaluation: float
    rows_in_memory: float
    part_file: float


def chunk_cost(spec: SweepSpec, evaluator, schema) -> ChunkCost:
    """Measured at two small chunk sizes and extrapolated to the spec's: on the first designs
    of a grid, on a small sample of the same ranges for ``lhs``/``sobol``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = min(spec.chunk_size, spec.n_designs)
    sizes = tuple(min(r, rows) for r in _PROBE_ROWS)
    if spec.sampling.method != "grid":  # a small sample: the real one may not fit in memory
        spec = replace(spec, sampling=replace(spec.sampling, samples=sizes[-1]))
    evaluator(replace(spec, chunk_size=1), 0)  # warm-up: caches and lazy imports are not per chunk
    evaluation, memory, disk = [], [], []
    for size in dict.fromkeys(sizes):
        probe = replace(spec, chunk_size=size)
        peak, columns = _traced_peak(lambda probe=probe: evaluator(probe, 0))
        table = pa.Table.from_pydict({f.name: columns[f.name] for f in schema}, schema=schema)
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink)
        evaluation.append(peak)
        memory.append(float(table.nbytes))
        disk.append(float(sink.getvalue().size))
    if sizes[0] == sizes[1]:  # the whole chunk was measured
        return ChunkCost(evaluation[0], memory[0], disk[0])
    row_bytes = (memory[1] - memory[0]) / (sizes[1] - sizes[0])
    # A part-file: its fixed overhead (footer, schema) plus the rows uncompressed, an upper
    # bound: how well Parquet's encodings compress a few rows says little about many.
    overhead = max(0.0, disk[0] - memory[0])
    # The larger probe's peak per design bounds any peak that is a fixed part plus a part linear
    # in the designs; the line through both probes bounds it too, unless a one-off allocation
    # in the smaller probe flattened the line (which made the estimate fall short before).
    per_design = evaluation[1] / sizes[1] * rows
    peak = _EVALUATION_MARGIN * max(per_design, _linear(sizes, tuple(evaluation), rows))
    return ChunkCost(peak, rows * row_bytes, overhead + rows * row_bytes)


def estimate(
    spec: SweepSpec,
    out: Path,
    evaluator,
    schema,
    *,
    pending_chunks: int,
    evaluating_processes: int,
    evaluating_at_once: int,
    waiting_chunks: int,
) -> Budget:
    """The run's estimated peak memory and disk need; see the module docstring.

    ``evaluating_processes``: processes on this machine that sample and evaluate (1
    in-process, N for a local cluster, 0 for a remote one); ``evaluating_at_once``: chunks
    evaluated at the same time on this machine; ``waiting_chunks``: finished chunks the driver
    may hold before writing them.
    """
    cost = chunk_cost(spec, evaluator, schema)
    rows = min(spec.chunk_size, spec.n_designs)
    row_bytes = cost.rows_in_memory / rows
    memory = evaluating_processes * sampler_bytes(spec)
    memory += evaluating_at_once * cost.evaluation + waiting_chunks * cost.rows_in_memory
    if spec.pareto is not None:
        # the table read back, its columns copied into NumPy arrays, ~3 copies of the objectives
        k = len(spec.pareto.objectives)
        memory += spec.n_designs * (2 * row_bytes + 3 * 8 * k)
    free, anchor = free_disk(out)
    pending_designs = min(spec.n_designs, pending_chunks * spec.chunk_size)
    return Budget(
        spec.n_designs,
        pending_designs,
        memory,
        pending_chunks * cost.part_file,
        physical_memory(),
        free,
        anchor,
    )
