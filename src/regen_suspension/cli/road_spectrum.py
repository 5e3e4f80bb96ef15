"""``regen-suspension road-spectrum``: ISO 8608 roughness, waviness and class of road tracks.

Contract: ``--json`` prints one object with ``tracks``, one object per track with ``name``,
``roughness_m3`` (fitted G_d(n0) at n0 = 0.1 cycles/m), ``waviness`` (fitted w) and
``iso8608_class`` (A-H), plus ``fit_band_cycles_m``; and the source's settings.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InputError
from ..output_files import check_output_file
from ..roads.profiles import ISO8608_N0, SampledProfile
from ..roads.spectrum import track_spectrum, uniform_samples
from .commands import SUMMARIES
from .common import add_force_option, print_json


def _lateral_list(text: str) -> list[float]:
    try:
        values = [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated v [m], got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError("empty list of lateral positions")
    return values


def register(sub) -> None:
    p = sub.add_parser(
        "road-spectrum",
        help=SUMMARIES["road-spectrum"],
        description="Welch displacement PSD of each track (spatial frequency in cycles/m), the "
        "ISO 8608 law G_d(n0) (n/n0)^-w fitted in third-octave bands over 0.011-2.83 cycles/m "
        "(as far as the track resolves), and the ISO 8608 class of G_d(n0).",
    )
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "--crg",
        type=Path,
        metavar="FILE",
        help="OpenCRG surface: every long section is a track, evaluated by OpenCRG at the "
        "grid's cross sections with the reference line's slope and banking removed",
    )
    source.add_argument(
        "--csv",
        type=Path,
        metavar="FILE",
        help="one track, columns distance_m,height_m (resampled at its smallest spacing)",
    )
    p.add_argument(
        "--lateral",
        type=_lateral_list,
        metavar="V,...",
        help="with --crg: the lateral positions v [m] of the tracks (default: every long "
        "section of the grid)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", type=Path, metavar="FILE.png", help="write the log-log figure")
    add_force_option(p)
    p.set_defaults(run=run)


def _crg_tracks(path: Path, lateral: list[float] | None):
    from ..roads.crg import CrgSurface

    with CrgSurface.open(path) as surface:
        u = surface.cross_sections()
        for v in surface.long_sections if lateral is None else lateral:
            yield f"v = {v:+.3f} m", surface.heights(u, v), surface.du


def run(args: argparse.Namespace) -> int:
    if args.plot is not None:
        check_output_file(args.plot, force=args.force, suffix=".png")
    if args.csv is not None:
        if args.lateral is not None:
            raise InputError("--lateral applies to --crg only")
        heights, dx = uniform_samples(SampledProfile.from_csv(args.csv))
        tracks = [(args.csv.stem, heights, dx)]
        source = {"csv_file": str(args.csv)}
    else:
        tracks = list(_crg_tracks(args.crg, args.lateral))
        source = {"crg_file": str(args.crg)}
    spectra = [track_spectrum(name, h, dx) for name, h, dx in tracks]
    data = source | {
        "n0_cycles_m": ISO8608_N0,
        "sample_spacing_m": tracks[0][2],
        "tracks": [s.as_dict() for s in spectra],
    }
    if args.plot is not None:
        from ..figures.road_spectrum import plot_road_spectra

        data["files"] = [str(plot_road_spectra(spectra, args.plot, (args.csv or args.crg).name))]
    if args.json:
        print_json(data)
        return 0
    spacing = data["sample_spacing_m"]
    print(f"{args.csv or args.crg}: {len(spectra)} track(s), samples every {spacing:g} m")
    print(f"{'track':>16}  {'G_d(n0) (m^3)':>14}  {'w':>6}  class  fit band (cycles/m)")
    for s in spectra:
        lo, hi = s.fit_band
        print(
            f"{s.name:>16}  {s.roughness_m3:14.4g}  {s.waviness:6.3f}  {s.iso8608_class:>5}  "
            f"{lo:.3g}-{hi:.3g}"
        )
    for path in data.get("files", []):
        print(f"wrote {path}")
    return 0
