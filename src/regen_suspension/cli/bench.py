"""``regen-suspension bench``: the benchmarks of ``benchmarks/`` (needs a source checkout).

The harness and its peers (KanesMethod, lambdify loops, a plain Newmark loop, solve_ivp) are
not part of the installed package: they are what the package is measured against, not what it
offers. The command therefore runs ``python -m benchmarks`` in a child process from a
checkout: the current folder, or the checkout an editable install points to, and says so when
there is none. Its output and exit status are the child's.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from .commands import SUMMARIES


def _checkout() -> Path | None:
    """A regen-suspension source tree with benchmarks/: the current folder or the editable one."""
    for root in (Path.cwd(), Path(__file__).resolve().parents[3]):
        if (root / "benchmarks" / "run.py").is_file() and (root / "pyproject.toml").is_file():
            return root
    return None


def _benchmark_argv(args: argparse.Namespace) -> list[str]:
    """The options of :func:`add_arguments` back as command-line arguments."""
    argv = [f"--{flag}" for flag in ("quick", "json", "scaling", "paper") if getattr(args, flag)]
    if args.only:
        argv += ["--only", *args.only]
    if args.table:
        argv += ["--table", args.table]
    return argv


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options, shared with ``python -m benchmarks`` (declared here so --help works
    without a checkout)."""
    parser.add_argument("--quick", action="store_true", help="small sizes, one round (smoke)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these tasks")
    parser.add_argument(
        "--scaling",
        action="store_true",
        help="time cold derivation for N = 4..20 units, each N printed as it finishes (the "
        "task suite too only with --only)",
    )
    parser.add_argument(
        "--paper",
        action="store_true",
        help="time `regen-suspension paper` (wall, CPU, memory; the task suite too only with "
        "--only)",
    )
    parser.add_argument(
        "--table",
        metavar="FILE",
        help="also write the results table (Markdown, with the load average) to FILE; refused "
        "unless the machine was idle (1-minute load average < 0.5 before and after)",
    )


def register(sub) -> None:
    p = sub.add_parser(
        "bench",
        help=SUMMARIES["bench"],
        description="Each task runs ours and the peer interleaved over several rounds with BLAS "
        "limited to one thread and prints the medians, the ratio peer/ours and the agreement "
        "(max relative error). Needs a source checkout (runs its benchmarks/ package).",
    )
    add_arguments(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """``python -m benchmarks`` of the checkout in a child process (same interpreter, the
    checkout first on its path), so the installed package never edits its own sys.path."""
    root = _checkout()
    if root is None:
        raise OSError(
            "the benchmarks live in the source checkout (benchmarks/), not in the installed "
            "package; run `regen-suspension bench` (or `python -m benchmarks`) from the root of "
            "a regen-suspension checkout"
        )
    try:
        import threadpoolctl  # noqa: F401  (the harness limits BLAS threads with it)
    except ImportError:
        raise OSError(
            "the benchmarks need threadpoolctl: pip install 'regen-suspension[bench]'"
        ) from None
    path = os.pathsep.join(p for p in (str(root), os.environ.get("PYTHONPATH")) if p)
    child = subprocess.run(
        [sys.executable, "-m", "benchmarks", *_benchmark_argv(args)],
        cwd=root,
        env={**os.environ, "PYTHONPATH": path},
        check=False,
    )
    return child.returncode
