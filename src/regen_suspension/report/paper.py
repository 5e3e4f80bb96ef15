"""The reproduction job: every result of the paper on the built-in vehicle, in one folder.

``run_paper(out)`` computes Table 1 and Fig. 2 (natural modes), the frequency spectra of
Figs. 3-5 (symmetric sinusoid) and 6-9 (right-side sinusoid) for the harvester damping cases
25/50/75/100 % (beta = 1 rad/m, so omega = V), the Newmark time histories of Figs. 10-11
(right-side sinusoid of 0.2 m) and 12-15 (0.2 m half-sine bump on units 1 and 3), evaluates
the paper's claims (:mod:`.claims`) and writes::

    out/report.md, out/report.html     the report (HTML self-contained, figures embedded)
    out/figures/figNN_*.png            one PNG per paper figure
    out/data/*.csv                     the data behind every figure and table
    out/manifest.json                  the files written (SHA-256), so a re-run removes
                                       stale ones and never touches others (.output_folder)

Time-history speeds: the paper names V = 30, 50, 70 m/s for the bump and says the sinusoid's
powers peak at V = 50 m/s, so both use 30, 50 and 70 m/s. Both roads start at the front
wheels at t = 0 (even road before, rear wheels reached (a + b)/V later) and the vehicle starts
at rest; 1.5 s at dt = 0.0005 s.

Figures and CSV files are written by up to ``workers`` forked processes (matplotlib drawing
dominates the run time).
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .. import errors
from ..errors import InputError
from ..linear.modes import Modes, natural_modes
from ..linear.simulation import PAPER_DT
from ..linear.spectra import Spectra, compute_spectra, frequency_grid
from ..model import VehicleModel
from ..time_domain.runs import PAPER_DURATION, NonlinearRun, TimeRun, build_road, run_road
from ..vehicle import Vehicle, paper_vehicle
from .output_folder import OutputFolder

DEFAULT_OUT = Path("paper-results")

DAMPING_SCALES = (0.25, 0.5, 0.75, 1.0)
SPEEDS = (30.0, 50.0, 70.0)  # m/s
ROAD_HEIGHT = 0.2  # m, time-domain runs
WAVENUMBER = 1.0  # rad/m
BUMP_UNITS = (1, 3)
# Road patterns of the spectra: name -> roads.hit_units selector.
PATTERNS = {"symmetric": "all", "right": "right"}


@dataclass(frozen=True)
class PaperConfig:
    """What the job computes. omega None: ``spectra.frequency_grid`` (0.1-100 rad/s, dense
    near the resonances). Speeds [m/s], duration and dt [s], height [m], wavenumber [rad/m]."""

    omega: tuple[float, ...] | None = None
    damping_scales: tuple[float, ...] = DAMPING_SCALES
    sine_speeds: tuple[float, ...] = SPEEDS
    bump_speeds: tuple[float, ...] = SPEEDS
    duration: float = PAPER_DURATION
    dt: float = PAPER_DT
    height: float = ROAD_HEIGHT
    wavenumber: float = WAVENUMBER

    def __post_init__(self):
        for name in ("damping_scales", "sine_speeds", "bump_speeds"):
            if not getattr(self, name):
                raise InputError(f"{name} must not be empty")
        for v in self.sine_speeds + self.bump_speeds:
            errors.speed("speed", v)


@dataclass
class PaperResults:
    """Everything the report is made of (filled by :func:`compute`)."""

    config: PaperConfig
    vehicle: Vehicle
    model: VehicleModel
    modes: Modes | None = None
    omega: np.ndarray | None = None
    spectra: dict[str, list[Spectra]] = field(default_factory=dict)
    # Largest mode-summation vs direct-solve difference over all spectra (kinetic-energy norm,
    # relative, per frequency).
    modal_direct_error: float = 0.0
    sine_runs: list[TimeRun] = field(default_factory=list)
    bump_runs: list[TimeRun] = field(default_factory=list)
    # The same cases on the full vehicle (weight, tire lift-off): "Where the linear model holds".
    nonlinear_sine_runs: list[NonlinearRun] = field(default_factory=list)
    nonlinear_bump_runs: list[NonlinearRun] = field(default_factory=list)
    # For the claims: the first spectrum's case with every tire damping c_l = 0, and the
    # right-side sinusoid's steady state at the time-history speeds.
    lossless_spectra: Spectra | None = None
    sine_steady: Spectra | None = None


def _modal_direct_error(s: Spectra) -> float:
    from ..linear.harmonic import direct

    ref = direct(s.model, s.omega, s.response.road).q
    w = np.sqrt(np.diag(s.model.matrices.M))
    num = np.linalg.norm((s.response.q - ref) * w, axis=1)
    return float(np.max(num / np.linalg.norm(ref * w, axis=1)))


def compute_steps(results: PaperResults) -> list[tuple[str, Callable[[], None]]]:
    """The job's computing cases as (label, action) pairs, run in order."""
    cfg, vehicle, model = results.config, results.vehicle, results.model
    shape = {"height": cfg.height, "wavenumber": cfg.wavenumber}
    steps: list[tuple[str, Callable[[], None]]] = []

    def modes_step():
        results.modes = natural_modes(model)
        results.omega = (
            frequency_grid(model) if cfg.omega is None else np.asarray(cfg.omega, dtype=float)
        )

    steps.append(("natural modes (Table 1, Fig. 2)", modes_step))
    for pattern, which in PATTERNS.items():
        for scale in cfg.damping_scales:

            def spectra_step(pattern=pattern, which=which, scale=scale):
                s = compute_spectra(
                    vehicle, results.omega, which, damping_scale=scale, wavenumber=cfg.wavenumber
                )
                results.spectra.setdefault(pattern, []).append(s)
                results.modal_direct_error = max(results.modal_direct_error, _modal_direct_error(s))

            steps.append((f"spectra, {pattern} sinusoid, {100 * scale:g} % C", spectra_step))

    def lossless_step():
        first = next(iter(results.spectra.values()))[0]
        results.lossless_spectra = compute_spectra(
            without_tire_damping(vehicle),
            first.omega,
            first.units_hit,
            damping_scale=first.damping_scale,
            wavenumber=first.wavenumber,
        )

    def sine_steady_step():
        speeds = np.array(sorted(cfg.sine_speeds))
        results.sine_steady = compute_spectra(
            vehicle, speeds * cfg.wavenumber, "right", height=cfg.height, wavenumber=cfg.wavenumber
        )

    steps.append(("spectra without tire damping (claim 3)", lossless_step))
    steps.append(("steady state at the sinusoid's speeds", sine_steady_step))
    for speed in cfg.sine_speeds:

        def sine_step(speed=speed):
            road = build_road(vehicle, "sine", speed, cfg.duration, units="right", **shape)
            results.sine_runs.append(run_road(model, road, cfg.duration, dt=cfg.dt))
            full = run_road(model, road, cfg.duration, dt=cfg.dt, kind="nonlinear")
            results.nonlinear_sine_runs.append(full)

        steps.append((f"Newmark and nonlinear, right-side sinusoid, V = {speed:g} m/s", sine_step))
    for speed in cfg.bump_speeds:

        def bump_step(speed=speed):
            road = build_road(vehicle, "ramp", speed, cfg.duration, units=BUMP_UNITS, **shape)
            results.bump_runs.append(run_road(model, road, cfg.duration, dt=cfg.dt))
            full = run_road(model, road, cfg.duration, dt=cfg.dt, kind="nonlinear")
            results.nonlinear_bump_runs.append(full)

        steps.append((f"Newmark and nonlinear, bump on units 1, 3, V = {speed:g} m/s", bump_step))
    return steps


