"""``regen-suspension sweep``: evaluate a design-space sweep into a resumable Parquet dataset."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError
from .commands import SUMMARIES
from .common import COUNT, print_json


def register(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help=SUMMARIES["sweep"],
        description="Sample the designs of a sweep file, evaluate them chunk by chunk "
        "(in-process, on a local Dask cluster, or on an existing one) and stream each finished "
        "chunk into a Parquet dataset folder. Rerunning the same command resumes: finished "
        "chunks are kept. With [pareto] objectives in the spec, prints the best designs and "
        "the size of the Pareto front. See docs/sweeps.md.",
    )
    p.add_argument("spec", metavar="SPEC", type=Path, help="sweep file (TOML)")
    p.add_argument(
        "--out",
        metavar="FILE",
        type=Path,
        help="results dataset folder (default: SPEC with the suffix .parquet)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", metavar="N", type=COUNT, help="run on a local Dask cluster of N processes"
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on an existing Dask cluster, e.g. tcp://host:8786",
    )
    p.add_argument("--figure", metavar="FILE.png", type=Path, help="write the Pareto figure")
    p.add_argument("--json", action="store_true", help="print the run summary as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..design.sweep.execute import require, run_sweep
    from ..design.sweep.spec import load_spec

    require("pyarrow", "regen-suspension sweep")
    if args.workers is not None or args.scheduler is not None:
        require("distributed", "regen-suspension sweep --workers/--scheduler")
    spec = load_spec(args.spec)
    if args.figure is not None and spec.pareto is None:
        raise InputError(f"{args.spec}: --figure needs [pareto] objectives in the spec")
    out = args.out or args.spec.with_suffix(".parquet")
    try:
        summary = run_sweep(
            spec,
            out,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
        )
    except KeyboardInterrupt:
        print(
            f"interrupted; finished chunks are kept in {out}: rerun the same command to resume",
            file=sys.stderr,
        )
        raise
    report = {
        "out": str(summary.out),
        "spec_hash": spec.hash,
        "n_designs": summary.n_designs,
        "n_chunks": summary.n_chunks,
        "chunks_computed": summary.computed,
        "chunks_already_done": summary.skipped,
        "damaged_chunks_recomputed": sorted(summary.damaged),
        "seconds": summary.seconds,
    }
    if spec.pareto is not None:
        report |= _pareto_report(spec, out, args.figure)
    if args.json:
        print_json(report)
        return 0
    damaged = (
        f", {len(summary.damaged)} of them replacing damaged part-files" if summary.damaged else ""
    )
    rate = summary.n_designs * summary.computed / max(summary.n_chunks, 1) / summary.seconds
    print(
        f"{summary.out}: {summary.n_designs} designs in {summary.n_chunks} chunks "
        f"({summary.computed} computed{damaged}, {summary.skipped} already done) in "
        f"{summary.seconds:.1f} s (~{rate:.0f} designs/s)"
    )
    if "pareto_front_size" in report:
        print(f"Pareto front: {report['pareto_front_size']} designs")
        for record in report["best_designs"]:
            values = ", ".join(
                f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                for k, v in record.items()
                if k != "best_in"
            )
            print(f"  best ({record['best_in']}): {values}")
    if args.figure is not None:
        print(f"wrote {args.figure}")
    return 0


def _pareto_report(spec, out: Path, figure: Path | None) -> dict:
    from ..design.sweep.pareto import pareto_mask, summary_table
    from ..design.sweep.store import read_results

    table = read_results(out)
    columns = {name: table.column(name).to_numpy() for name in table.column_names}
    objectives = spec.pareto.objectives
    mask = pareto_mask(columns, objectives)
    if figure is not None:
        from ..figures.pareto import plot_pareto

        plot_pareto(columns, objectives, mask, figure, title=Path(spec.source).name)
    names = [p.name for p in spec.parameters]
    return {
        "pareto_front_size": int(mask.sum()),
        "pareto_front_design_ids": columns["design_id"][mask].tolist(),
        "best_designs": summary_table(columns, objectives, names),
    }
