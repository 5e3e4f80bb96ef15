"""The files of the paper job: one PNG per paper figure and the CSV data behind each.

:func:`artefact_jobs` plans every file (name, caption, which data it shows) and returns the
writing as independent jobs, so they can run in parallel.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from ..figures import spectra as fig_spectra
from ..figures import time_histories as fig_time
from ..tables import write_csv
from .paper_values import TABLE_1
from .validity import contact_amplitudes, contact_verdict, evidence, overall_verdict, time_verdict

_SYMBOLS = {"roll": "θX", "pitch": "θY"}
# Relative drawing cost of the figure functions (panels drawn), for the order of the jobs.
_DRAWING_COST = {
    "plot_unit_spectra": 9,
    "plot_body_spectra": 8,
    "plot_displacements": 8,
    "plot_modes": 7,
    "plot_unit_powers": 6,
    "plot_power_spectra": 4,
    "plot_body_motion": 3,
    "plot_total_powers": 2,
}


@dataclass(frozen=True)
class FigureItem:
    """A figure of the report: PNG path and CSV paths relative to the folder, caption."""

    number: str
    path: str
    caption: str
    data: tuple[str, ...]


@dataclass
class Artefacts:
    folder: Path
    figures: list[FigureItem]
    tables: dict[str, str]  # table key -> CSV path relative to the folder
    jobs: list[Callable[[], Path]]

    @property
    def files(self) -> list[Path]:
        paths = [f.path for f in self.figures] + [d for f in self.figures for d in f.data]
        return sorted({self.folder / p for p in (*paths, *self.tables.values())})


def spectra_csv(pattern: str, scale: float) -> str:
    return f"data/spectra_{pattern}_{round(100 * scale):03d}pct.csv"


def run_csv(kind: str, speed: float) -> str:
    return f"data/{kind}_v{speed:g}.csv"


def _write(folder: Path, relative: str, columns: Callable[[], dict]) -> Path:
    return write_csv(folder / relative, columns())


def _modes_columns(results) -> dict:
    modes = results.modes
    n = len(modes.omega)
    paper = TABLE_1 if n == len(TABLE_1) else ()
    cols = {
        "mode": np.arange(1, n + 1),
        "f_hz": modes.frequencies_hz,
        "omega_rad_s": modes.omega,
        "symmetry": np.array(modes.symmetry),
        "motion": np.array(modes.motion),
    }
    if paper:
        cols |= {
            "paper_f_hz": np.array([p.f_hz for p in paper]),
            "paper_omega_rad_s": np.array([p.omega_rad_s for p in paper]),
            "paper_symmetry": np.array([p.symmetry for p in paper]),
            "paper_shape": np.array([p.shape for p in paper]),
        }
    return cols


def _shape_columns(results) -> dict:
    model, modes = results.model, results.modes
    cols = {
        "dof": np.array(model.dofs + tuple(f"body_point_{i + 1}" for i in range(model.n_units)))
    }
    full = np.vstack([modes.shapes, model.body_point_matrix @ modes.shapes])
    for i in range(full.shape[1]):
        cols[f"mode_{i + 1}"] = full[:, i]
    return cols


def _ledger_columns(results) -> dict:
    runs = [("sine_right", r) for r in results.sine_runs]
    runs += [("bump_units13", r) for r in results.bump_runs]
    n = results.model.n_units
    cols: dict[str, list] = {"run": [], "speed_m_s": []}
    for kind, run in runs:
        led = run.ledger
        cols["run"].append(kind)
        cols["speed_m_s"].append(run.speed)
        for i in range(n):
            cols.setdefault(f"input_energy_{i + 1}_j", []).append(led.input_energy_j[i])
        for i in range(n):
            cols.setdefault(f"harvested_energy_{i + 1}_j", []).append(led.harvested_energy_j[i])
        extra = {
            "input_energy_total_j": led.total_input_j,
            "harvested_energy_total_j": led.total_harvested_j,
            "tire_dissipation_total_j": float(led.tire_dissipation_j.sum()),
            "kinetic_change_j": led.kinetic_change_j,
            "potential_change_j": led.potential_change_j,
            "residual_j": led.residual_j,
            "relative_residual": led.relative_residual,
            "residual_physical_j": led.residual_physical_j,
            "relative_residual_physical": led.relative_residual_physical,
        }
        for key, value in extra.items():
            cols.setdefault(key, []).append(value)
    return {k: np.array(v) for k, v in cols.items()}


def _claims_columns(claims, full_claims) -> dict:
    full = {c.key: c for c in full_claims}
    return {
        "claim": np.array([c.key for c in claims]),
        "verdict": np.array([c.verdict for c in claims]),
        "full_vehicle_verdict": np.array(
            [full[c.key].verdict if c.key in full else "not run" for c in claims]
        ),
        "overall_verdict": np.array([overall_verdict(c, full.get(c.key)) for c in claims]),
        "statement": np.array([c.statement for c in claims]),
        "evidence": np.array([" | ".join(ch.detail for ch in c.checks) for c in claims]),
        "full_vehicle_evidence": np.array(
            [evidence(full[c.key]) if c.key in full else "" for c in claims]
        ),
    }


def contact_csv(pattern: str) -> str:
    return f"data/contact_amplitude_{pattern}.csv"


def _contact_columns(specs, amplitudes) -> dict:
    cols = {"omega_rad_s": specs[0].omega}
    for s, amplitude in zip(specs, amplitudes, strict=True):
        cols[f"max_road_amplitude_{round(100 * s.damping_scale):03d}pct_m"] = amplitude
    return cols


def artefact_jobs(results, claims, folder: Path, full_claims=()) -> Artefacts:
    """Plan the figures and tables of ``results`` in ``folder``; nothing is written yet.
    ``full_claims``: the time-domain claims judged on the full vehicle (claims table)."""
    from ..figures.modes import plot_modes

    folder = Path(folder)
    jobs: list[Callable[[], Path]] = []  # the data files
    drawing: list[Callable[[], Path]] = []  # the figures, which cost most: run first
    figures: list[FigureItem] = []
    tables = {
        "table1": "data/table1_modes.csv",
        "ledgers": "data/energy_ledgers.csv",
        "claims": "data/claims.csv",
    }
    jobs.append(partial(_write, folder, tables["table1"], partial(_modes_columns, results)))
    jobs.append(partial(_write, folder, tables["ledgers"], partial(_ledger_columns, results)))
    jobs.append(
        partial(_write, folder, tables["claims"], partial(_claims_columns, claims, full_claims))
    )

    def figure(number, name, caption, data, draw):
        path = f"figures/fig{number:02d}_{name}.png"
        figures.append(FigureItem(f"{number}", path, caption, tuple(data)))
        drawing.append(partial(draw, folder / path))

    figure(
        2,
        "modes",
        "Fig. 2: the seven undamped natural modes, side view of each side (front at the left, "
        "horizontal axis the distance behind the front axle); shapes mass-normalised "
        "(φᵀMφ = 1), each drawn with its largest vertical displacement (stated in the panel, "
        "m/√kg) at 0.4 of the level spacing.",
        ["data/fig02_mode_shapes.csv", tables["table1"]],
        partial(plot_modes, results.model, results.modes),
    )
    jobs.append(
        partial(_write, folder, "data/fig02_mode_shapes.csv", partial(_shape_columns, results))
    )

    cfg = results.config
    for pattern, specs in results.spectra.items():
        for s in specs:
            jobs.append(partial(s.to_csv, folder / spectra_csv(pattern, s.damping_scale)))
    words = {"symmetric": "symmetric sinusoid (all wheels)", "right": "right-side sinusoid"}
    per_unit_height = "per unit road height (H = 1 m), β = 1 rad/m"
    # pattern, number of its body figure, units with a figure each, number of its power figure
    spectra_layout = (
        ("symmetric", 3, (1,), 5),
        ("right", 6, (1, 2), 9),
    )
    contact = contact_amplitudes(results)
    for pattern, first, units, powers_number in spectra_layout:
        specs = results.spectra.get(pattern, [])
        if not specs:
            continue
        data = [spectra_csv(pattern, s.damping_scale) for s in specs]
        data.append(contact_csv(pattern))
        jobs.append(
            partial(
                _write,
                folder,
                contact_csv(pattern),
                partial(_contact_columns, specs, contact[pattern]),
            )
        )
        verdict = contact_verdict(specs, contact[pattern], cfg.height)
        range_note = f"{verdict} H_max(ω) is drawn in Fig. {powers_number} d)."
        what = words[pattern]
        dropped = fig_spectra.round_off_rows(specs)
        not_drawn = "".join(
            f" The {name} {_SYMBOLS[name]} is zero to round-off under this road (max "
            f"|{_SYMBOLS[name]}| = {ratio:.1g} × max |{_SYMBOLS[other]}|) and is not drawn."
            for name, (other, ratio) in dropped.items()
        )
        figure(
            first,
            f"{pattern}_body",
            f"Fig. {first}: body heave z, roll θX, pitch θY with rates and accelerations, "
            f"{what}, {per_unit_height}.{not_drawn} {range_note}",
            data,
            partial(fig_spectra.plot_body_spectra, specs, title=f"Fig. {first}: body, {what}"),
        )
        for number, unit in enumerate(units, start=first + 1):
            figure(
                number,
                f"{pattern}_unit{unit}",
                f"Fig. {number}: unsprung mass z{unit}, body point Z{unit} above it and their "
                f"difference Z{unit} − z{unit}, {what}, {per_unit_height}. {range_note}",
                data,
                partial(
                    fig_spectra.plot_unit_spectra,
                    specs,
                    unit,
                    title=f"Fig. {number}: unit {unit}, {what}",
                ),
            )
        figure(
            powers_number,
            f"{pattern}_powers",
            f"Fig. {powers_number}: a) mean road input power (all wheels, paper split), b) mean "
            f"power collected (all units), both per H² (H = 1 m), c) collection ratio, {what}; "
            f"d) the largest road amplitude H_max(ω) for which every tire keeps contact (static "
            f"load over the dynamic tire-load amplitude per metre; dashed: the time histories' "
            f"H = {cfg.height:g} m). {verdict}",
            data,
            partial(
                fig_spectra.plot_power_spectra,
                specs,
                title=f"Fig. {powers_number}: powers, {what}",
                contact=contact[pattern],
                height=cfg.height,
            ),
        )

    sine, bump = results.sine_runs, results.bump_runs
    full_sine = results.nonlinear_sine_runs or None
    full_bump = results.nonlinear_bump_runs or None
    groups = (
        ("sine_right", sine),
        ("bump_units13", bump),
        ("nonlinear_sine_right", full_sine or ()),
        ("nonlinear_bump_units13", full_bump or ()),
    )
    data_of = {}
    for kind, group in groups:
        for run in group:
            jobs.append(partial(run.to_csv, folder / run_csv(kind, run.speed)))
        data_of[kind] = [run_csv(kind, r.speed) for r in group]
    sine_data = data_of["sine_right"] + data_of["nonlinear_sine_right"]
    bump_data = data_of["bump_units13"] + data_of["nonlinear_bump_units13"]

    def models(linear, full) -> str:
        """How a time-history figure's curves were computed, and whether they hold."""
        text = f"solid: linear model (Newmark, Δt = {cfg.dt:g} s)"
        if full is None:
            return text + "; no full-vehicle run in this job, so the linear range is unchecked."
        return f"{text}; dashed: full vehicle (CVODES). {time_verdict(linear, full)}"

    what = f"right-side sinusoid, H = {cfg.height:g} m"
    if sine:
        sine_models = models(sine, full_sine)
        figure(
            10,
            "sine_displacements",
            f"Fig. 10: body points Z1, Z2, unsprung masses z1, z2, heave z, roll θX and pitch "
            f"θY (from the static equilibrium); {what}; {sine_models}",
            sine_data,
            partial(
                fig_time.plot_displacements,
                sine,
                title=f"Fig. 10: {what}",
                units=(1, 2),
                body=True,
                full=full_sine,
            ),
        )
        figure(
            11,
            "sine_powers",
            f"Fig. 11: total road input power (linear: paper split; full vehicle: the road's "
            f"work rate on the tires) and total collected power; {what}; {sine_models}",
            sine_data,
            partial(
                fig_time.plot_total_powers, sine, title=f"Fig. 11: powers, {what}", full=full_sine
            ),
        )
    what = f"half-sine bump, H = {cfg.height:g} m, units 1, 3"
    if bump:
        bump_models = models(bump, full_bump)
        figure(
            12,
            "bump_displacements",
            f"Fig. 12: body points Z1-Z4 and unsprung masses z1-z4 (from the static "
            f"equilibrium); {what}; {bump_models}",
            bump_data,
            partial(
                fig_time.plot_displacements,
                bump,
                title=f"Fig. 12: {what}",
                zoom=True,
                full=full_bump,
            ),
        )
        figure(
            13,
            "bump_body",
            f"Fig. 13: heave z at the mass centre, roll θX, pitch θY; {what}; {bump_models}",
            bump_data,
            partial(
                fig_time.plot_body_motion,
                bump,
                title=f"Fig. 13: {what}",
                zoom=True,
                full=full_bump,
            ),
        )
        figure(
            14,
            "bump_unit_powers",
            f"Fig. 14: road input power per unit (linear: paper split; full vehicle: the road's "
            f"work rate on the tire) and collected power per unit (log scale, so that the units "
            f"the bump misses are visible); {what}; time axis up to the end of the event; "
            f"{bump_models}",
            bump_data,
            partial(
                fig_time.plot_unit_powers,
                bump,
                title=f"Fig. 14: {what}",
                zoom=True,
                log_decades=5.0,
                full=full_bump,
            ),
        )
        figure(
            15,
            "bump_total_powers",
            f"Fig. 15: total road input power and total collected power; {what}; {bump_models}",
            bump_data,
            partial(
                fig_time.plot_total_powers,
                bump,
                title=f"Fig. 15: {what}",
                zoom=True,
                full=full_bump,
            ),
        )
    figures.sort(key=lambda f: int(f.number))
    # Largest first, so that the workers finish together: the 3 x 3 spectra grids, then the
    # per-run time-history grids, then the rest; the data files last.
    drawing.sort(key=lambda job: -_DRAWING_COST[job.func.__name__])  # partials flatten
    return Artefacts(folder, figures, tables, drawing + jobs)