def without_tire_damping(vehicle: Vehicle) -> Vehicle:
    """The vehicle with every tire damping c_l = 0 (the harvesters the only other sink)."""
    return replace(vehicle, units=tuple(replace(u, tire_damping=0.0) for u in vehicle.units))


def new_results(config: PaperConfig) -> PaperResults:
    vehicle = paper_vehicle()
    return PaperResults(config, vehicle, VehicleModel(vehicle))


# --- parallel writing --------------------------------------------------------------------------

# Jobs of the current run; forked workers inherit the list and run entries by index (the jobs
# close over models holding CasADi functions, which do not pickle).
_JOBS: list[Callable[[], Path]] = []


def _run_job(index: int) -> str:
    return str(_JOBS[index]())


def _execute(jobs: list[Callable[[], Path]], workers: int, bar: tqdm) -> None:
    global _JOBS
    forkable = "fork" in multiprocessing.get_all_start_methods()
    if workers <= 1 or not forkable or len(jobs) < 2:
        for job in jobs:
            job()
            bar.update()
        return
    _JOBS = jobs
    try:
        context = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(workers, mp_context=context) as pool:
            for future in as_completed([pool.submit(_run_job, i) for i in range(len(jobs))]):
                future.result()
                bar.update()
    finally:
        _JOBS = []


