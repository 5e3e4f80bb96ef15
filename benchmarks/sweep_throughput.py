"""Throughput of design-space sweeps: a random-road sweep of 100 000 designs, in-process and on
a local Dask cluster of 1..N worker processes.

    python benchmarks/sweep_throughput.py [--designs 100000] [--workers 1 2] [--band] [--json]

The sweep: the paper's sedan, Latin hypercube over front/rear harvester damping and spring
stiffness scales and speed (10-40 m/s), ISO 8608 class C, independent tracks, ideal (white)
road velocity unless ``--band`` (ISO band of validity, a 16-state road model). Outputs:
harvested power per unit and total, RMS body and Wk-weighted accelerations, RMS suspension
travel and tire load per unit (unbounded, inf, on the white road: warp of independent tracks).

Timed: ``run_sweep`` from start to the last part-file written (sampling, evaluation, Parquet
output), in-process (all cores as threads, then one thread) and on Dask. For Dask the cluster
is started and each worker warmed up (imports, generated-function and sample caches: one
chunk) first, timed separately, so the scaling shows the steady computation; every run's
results are checked bitwise against the in-process run. BLAS is single-threaded inside each
chunk in every mode. Standalone script (not part of ``python -m benchmarks``).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from regen_suspension.design.sweep.evaluate import evaluate_chunk
from regen_suspension.design.sweep.execute import run_sweep
from regen_suspension.design.sweep.spec import load_spec
from regen_suspension.design.sweep.store import read_results

SPEC = """
[sampling]
method = "lhs"
samples = {designs}
seed = 2026

[[parameter]]
name = "front_damping_scale"
target = "harvester_damping"
axle = "front"
scale = [0.25, 2.0]

[[parameter]]
name = "rear_damping_scale"
target = "harvester_damping"
axle = "rear"
scale = [0.25, 2.0]

[[parameter]]
name = "front_spring_scale"
target = "spring_stiffness"
axle = "front"
scale = [0.7, 1.3]

[[parameter]]
name = "rear_spring_scale"
target = "spring_stiffness"
axle = "rear"
scale = [0.7, 1.3]

[[parameter]]
name = "speed"
target = "speed"
range = [10.0, 40.0]

[road]
road_class = "C"
tracks = "independent"
wheelbase_delay = false
{band}

[outputs]
metrics = ["harvested_power_total_w", "harvested_power_w", "rms_weighted_acceleration_m_s2",
           "rms_body_acceleration_m_s2", "rms_suspension_travel_m", "rms_tire_load_n"]
chunk_size = {chunk}
"""


def _timed_run(spec, out: Path, rounds: int, **kwargs) -> float:
    """Best wall time of ``rounds`` complete runs into ``out`` (emptied before each)."""
    best = float("inf")
    for _ in range(rounds):
        shutil.rmtree(out, ignore_errors=True)
        start = time.perf_counter()
        run_sweep(spec, out, progress=False, **kwargs)
        best = min(best, time.perf_counter() - start)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--designs", type=int, default=100_000)
    parser.add_argument("--chunk-size", type=int, default=1000)
    parser.add_argument("--workers", type=int, nargs="*", default=[1, 2])
    parser.add_argument("--band", action="store_true", help="band-limited road (0.011-2.83)")
    parser.add_argument("--rounds", type=int, default=1, help="best of this many runs per mode")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        band = "band = [0.011, 2.83]" if args.band else ""
        text = SPEC.format(designs=args.designs, chunk=args.chunk_size, band=band)
        (folder / "sweep.toml").write_text(text)
        spec = load_spec(folder / "sweep.toml")
        cores = len(os.sched_getaffinity(0))

        seconds = _timed_run(spec, folder / "in_process.parquet", args.rounds)
        reference = read_results(folder / "in_process.parquet")
        rows.append({"mode": f"in-process, {cores} threads", "seconds": seconds})
        seconds = _timed_run(spec, folder / "one_thread.parquet", args.rounds, threads=1)
        same = read_results(folder / "one_thread.parquet").equals(reference)
        rows.append({"mode": "in-process, 1 thread", "seconds": seconds, "identical": same})

        from distributed import Client, LocalCluster

        for n in args.workers:
            start = time.perf_counter()
            with LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            ) as cluster:
                with Client(cluster) as client:  # warm every worker: imports, caches
                    client.run(evaluate_chunk, spec, 0)
                startup = time.perf_counter() - start
                out = folder / f"dask_{n}.parquet"
                seconds = _timed_run(spec, out, args.rounds, scheduler=cluster.scheduler_address)
            same = read_results(out).equals(reference)
            rows.append(
                {
                    "mode": f"dask, {n} worker process(es)",
                    "seconds": seconds,
                    "cluster_start_s": startup,  # includes the warm-up
                    "identical": same,
                }
            )

    for row in rows:
        row["designs"] = args.designs
        row["designs_per_s"] = args.designs / row["seconds"]
    base = next(r["seconds"] for r in rows if r["mode"].startswith("dask, 1 "))
    for row in rows:
        if row["mode"].startswith("dask"):
            row["speedup_vs_1_worker"] = base / row["seconds"]
    if args.json:
        json.dump(rows, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    road = "band-limited" if args.band else "white (ideal ISO 8608)"
    print(f"random-road sweep, {args.designs} designs, chunks of {args.chunk_size}, {road} road")
    print(f"{'mode':<30} {'time (s)':>9} {'designs/s':>10} {'speed-up':>9}  identical")
    for r in rows:
        speedup = f"{r['speedup_vs_1_worker']:.2f}x" if "speedup_vs_1_worker" in r else ""
        same = {True: "yes", False: "NO", None: "(reference)"}[r.get("identical")]
        start = r.get("cluster_start_s")
        extra = f"  (cluster start + warm-up {start:.1f} s)" if start is not None else ""
        print(
            f"{r['mode']:<30} {r['seconds']:>9.2f} {r['designs_per_s']:>10.0f} {speedup:>9}  "
            f"{same}{extra}"
        )
    return 0 if all(r.get("identical", True) for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
