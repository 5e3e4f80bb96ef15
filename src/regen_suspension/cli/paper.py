"""``regen-suspension paper``: reproduce every result of the paper on the built-in vehicle."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..report.output_folder import MANIFEST
from ..report.paper import DEFAULT_OUT, default_workers
from .commands import SUMMARIES
from .common import COUNT


def register(sub) -> None:
    p = sub.add_parser(
        "paper",
        help=SUMMARIES["paper"],
        description="Recompute Table 1 and Figs. 2-15 of the paper on its case-study vehicle, "
        "evaluate each of its claims (confirmed/refuted, with numbers) and write report.md, a "
        "self-contained report.html, figures/*.png and data/*.csv (the data of every figure). "
        f"Re-running into the same folder first removes the files listed in its {MANIFEST}; "
        "no other file is ever overwritten or deleted.",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        default=DEFAULT_OUT,
        help=f"output folder (default: ./{DEFAULT_OUT})",
    )
    p.add_argument(
        "--jobs",
        type=COUNT,
        default=default_workers(),
        metavar="N",
        help="processes drawing figures and writing data (default: %(default)s)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help=f"write into a non-empty folder that holds no {MANIFEST} of this job (beside its "
        "files, none of which is overwritten)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..report.paper import run_paper  # matplotlib only when needed
    from ..report.validity import overall_verdict

    result = run_paper(args.out, progress=not args.no_progress, workers=args.jobs, force=args.force)
    full = {c.key: c for c in result.full_claims}
    verdicts = ", ".join(f"{c.key}: {overall_verdict(c, full.get(c.key))}" for c in result.claims)
    print(f"wrote {result.report_md} and {result.report_html} ({len(result.files)} files)")
    print(f"claims: {verdicts}")
    print(f"took {result.elapsed_s:.1f} s")
    return 0