# --- the job -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class PaperRun:
    """What :func:`run_paper` produced: results, claims (linear model) and full_claims (the
    time-domain claims on the full vehicle), files written and wall time [s]."""

    results: PaperResults
    claims: list
    full_claims: list
    folder: Path
    files: tuple[Path, ...]
    report_md: Path
    report_html: Path
    elapsed_s: float


def default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def run_paper(
    out: str | Path = DEFAULT_OUT,
    config: PaperConfig = PaperConfig(),
    *,
    progress: bool = True,
    workers: int | None = None,
    force: bool = False,
) -> PaperRun:
    """Run the whole job into folder ``out`` (created; files of a previous run replaced).

    A non-empty ``out`` without a manifest of this job needs ``force``; no file the job did
    not write is ever overwritten or deleted (:class:`.output_folder.OutputFolder`)."""
    from .artefacts import artefact_jobs
    from .claims import evaluate_claims
    from .render import report_paths, write_report
    from .sections import build_document
    from .validity import nonlinear_claims

    start = time.perf_counter()
    folder = Path(out)
    output = OutputFolder(folder, force=force).open()

    results = new_results(config)
    steps = compute_steps(results)
    # Two bars, each with its total known when it starts, so progress never runs backwards:
    # the files to write are planned only once the results (and claims) exist.
    bar = tqdm(total=len(steps) + 1, desc="paper: computing", unit="case", disable=not progress)
    with bar:
        for label, action in steps:
            bar.set_postfix_str(label, refresh=False)
            action()
            bar.update()
        bar.set_postfix_str("claims", refresh=False)
        claims = evaluate_claims(results)
        full_claims = nonlinear_claims(results, evaluate_claims)
        bar.update()
    artefacts = artefact_jobs(results, claims, folder, full_claims)
    md, page = report_paths(folder)
    output.prepare([*artefacts.files, md, page])
    bar = tqdm(
        total=len(artefacts.jobs) + 1, desc="paper: writing", unit="file", disable=not progress
    )
    with bar:
        bar.set_postfix_str("figures and data", refresh=False)
        _execute(artefacts.jobs, default_workers() if workers is None else workers, bar)
        bar.set_postfix_str("report", refresh=False)
        elapsed = time.perf_counter() - start
        blocks = build_document(results, claims, full_claims, artefacts, elapsed)
        write_report(blocks, folder, "Reproduction of the paper")
        bar.update()
    files = (*artefacts.files, md, page)
    output.finish(files)
    elapsed = time.perf_counter() - start
    return PaperRun(results, claims, full_claims, folder, files, md, page, elapsed)
