"""Command line of the benchmarks (``python -m benchmarks`` and ``regen-suspension bench``)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from regen_suspension.cli.bench import add_arguments
from regen_suspension.errors import InputError

from .harness import format_table, run_task
from .tasks import TASKS

IDLE_LOAD = 0.5  # 1-minute load average below which the machine counts as idle


def run(args: argparse.Namespace) -> int:
    """Run the tasks chosen by ``args`` (see ``regen_suspension.cli.bench.add_arguments``)."""
    names = [t.name for t in TASKS]
    unknown = sorted(set(args.only or ()) - set(names))
    if unknown:
        raise InputError(f"unknown benchmark tasks {unknown}; choose from {names}")
    # --scaling and --paper measure on their own; the task suite runs beside them only when
    # --only names tasks.
    suite = args.only is not None or not (args.scaling or args.paper)
    tasks = [t for t in TASKS if suite and (args.only is None or t.name in args.only)]
    if args.table and args.quick:
        raise InputError("--table writes benchmark figures: not from a --quick run")
    results = []
    load_before = os.getloadavg()[0]
    for task in tasks:
        if not args.json:
            print(f"running {task.name}: {task.description} ...", file=sys.stderr, flush=True)
        results.append(run_task(task, args.quick))
    load = (load_before, os.getloadavg()[0])
    report: dict = {"tasks": [r.as_dict() | {"load_average": load} for r in results]}
    if args.scaling:
        from .scaling import derivation_scaling

        report["scaling"] = []
        for row in derivation_scaling():  # each N as it finishes
            report["scaling"].append(row)
            if not args.json:
                print(
                    f"derive + generate, {row['n_units']} units: {row['seconds']:.2f} s "
                    f"(load average {row['load_average']:.2f})",
                    flush=True,
                )
    if args.paper:
        from .scaling import paper_run

        report["paper"] = paper_run()
    if args.json:
        # The contract: a list of task objects; extras only when asked for.
        out = report if (args.scaling or args.paper) else report["tasks"]
        json.dump(out, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    if args.quick and results:
        print("(--quick: reduced sizes and rounds, listed below; not the benchmark numbers)")
    table = format_table(results)
    # Idle means nothing else ran: the load before the run (after it, the load average counts
    # this benchmark's own busy core too).
    idle = load[0] < IDLE_LOAD
    print(f"1-minute load average: {load[0]:.2f} before, {load[1]:.2f} after")
    if not idle:
        print(
            f"WARNING: the machine was not idle (load >= {IDLE_LOAD} before the run): the "
            "Python-heavy peers slow down more than compiled code, so the ratios come out too high"
        )
    if results:
        print(table)
    if args.table:
        if not idle:
            raise InputError(
                f"not writing {args.table}: the machine was not idle (load average "
                f"{load[0]:.2f} >= {IDLE_LOAD} before the run); rerun on an idle machine"
            )
        header = f"Load average (1 min) {load[0]:.2f} before, {load[1]:.2f} after.\n\n"
        Path(args.table).write_text(header + table + "\n", encoding="utf-8")
        print(f"wrote {args.table}")
    if "paper" in report:
        p = report["paper"]
        print(
            f"regen-suspension paper: {p['wall_s']:.1f} s wall, {p['cpu_s']:.1f} s CPU, load "
            f"average {p['load_average']:.2f} before; peak "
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
