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

import numpy as np

from ..full_vehicle.static import static_state
from ..full_vehicle.validity import contact_amplitude
from ..linear.harmonic import tire_load_amplitude
from .claims import CONFIRMED, REFUTED, Check, Claim
from .render import Heading, Paragraph, Table


def contact_amplitudes(results) -> dict[str, list[np.ndarray]]:
    """Per spectra pattern and damping case: the largest road amplitude [m] per frequency at
    which every tire keeps contact (static load over the dynamic tire load per metre)."""
    static = static_state(results.model)
    return {
        pattern: [
            contact_amplitude(static, tire_load_amplitude(s.model, s.response) / s.height)
            for s in specs
        ]
        for pattern, specs in results.spectra.items()
    }


def _bands(omega: np.ndarray, lost: np.ndarray) -> str:
    """The frequency bands [rad/s] where ``lost`` holds, e.g. '5.2–61 rad/s'."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], lost.astype(int), [0]])))
    return ", ".join(
        f"{omega[a]:.3g}–{omega[b - 1]:.3g}" for a, b in zip(edges[::2], edges[1::2], strict=True)
    )


def contact_verdict(specs, amplitudes, height: float) -> str:
    """Where the spectra of one road pattern hold for a road of amplitude ``height`` [m]."""
    lost = []
    for s, amp in zip(specs, amplitudes, strict=True):
        below = amp < height
        if below.any():
            lost.append(f"{100 * s.damping_scale:g} % C at ω = {_bands(s.omega, below)} rad/s")
    least = min(float(a.min()) for a in amplitudes)
    where = next(
        s.omega[np.argmin(a)] for s, a in zip(specs, amplitudes, strict=True) if a.min() == least
    )
    head = (
        f"Validity: a tire keeps contact up to a road amplitude H_max(ω) = static load / dynamic "
        f"tire load per m (least {least:.3g} m, at ω = {where:.3g} rad/s). For the paper's "
        f"H = {height:g} m "
    )
    if not lost:
        return head + "every tire keeps contact at every frequency: the linear spectra hold."
    return (
        head
        + "a tire leaves the road (the linear spectra do not hold) for "
        + "; ".join(lost)
        + "."
    )


def time_verdict(linear_runs, full_runs) -> str:
    """Caption sentence: whether the linear runs of a figure hold, with the numbers."""
    least = [float(r.validity.min_tire_load_n.min()) for r in linear_runs]
    pulling = [float(r.validity.airborne_time_s.max()) for r in linear_runs]
    airborne = [float(r.validity.airborne_time_s.max()) for r in full_runs]
    static = linear_runs[0].static.tire_load
    loads = f"{static.min() / 1e3:.3g}–{static.max() / 1e3:.3g} kN of static load"
    if max(pulling) == 0.0:
        return (
            f"Validity: every tire keeps pushing in the linear runs (least tire load "
            f"{min(least) / 1e3:.3g} kN, {loads}), so the linear curves hold; full vehicle "
            "dashed."
        )
    return (
        f"Validity: NOT within the linear model's range. The linear tire pulls on the road with "
        f"up to {-min(least) / 1e3:.3g} kN against {loads}, for up to {max(pulling):.3g} s per "
        f"run; on the full vehicle (dashed) wheels are airborne for {min(airborne):.3g}–"
        f"{max(airborne):.3g} s. Read the solid (linear) curves as the paper's model, the "
        "dashed ones as the vehicle's."
    )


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
    """The paper's time-domain claims evaluated on the nonlinear runs (the sinusoid's power
    peak on the runs' last 0.5 s, as the full vehicle has no steady-state spectrum)."""
    swapped = replace(
        results,
        spectra={},
        sine_runs=results.nonlinear_sine_runs,
        bump_runs=results.nonlinear_bump_runs,
    )
    full = [c for c in evaluate_claims(swapped) if c.key in RUN_CLAIMS]
    sine = sine_peak_claim(results.nonlinear_sine_runs)
    return full if sine is None else [*full, sine]


def sine_peak_claim(runs) -> Claim | None:
    """The sinusoid claim (collected power largest at 50 m/s) judged on the mean collected
    power of the runs' last 0.5 s; None without a run at 50 m/s and another speed."""
    runs = sorted(runs, key=lambda r: r.speed)
    if len(runs) < 2 or 50.0 not in [r.speed for r in runs]:
        return None
    late = [float(r.harvested_power_w.sum(axis=1)[r.t >= r.t[-1] - 0.5].mean()) for r in runs]
    best = runs[int(np.argmax(late))].speed
    return Claim(
        "sine-power-peaks-at-50",
        "paper Sec. 4.3.2, Fig. 11",
        "Right-side sinusoid of 0.2 m: the collected power is largest at V = 50 m/s.",
        (
            Check(
                "mean collected power over the last 0.5 s largest at V = 50 m/s",
                best == 50.0,
                "; ".join(
                    f"V = {r.speed:g} m/s: {p:.3g} W" for r, p in zip(runs, late, strict=True)
                )
                + f" (largest at {best:g} m/s)",
            ),
        ),
    )


def evidence(claim) -> str:
    """What the numbers show: the failed checks' numbers for a refuted claim, all otherwise."""
    if claim.verdict == REFUTED:
        return "; ".join(
            f"{c.detail} — so NOT: {c.description}" for c in claim.checks if not c.passed
        )
    return "; ".join(c.detail for c in claim.checks)


def overall_verdict(linear, full) -> str:
    """One verdict from the linear model's and the full vehicle's; never "confirmed" for what
    the full vehicle refutes."""
    if full is None:
        return f"{linear.verdict} (linear model only)"
    if full.verdict == REFUTED:
        return REFUTED
    if linear.verdict == CONFIRMED:
        return CONFIRMED
    return "refuted by the linear model, holds on the full vehicle"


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
    order = ", ".join(f"{i} {u.name}" for i, u in enumerate(results.vehicle.units, 1))
    per_unit = f"per unit {', '.join(str(i) for i in range(1, results.model.n_units + 1))}"
    blocks.append(
        Table(
            (
                "case",
                f"linear: least tire load (kN), units {order}",
                f"linear: time pulling (s), {per_unit}",
                f"full vehicle: airborne (s), {per_unit}",
                f"linear: max compression (m), {per_unit}",
                f"linear: harvested (J), {per_unit}",
                f"full vehicle: harvested (J), {per_unit}",
                "total harvested, linear / full vehicle (J)",
                "peak heave acc., linear / full vehicle (m/s²)",
            ),
            tuple(validity_rows(results)),
        )
    )
    verdicts = {c.key: c for c in full_claims}
    rows = [
        (c.statement, c.verdict, verdicts[c.key].verdict, evidence(verdicts[c.key]))
        for c in claims
        if c.key in verdicts
    ]
    if rows:
        blocks.append(
            Paragraph(
                "The paper's time-domain claims judged under both models (evidence of the "
                "nonlinear runs):"
            )
        )
        blocks.append(
            Table(("claim", "linear model", "full vehicle", "full-vehicle evidence"), tuple(rows))
        )
    return blocks
