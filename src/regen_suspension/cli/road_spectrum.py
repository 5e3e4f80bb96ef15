"""``regen-suspension road-spectrum``: ISO 8608 roughness, waviness and class of road tracks.

Contract: ``--json`` prints one object with ``tracks``, one object per track with ``name``,
``roughness_m3`` (fitted G_d(n0) at n0 = 0.1 cycles/m), ``waviness`` (fitted w) and
``iso8608_class`` (A-H), plus ``fit_band_cycles_m``; ``psd_table`` (the third-octave PSD
averaged over the tracks, ``wavenumber_cycles_per_m`` and ``psd_m3``, with its ISO 8608 fit
``iso8608_fit_m3``: what ``--road-psd`` reads); and the source's settings.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..output_files import check_output_file, check_output_folder
from ..roads.profiles import ISO8608_N0, SampledProfile
from ..roads.shaping import PSD_COLUMNS, RoadSpectrum
from ..roads.spectrum import track_spectrum, uniform_samples
from ..tables import write_csv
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
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help=f"write {PSD_FILE} (the measured third-octave PSD, mean over the tracks, and its "
        f"ISO 8608 fit: the table --road-psd reads) and {JSON_FILE} into DIR (created if "
        "missing; existing files are kept unless --force)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", type=Path, metavar="FILE.png", help="write the log-log figure")
    add_force_option(p)
    p.set_defaults(run=run)


PSD_FILE = "road_psd.csv"
JSON_FILE = "road_spectrum.json"


def psd_table(spectra) -> dict:
    """The measured PSD for ``--road-psd``: third-octave means [m^3] averaged over the tracks
    at the centres every track holds [cycles/m], and the ISO 8608 law fitted to it."""
    common = set.intersection(*(set(s.band_n.tolist()) for s in spectra))
    n = np.array(sorted(common))
    if n.size < 3:
        raise InputError("the tracks share fewer than 3 third-octave bands: no common PSD table")
    psd = np.mean([s.band_psd[np.isin(s.band_n, n)] for s in spectra], axis=0)
    law = RoadSpectrum.from_table(n, psd, "measured")
    return {
        PSD_COLUMNS[0]: n.tolist(),
        PSD_COLUMNS[1]: psd.tolist(),
        "iso8608_fit_m3": (law.roughness_m3 * (n / ISO8608_N0) ** -law.waviness).tolist(),
    }


def _write_out(folder: Path, data: dict) -> list[Path]:
    paths = [folder / PSD_FILE, folder / JSON_FILE]
    folder.mkdir(parents=True, exist_ok=True)
    write_csv(paths[0], data["psd_table"])
    paths[1].write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    return paths


def _crg_tracks(path: Path, lateral: list[float] | None):
    from ..roads.crg import CrgSurface

    with CrgSurface.open(path) as surface:
        u = surface.cross_sections()
        for v in surface.long_sections if lateral is None else lateral:
            yield f"v = {v:+.3f} m", surface.heights(u, v), surface.du


def run(args: argparse.Namespace) -> int:
    if args.plot is not None:
        check_output_file(args.plot, force=args.force, suffix=".png")
    if args.out is not None:
        check_output_folder(args.out, (PSD_FILE, JSON_FILE), force=args.force)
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
        "psd_table": psd_table(spectra),
    }
    if args.out is not None:
        data["files"] = [str(p) for p in _write_out(args.out, data)]
    if args.plot is not None:
        from ..figures.road_spectrum import plot_road_spectra

        plot = plot_road_spectra(spectra, args.plot, (args.csv or args.crg).name)
        data["files"] = [*data.get("files", []), str(plot)]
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
