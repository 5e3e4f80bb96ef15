"""Command line of the benchmarks (``python -m benchmarks`` and ``regen-suspension bench``)."""

from __future__ import annotations

import argparse
import json
import sys

from regen_suspension.cli.bench import add_arguments
from regen_suspension.errors import InputError

from .harness import format_table, run_task
from .tasks import TASKS


def run(args: argparse.Namespace) -> int:
    """Run the tasks chosen by ``args`` (see ``regen_suspension.cli.bench.add_arguments``)."""
    names = [t.name for t in TASKS]
    unknown = sorted(set(args.only or ()) - set(names))
    if unknown:
        raise InputError(f"unknown benchmark tasks {unknown}; choose from {names}")
    tasks = [t for t in TASKS if args.only is None or t.name in args.only]
    results = []
    for task in tasks:
        if not args.json:
            print(f"running {task.name}: {task.description} ...", file=sys.stderr, flush=True)
        results.append(run_task(task, args.quick))
    report: dict = {"tasks": [r.as_dict() for r in results]}
    if args.scaling:
        from .scaling import derivation_scaling

        report["scaling"] = derivation_scaling()
    if args.paper:
        from .scaling import paper_run

        report["paper"] = paper_run()
    if args.json:
        # The contract: a list of task objects; extras only when asked for.
        out = report if (args.scaling or args.paper) else report["tasks"]
        json.dump(out, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    if args.quick:
        print("(--quick: reduced sizes and rounds; not the benchmark numbers)")
    print(format_table(results))
    for row in report.get("scaling", []):
        print(f"derive + generate, {row['n_units']} units: {row['seconds']:.2f} s")
    if "paper" in report:
        p = report["paper"]
        print(
            f"regen-suspension paper: {p['wall_s']:.1f} s wall, peak "
            f"{p['peak_tree_rss_mb']:.0f} MB (process tree), "
            f"{p['peak_process_rss_mb']:.0f} MB (largest process)"
        )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    add_arguments(parser)
    try:
        return run(parser.parse_args(argv))
    except ValueError as err:
        parser.error(str(err))
