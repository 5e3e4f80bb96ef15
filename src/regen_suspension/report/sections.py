"""The paper job's report as blocks (see :mod:`.render`): what was run, Table 1 side by side
with the paper, the figures, the energy ledgers, every claim with its verdict, and a plain list
of where the model and the paper disagree."""

from __future__ import annotations

import math

import numpy as np

from .claims import REFUTED
from .paper_values import TABLE_1, TEXT_MODE_2_HZ
from .render import Bullets, Figure, Heading, Paragraph, Table
from .validity import evidence, overall_verdict, validity_blocks


def _g(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def _axles(vehicle) -> list[tuple[float, list]]:
    """Units grouped by x position, front first: [(x, [units])]."""
    groups: dict[float, list] = {}
    for u in vehicle.units:
        groups.setdefault(round(u.x, 9), []).append(u)
    return sorted(groups.items(), key=lambda kv: -kv[0])


def ride_frequencies(vehicle) -> tuple[float, float] | None:
    """Uncoupled ride frequencies [Hz] of the front and rear ends of a two-axle vehicle.

    Each end: its springs in series with its tires, carrying the static share of the sprung
    mass over that axle, M (distance of the other axle from the mass centre) / wheelbase.
    """
    axles = _axles(vehicle)
    if len(axles) != 2:
        return None
    (xf, front), (xr, rear) = axles
    base = xf - xr
    out = []
    for units, arm in ((front, -xr), (rear, xf)):
        k = sum(
            u.spring_stiffness * u.tire_stiffness / (u.spring_stiffness + u.tire_stiffness)
            for u in units
        )
        out.append(math.sqrt(k / (vehicle.body.mass * arm / base)) / (2 * math.pi))
    return out[0], out[1]


def _end_motion(results, mode: int) -> tuple[float, float]:
    """Largest |Z_l| over the front units and over the rear units for a mode (0-based)."""
    model = results.model
    z = np.abs(model.body_point_matrix @ results.modes.shapes[:, mode])
    x = np.array([u.x for u in model.vehicle.units])
    return float(z[x == x.max()].max()), float(z[x == x.min()].max())


def table1_blocks(results) -> tuple[list, list[str]]:
    modes = results.modes
    rows = []
    for i, paper in enumerate(TABLE_1):
        f, w = modes.frequencies_hz[i], modes.omega[i]
        rows.append(
            (
                str(i + 1),
                f"{paper.f_hz:.4f}",
                f"{f:.5f}",
                f"{f - paper.f_hz:+.1e}",
                f"{paper.omega_rad_s:.4f}",
                f"{w:.4f}",
                f"{2 * math.pi * paper.f_hz:.4f}",
                paper.symmetry,
                modes.symmetry[i],
                paper.shape,
                modes.motion[i],
            )
        )
    table = Table(
        (
            "mode",
            "paper f (Hz)",
            "ours f (Hz)",
            "ours − paper (Hz)",
            "paper ω (rad/s)",
            "ours ω (rad/s)",
            "2π × paper f",
            "paper sym.",
            "ours sym.",
            "paper shape",
            "ours (dominant motion)",
        ),
        tuple(rows),
    )
    df = np.abs(modes.frequencies_hz - [p.f_hz for p in TABLE_1])
    omega_gap = max(abs(p.omega_rad_s - 2 * math.pi * p.f_hz) for p in TABLE_1)
    sym_ok = all(p.symmetry == s for p, s in zip(TABLE_1, modes.symmetry, strict=True))
    notes = [
        f"Frequencies: largest |ours − paper| = {df.max():.1e} Hz (mode {int(np.argmax(df)) + 1}); "
        f"{int(np.sum(df < 5e-5))} of 7 agree to the printed four decimals.",
        f"The paper's ω column is not 2π times its f column (largest gap {omega_gap:.1e} rad/s, "
        f"e.g. 2π × 1.3274 = {2 * math.pi * 1.3274:.4f}, printed 8.3401); ours is ω = 2πf.",
        "Symmetry (S/AS): "
        + (
            "identical to the paper for all seven modes."
            if sym_ok
            else "differs from the paper (see table)."
        ),
    ]
    disagreements = [notes[1]]
    ride = ride_frequencies(results.vehicle)
    front2, rear2 = _end_motion(results, 1)
    front3, rear3 = _end_motion(results, 2)
    swap = (
        "Modes 2 and 3: the paper labels mode 2 'rear pitch' and mode 3 'front pitch'. Here mode 2 "
        f"moves the front end most (largest |Z| front {front2:.3g}, rear {rear2:.3g} per unit "
        f"modal mass) and mode 3 the rear (front {front3:.3g}, rear {rear3:.3g}): the labels are "
        "swapped."
    )
    if ride:
        swap += (
            f" That is physical: the front end's uncoupled ride frequency is {ride[0]:.3f} Hz and "
            f"the rear's {ride[1]:.3f} Hz (springs in series with tires, static share of the "
            "sprung mass), so the lower body mode belongs to the front."
        )
    notes.append(swap)
    disagreements.append(swap)
    heave = (
        "Modes 5 and 7 are in-phase (heave) motions of the rear and front unsprung masses; the "
        "paper's Table 1 calls them 'pitch' (its text and docs/model.md: heave)."
    )
    notes.append(heave)
    disagreements.append(heave)
    notes.append(
        f"The paper's text gives mode 2 once as {TEXT_MODE_2_HZ} Hz; its Table 1 and Fig. 2 give "
        "1.3414 Hz, which is what we get."
    )
    return [table, Bullets(tuple(notes))], disagreements


def _figure_blocks(artefacts, numbers) -> list:
    blocks = []
    for item in artefacts.figures:
        if int(item.number) in numbers:
            blocks.append(Figure(item.path, item.caption))
            blocks.append(Paragraph("Data: " + ", ".join(f"`{d}`" for d in item.data)))
    return blocks


def ledger_blocks(results, artefacts) -> list:
    rows = []
    runs = [("right-side sinusoid", r) for r in results.sine_runs]
    runs += [("bump on units 1, 3", r) for r in results.bump_runs]
    for name, run in runs:
        led = run.ledger
        rows.append(
            (
                name,
                f"{run.speed:g}",
                ", ".join(f"{e:.4g}" for e in led.input_energy_j),
                ", ".join(f"{e:.4g}" for e in led.harvested_energy_j),
                f"{led.total_input_j:.5g}",
                f"{led.total_harvested_j:.5g}",
                f"{led.residual_j:.2e}",
                f"{led.relative_residual:.1e}",
                f"{led.relative_residual_physical:.1e}",
            )
        )
    table = Table(
        (
            "run",
            "V (m/s)",
            "input energy per wheel (J)",
            "harvested per unit (J)",
            "total input (J)",
            "total harvested (J)",
            "residual (J)",
            "relative residual",
            "relative residual, physical split",
        ),
        tuple(rows),
    )
    spectral = [
        float(np.max(np.abs(s.powers.residual_w)) / np.max(np.abs(s.input_power_total)))
        for specs in results.spectra.values()
        for s in specs
    ]
    text = (
        f"Time histories over {results.config.duration:g} s: residual = E_in − ΔT − ΔΠ − D "
        "(paper split; powers integrated by the trapezoidal rule, so the residual is that rule's "
        "O(dt²) error). The physical split also integrates the road rate ḣ, which jumps where "
        "the bump starts and ends; the trapezoidal rule is only O(dt) there, hence its larger "
        "residual for the bump. Frequency spectra: the mean "
        "input power minus the mean dissipation, relative to the largest mean input, is at most "
        f"{max(spectral):.1e} over all cases. Data: `{artefacts.tables['ledgers']}`."
    )
    return [table, Paragraph(text)]


def _upper_verdict(text: str) -> str:
    """'confirmed (linear model only)' -> 'CONFIRMED (linear model only)'."""
    word, _, rest = text.partition(" ")
    return f"{word.upper()} {rest}".strip()


def claims_summary(claims, full_claims) -> Table:
    """One row per claim: the linear model's verdict, the full vehicle's (where the claim is
    about time histories, which both models run), the overall verdict and the evidence."""
    full = {c.key: c for c in full_claims}
    rows = []
    for i, c in enumerate(claims, 1):
        other = full.get(c.key)
        rows.append(
            (
                str(i),
                c.statement,
                c.verdict.upper(),
                "not run (spectra are linear only)" if other is None else other.verdict.upper(),
                _upper_verdict(overall_verdict(c, other)),
                evidence(c if other is None else other),
                c.source,
            )
        )
    header = ("#", "claim", "linear model", "full vehicle", "overall", "evidence", "source")
    return Table(header, tuple(rows))


def claim_blocks(claims) -> list:
    """The claims in detail: every check of the linear model's evaluation."""
    blocks = []
    for i, c in enumerate(claims, 1):
        blocks.append(Heading(f"{i}. {c.statement} — {c.verdict.upper()}", 3))
        blocks.append(Paragraph(f"Source: {c.source}. Key: `{c.key}`."))
        items = [
            f"[{'pass' if ch.passed else 'FAIL'}] {ch.description}: {ch.detail}" for ch in c.checks
        ]
        items += [f"Note: {n}" for n in c.notes]
        blocks.append(Bullets(tuple(items)))
    return blocks


def build_document(results, claims, full_claims, artefacts, elapsed_s: float) -> list:
    """The report's blocks; ``full_claims`` are the time-domain claims on the full vehicle."""
    cfg = results.config
    omega = results.omega
    table1, disagreements = table1_blocks(results)
    blocks = [
        Heading("Reproduction of the paper: full-vehicle electromagnetic harvesting suspension", 1),
        Paragraph(
            f"Written by `regen-suspension paper` for the built-in vehicle ({results.vehicle.name}"
            f", {results.model.n_units} units, {results.model.n_dofs} DOFs) in {elapsed_s:.1f} s "
            "(before writing this report). Nothing is tuned to agree with the paper."
        ),
        Heading("What was run", 2),
        Bullets(
            (
                f"Spectra (Figs. 3-9): {omega.size} road frequencies ω = βV from {omega.min():g} "
                f"to {omega.max():g} rad/s (β = {cfg.wavenumber:g} rad/m, so ω = V), refined "
                "near every natural frequency; harvester damping "
                + ", ".join(f"{100 * s:g} %" for s in cfg.damping_scales)
                + " of C_l; mode summation with the full, non-diagonal modal damping "
                "(largest relative difference to the direct solve: "
                f"{results.modal_direct_error:.1e}, kinetic-energy norm per frequency). "
                "Responses per unit road height, powers per unit height squared.",
                "Powers follow the paper's split: input P_l = ż_l (k_l h_l + c_l ḣ_l); collected "
                "power is the harvesters' C_l (Ż_l − ż_l)² (all of it reaches the load, the "
                "paper's r → 0); collection ratio ⟨P̂⟩/⟨P⟩.",
                "Time histories (Figs. 10-15): Newmark average acceleration (β = 1/4, γ = 1/2), "
                f"Δt = {cfg.dt:g} s, {cfg.duration:g} s from rest; road height H = "
                f"{cfg.height:g} m. The road starts at the front wheels at t = 0 and is even "
                "before, so the rear wheels meet it (a + b)/V later (Eq. 21). The bump is the "
                "correct delayed half sine on the rear wheel: h = H sin(β(Vt − (a + b))) for "
                "(a + b)/V ≤ t ≤ (a + b + x₀)/V; the paper's Eq. 42-3 misprints it as sin(Vt) on "
                "(a + b)/V < t < x₀/V and is not copied.",
                "Speeds: the bump at V = "
                + ", ".join(f"{v:g}" for v in cfg.bump_speeds)
                + " m/s as in the paper. The paper does not say which speeds Figs. 10-11 use; it "
                "says the powers peak at V = 50 m/s, so the right-side sinusoid is run at V = "
                + ", ".join(f"{v:g}" for v in cfg.sine_speeds)
                + " m/s.",
            )
        ),
        Heading("Claims: summary", 2),
        Paragraph(
            "Each claim judged on the linear model (the paper's) and, for the time histories, "
            "on the full vehicle (weight, tires that lift off). The overall verdict is never "
            "'confirmed' for what the full vehicle refutes; the evidence is the full vehicle's "
            "where it ran the claim."
        ),
        claims_summary(claims, full_claims),
        Heading("Table 1: natural modes, ours beside the paper's printed values", 2),
        *table1,
        Paragraph(f"Data: `{artefacts.tables['table1']}`."),
        *_figure_blocks(artefacts, {2}),
        Heading("Frequency spectra, symmetric sinusoid (Figs. 3-5)", 2),
        *_figure_blocks(artefacts, {3, 4, 5}),
        Heading("Frequency spectra, right-side sinusoid (Figs. 6-9)", 2),
        *_figure_blocks(artefacts, {6, 7, 8, 9}),
        *validity_blocks(results, claims, full_claims),
        Heading("Time histories, right-side sinusoid (Figs. 10-11)", 2),
        *_figure_blocks(artefacts, {10, 11}),
        Heading("Time histories, half-sine bump on units 1 and 3 (Figs. 12-15)", 2),
        *_figure_blocks(artefacts, {12, 13, 14, 15}),
        Heading("Energy ledgers", 2),
        *ledger_blocks(results, artefacts),
        Heading("Claims in detail", 2),
        *claim_blocks(claims),
        Paragraph(f"Data: `{artefacts.tables['claims']}`."),
        Heading("Where the model and the paper disagree", 2),
    ]
    refuted = [f"Refuted: {c.statement}" for c in claims if c.verdict == REFUTED]
    blocks.append(
        Bullets(
            tuple(
                disagreements
                + [
                    "Eq. 42-3 (rear-wheel bump input) is misprinted in the paper; the correct "
                    "delayed form is used.",
                    *refuted,
                ]
            )
        )
    )
    return blocks
