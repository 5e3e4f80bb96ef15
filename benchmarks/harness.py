"""Timing machinery: ours and the peer interleaved over rounds, medians, ratio, agreement.

Each task's ``setup(quick)`` returns a :class:`Case`: two zero-argument callables computing the
same result, a function measuring their agreement, and the target. Rounds alternate which side
runs first, so drift in machine load hits both equally. BLAS is limited to one thread
(threadpoolctl) while the rounds run, and subprocesses get the same limit by environment.
A callable may return :class:`Timed` to report a time measured elsewhere (e.g. inside a fresh
interpreter, excluding its start-up).
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

# Environment for subprocesses: one BLAS/OpenMP thread, like the in-process rounds.
SINGLE_THREAD_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}


@dataclass(frozen=True)
class Timed:
    """A result together with the seconds it took, measured by the callable itself."""

    seconds: float
    value: object


@dataclass(frozen=True)
class Target:
    """min_ratio: peer/ours at least; max_error: agreement at most; max_ours_s: absolute cap;
    max_over_floor: ours at most this many times the time to write a fresh result of the
    same size (the note ``ours_over_floor``), for tasks bound by writing their result."""

    min_ratio: float | None = None
    max_error: float | None = None
    max_ours_s: float | None = None
    max_over_floor: float | None = None
    text: str = ""

    def met(self, ours_s: float, ratio: float, error: float, notes: dict | None = None) -> bool:
        return (
            (self.min_ratio is None or ratio >= self.min_ratio)
            and (self.max_error is None or error <= self.max_error)
            and (self.max_ours_s is None or ours_s <= self.max_ours_s)
            and (
                self.max_over_floor is None
                or (notes or {}).get("ours_over_floor", math.inf) <= self.max_over_floor
            )
        )


@dataclass
class Case:
    ours: Callable[[], object]
    peer: Callable[[], object]
    agreement: Callable[[object, object], float]
    rounds: int
    notes: dict[str, float] = field(default_factory=dict)
    # Notes computed from the last results (ours, peer), e.g. errors against a reference.
    checks: Callable[[object, object], dict[str, float]] | None = None
    # The note the target's error limit judges instead of the agreement with the peer.
    target_error_key: str | None = None


@dataclass(frozen=True)
class Task:
    name: str
    # May hold "{size}": the case's size, ``sizes`` (full run, --quick run).
    description: str
    target: Target
    setup: Callable[[bool], Case]
    sizes: tuple[int, int] | None = None

    def size(self, quick: bool) -> int:
        """The case's size in a full or a --quick run."""
        return self.sizes[1 if quick else 0]

    def describe(self, quick: bool) -> str:
        """The description with the size of this run (a --quick run is smaller)."""
        if self.sizes is None:
            return self.description
        return self.description.format(size=f"{self.size(quick):,}".replace(",", " "))


@dataclass(frozen=True)
class Result:
    name: str
    ours_s: float
    peer_s: float
    ratio: float
    max_rel_error: float
    target: str
    met: bool
    notes: dict[str, float]

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "ours_s": self.ours_s,
            "peer_s": self.peer_s,
            "ratio": self.ratio,
            "max_rel_error": self.max_rel_error,
            "target": self.target,
            "met": self.met,
            **self.notes,
        }


def max_rel_error(ours, peer, axis=None) -> float:
    """max |ours - peer| / scale, scale = max |peer| along ``axis`` (per channel), 1 if zero.

    With axis = the time or frequency axis, each channel is judged against its own peak, so a
    small channel is not hidden behind a large one; axis=() compares element by element.
    """
    ours = np.asarray(ours)
    peer = np.asarray(peer)
    if ours.shape != peer.shape:
        raise ValueError(f"results differ in shape: {ours.shape} vs {peer.shape}")
    scale = np.max(np.abs(peer), axis=axis, keepdims=axis is not None)
    scale = np.where(scale > 0.0, scale, 1.0)
    return float(np.max(np.abs(ours - peer) / scale))


def median_seconds(fn: Callable[[], object], rounds: int) -> float:
    """Median wall time [s] of ``rounds`` calls of ``fn``."""
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _timed(fn: Callable[[], object]) -> tuple[float, object]:
    start = time.perf_counter()
    value = fn()
    elapsed = time.perf_counter() - start
    if isinstance(value, Timed):
        return value.seconds, value.value
    return elapsed, value


def run_task(task: Task, quick: bool) -> Result:
    """Run one task: interleaved rounds under a one-thread BLAS limit; medians and agreement."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        case = task.setup(quick)
    # Limit again: threadpoolctl only reaches the BLAS copies already loaded, and setup may load
    # more (slycot brings its own OpenBLAS on first use, which otherwise runs 2 threads).
    with threadpool_limits(limits=1):
        ours_times, peer_times = [], []
        ours_value = peer_value = None
        for r in range(case.rounds):
            order = ((ours_times, case.ours), (peer_times, case.peer))
            for times, fn in order if r % 2 == 0 else order[::-1]:
                seconds, value = _timed(fn)
                times.append(seconds)
                if fn is case.ours:
                    ours_value = value
                else:
                    peer_value = value
        error = case.agreement(ours_value, peer_value)
        notes = dict(case.notes)
        if case.checks is not None:
            notes |= case.checks(ours_value, peer_value)
    ours_s = statistics.median(ours_times)
    peer_s = statistics.median(peer_times)
    ratio = peer_s / ours_s if ours_s > 0 else math.inf
    return Result(
        name=task.name,
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=ratio,
        max_rel_error=error,
        target=task.target.text,
        met=task.target.met(
            ours_s,
            ratio,
            error if case.target_error_key is None else notes[case.target_error_key],
            notes,
        ),
        notes=notes,
    )


def format_table(results: list[Result]) -> str:
    """Markdown table of results (times in ms)."""
    lines = [
        "| name | ours (ms) | peer (ms) | peer/ours | max rel error | target | met |",
        "|---|---:|---:|---:|---:|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r.name} | {1e3 * r.ours_s:.2f} | {1e3 * r.peer_s:.2f} | {r.ratio:.1f}x | "
            f"{r.max_rel_error:.1e} | {r.target} | {'yes' if r.met else 'NO'} |"
        )
    for r in results:
        for key, value in r.notes.items():
            lines.append(f"- {r.name}: {key} = {value:.3g}")
    return "\n".join(lines)
