"""The paper report's "Where the linear model holds" section.

For every time-domain case of the paper the linear run's validity (least tire load, time the
linear tire pulls on the road, travel) beside the same case on the full vehicle (weight,
tire lift-off; :mod:`regen_suspension.full_vehicle.nonlinear`): harvested energy per unit and in
total,
peak body acceleration, airborne time. The paper's time-domain claims are judged again on the
nonlinear runs.
"""

from __future__ import annotations

from dataclasses import replace

from .render import Heading, Paragraph, Table


def _case(kind: str, run) -> str:
    return f"{kind}, V = {run.speed:g} m/s"


def _units(values, fmt: str = "{:.4g}") -> str:
    return ", ".join(fmt.format(v) for v in values)


def validity_rows(results) -> list[tuple[str, ...]]:
    """One row per paper case: the linear run's validity and both models' outcomes."""
    rows = []
    pairs = [("sine", results.sine_runs, results.nonlinear_sine_runs)]
    pairs.append(("bump", results.bump_runs, results.nonlinear_bump_runs))
    for kind, linear, nonlinear in pairs:
        for lin, full in zip(linear, nonlinear, strict=True):
            v, w = lin.validity, full.validity
            rows.append(
                (
                    _case(kind, lin),
                    _units(v.min_tire_load_n / 1e3, "{:.3g}"),
                    _units(v.airborne_time_s, "{:.3g}"),
                    _units(w.airborne_time_s, "{:.3g}"),
                    _units(v.max_suspension_compression_m, "{:.3g}"),
                    _units(lin.ledger.harvested_energy_j, "{:.4g}"),
                    _units(full.ledger.harvested_energy_j, "{:.4g}"),
                    f"{lin.ledger.total_harvested_j:.4g} / {full.ledger.total_harvested_j:.4g}",
                    f"{lin.peak_body_acceleration:.3g} / {full.peak_body_acceleration:.3g}",
                )
            )
    return rows


# Claims whose checks read the time-domain runs (the others use the linear spectra).
RUN_CLAIMS = (
    "bump-share-by-speed",
    "bump-energy-grows-with-speed",
    "rear-wheel-delay",
    "bump-hit-units-dominate",
)


def nonlinear_claims(results, evaluate_claims) -> list:
    """The paper's time-domain claims evaluated on the nonlinear runs."""
    swapped = replace(
        results,
        spectra={},
        sine_runs=results.nonlinear_sine_runs,
        bump_runs=results.nonlinear_bump_runs,
    )
    return [c for c in evaluate_claims(swapped) if c.key in RUN_CLAIMS]


def sine_peak_row(results) -> tuple[str, ...] | None:
    """The sinusoid claim (powers largest at 50 m/s) judged on the runs' last 0.5 s."""
    pairs = sorted(
        zip(results.sine_runs, results.nonlinear_sine_runs, strict=True), key=lambda p: p[0].speed
    )
    if len(pairs) < 2 or 50.0 not in [lin.speed for lin, _ in pairs]:
        return None

    def late(run):
        return float(run.harvested_power_w.sum(axis=1)[run.t >= run.t[-1] - 0.5].mean())

    verdicts = []
    for index in (0, 1):
        means = [late(p[index]) for p in pairs]
        best = pairs[int(max(range(len(means)), key=means.__getitem__))][0].speed
        verdicts.append(("confirmed" if best == 50.0 else "refuted", means))
    evidence = "; ".join(
        f"V = {lin.speed:g} m/s: {m:.3g} W"
        for (lin, _), m in zip(pairs, verdicts[1][1], strict=True)
    )
    return (
        "Right-side sinusoid of 0.2 m: the collected power is largest at V = 50 m/s (mean over "
        "the last 0.5 s of each run).",
        verdicts[0][0],
        verdicts[1][0],
        evidence,
    )


def validity_blocks(results, claims, full_claims) -> list:
    """Blocks of the section; ``claims`` (linear) and ``full_claims`` (nonlinear runs)."""
    static = results.nonlinear_bump_runs[0].static if results.nonlinear_bump_runs else None
    blocks = [Heading("Where the linear model holds", 2)]
    if static is not None:
        blocks.append(
            Paragraph(
                "The linear model is the small-motion limit of the full vehicle about its static "
                "equilibrium. Static tire loads under g = "
                f"{static.gravity:g} m/s² (from the derived stiffness matrix): "
                f"{_units(static.tire_load, '{:.6g}')} N for units 1..N. A linear result holds "
                "while every tire still pushes (static plus dynamic load > 0). The same cases "
                "were run on the full vehicle (`simulate --model nonlinear`: weight, a tire "
                "that can push but never pull, CVODES)."
            )
        )
    blocks.append(
        Table(
            (
                "case",
                "linear: least tire load (kN)",
                "linear: time pulling (s)",
                "nonlinear: airborne (s)",
                "linear: max compression (m)",
                "linear: harvested (J)",
                "nonlinear: harvested (J)",
                "total harvested, linear / nonlinear (J)",
                "peak heave acc., linear / nonlinear (m/s²)",
            ),
            tuple(validity_rows(results)),
        )
    )
    verdicts = {c.key: c for c in full_claims}
    rows = []
    for c in claims:
        if c.key not in verdicts:
            continue
        full = verdicts[c.key]
        evidence = "; ".join(f"{k.description}: {k.detail}" for k in full.checks)
        rows.append((c.statement, c.verdict, full.verdict, evidence))
    sine = sine_peak_row(results)
    if sine is not None:
        rows.append(sine)
    if rows:
        blocks.append(
            Paragraph(
                "The paper's time-domain claims judged under both models (evidence of the "
                "nonlinear runs):"
            )
        )
        blocks.append(
            Table(("claim", "linear model", "nonlinear model", "nonlinear evidence"), tuple(rows))
        )
    return blocks
