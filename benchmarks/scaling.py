"""Growth of cold derivation time with the number of units, and the cost of ``paper``."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path

from .harness import SINGLE_THREAD_ENV
from .tasks import REPO, derive_in_fresh_process

SCALING_UNITS = (4, 6, 8, 12, 20)


def derivation_scaling(units=SCALING_UNITS) -> Iterator[dict]:
    """Seconds of cold derivation + code generation per unit count (fresh interpreter each),
    one row as each count finishes, with the 1-minute load average after it."""
    for n in units:
        seconds = derive_in_fresh_process(n).seconds
        yield {"n_units": n, "seconds": seconds, "load_average": os.getloadavg()[0]}


def _tree_rss_kb(root: int) -> int:
    """Resident memory [kB] of ``root`` and all its descendants (Linux /proc)."""
    parents: dict[int, int] = {}
    rss: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            status = (entry / "status").read_text()
        except OSError:  # the process ended meanwhile
            continue
        parents[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
        for line in status.splitlines():
            if line.startswith("VmRSS:"):
                rss[int(entry.name)] = int(line.split()[1])
    tree, frontier = {root}, [root]
    while frontier:
        parent = frontier.pop()
        children = [p for p, pp in parents.items() if pp == parent and p not in tree]
        tree.update(children)
        frontier += children
    return sum(rss.get(p, 0) for p in tree)


def paper_run(jobs: int | None = None) -> dict:
    """Wall time [s], CPU time [s] of the process tree (user + system, the figure workers
    included), the 1-minute load average before, peak total RSS of the process tree [MB]
    (sampled every 50 ms) and the largest single-process peak [MB] of ``regen-suspension
    paper`` into a temporary folder."""
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as out:
        cmd = [
            sys.executable,
            "-c",
            "import sys; from regen_suspension.cli import main; sys.exit(main())",
            "paper",
            "--out",
            out,
            "--no-progress",
        ]
        if jobs is not None:
            cmd += ["--jobs", str(jobs)]
        start = time.perf_counter()
        proc = subprocess.Popen(
            cmd, cwd=REPO, env={**os.environ, **SINGLE_THREAD_ENV}, stdout=subprocess.PIPE
        )
        peak = [0]
        done = threading.Event()

        def sample():
            while not done.is_set():
                peak[0] = max(peak[0], _tree_rss_kb(proc.pid))
                done.wait(0.05)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        done.set()
        sampler.join()
        proc.returncode = os.waitstatus_to_exitcode(status)
        output = proc.stdout.read().decode()
        if proc.returncode != 0:
            raise RuntimeError(f"regen-suspension paper failed ({proc.returncode}):\n{output}")
    return {
        "wall_s": wall,
        "cpu_s": usage.ru_utime + usage.ru_stime,
        "load_average": load,
        "peak_tree_rss_mb": peak[0] / 1024,
        "peak_process_rss_mb": usage.ru_maxrss / 1024,
        "jobs": jobs,
        "cpus": os.cpu_count(),
    }
