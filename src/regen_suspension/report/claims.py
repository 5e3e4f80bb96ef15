"""The paper's claims, each evaluated with numbers from the reproduction: confirmed or refuted.

Every claim is a list of :class:`Check` s, each a stated criterion with the measured numbers;
a claim is "confirmed" when every check passes and "refuted" otherwise (the details say which
part failed). Criteria are fixed here in advance and read straight off the claim; nothing is
adjusted to make a verdict come out either way.

Claims 1-5 are the paper's own list (``docs/model.md``, "Claims the report checks"); 6-8 are
further statements of the paper's Sec. 4.3.2 about its time histories. Every number comes from
the job's results (:class:`~regen_suspension.report.paper.PaperResults`); nothing is
recomputed here. Unit numbers come from the results too: the units a road reaches are those
whose road height is not zero (time histories) or ``Spectra.units_hit``, and a unit's partner
on the other side is the unit at the mirrored position.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..linear.spectra import Spectra

CONFIRMED, REFUTED = "confirmed", "refuted"
# A response "vanishes" below this fraction of the largest response of the same kind.
ROUND_OFF = 1e-10
# "Close to 1" for a collection ratio: at least this.
CLOSE_TO_ONE = 0.95


@dataclass(frozen=True)
class Check:
    description: str
    passed: bool
    detail: str


@dataclass(frozen=True)
class Claim:
    key: str
    source: str
    statement: str
    checks: tuple[Check, ...]
    notes: tuple[str, ...] = ()

    @property
    def verdict(self) -> str:
        return CONFIRMED if all(c.passed for c in self.checks) else REFUTED


def _g(x: float) -> str:
    return f"{x:.3g}"


def _pct(s: Spectra) -> str:
    return f"{100 * s.damping_scale:g} %"


def _band(s: Spectra) -> str:
    return f"{_g(s.omega.min())}–{_g(s.omega.max())} rad/s"


# --- 1: symmetric road, symmetric modes only ----------------------------------------------------


def _modal_forcing_ratio(s: Spectra, shapes: np.ndarray, symmetry: Sequence[str]) -> float:
    """max |Phi_AS^T F| / max |Phi_S^T F| over the band (generalised forces of the road).

    shapes: the natural modes of the job (undamped, so the same for every damping case)."""
    m = s.model.matrices
    road = s.response.road
    force = road @ m.K_road.T + (1j * s.omega[:, None] * road) @ m.C_road.T
    generalised = np.abs(force @ shapes)
    anti = [i for i, k in enumerate(symmetry) if k == "AS"]
    sym = [i for i, k in enumerate(symmetry) if k == "S"]
    return float(generalised[:, anti].max() / generalised[:, sym].max())


def _peaks(s: Spectra, column: str) -> str:
    y = s.columns()[column]
    inner = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    return ", ".join(f"{s.omega[i]:.2f}" for i in inner) or "none"


def symmetric_modes_only(results) -> Claim:
    sym = results.spectra["symmetric"]
    ratios = [
        np.abs(s.columns()["roll_rad"]).max() / np.abs(s.columns()["pitch_rad"]).max() for s in sym
    ]
    forcing = [_modal_forcing_ratio(s, results.modes.shapes, results.modes.symmetry) for s in sym]
    lightest = min(sym, key=lambda s: s.damping_scale)
    first = lightest.units_hit[0]
    return Claim(
        "symmetric-modes-only",
        "docs/model.md (claims); paper Sec. 4.3.2, Figs. 3-5",
        "Symmetric excitation excites only the symmetric modes (θX ≈ 0).",
        (
            Check(
                f"max |θX| / max |θY| over the band below {ROUND_OFF:g} for every damping case",
                max(ratios) < ROUND_OFF,
                "max|θX|/max|θY| = "
                + ", ".join(f"{_g(r)} ({_pct(s)})" for r, s in zip(ratios, sym, strict=True))
                + f" over {_band(sym[0])}",
            ),
            Check(
                f"road's generalised force on the AS modes below {ROUND_OFF:g} of that on the "
                "S modes",
                max(forcing) < ROUND_OFF,
                f"max|Φ_ASᵀF| / max|Φ_SᵀF| = {_g(max(forcing))}",
            ),
        ),
        (
            f"Peaks ({_pct(lightest)} C, rad/s): unsprung z{first} at "
            f"{_peaks(lightest, f'unsprung_{first}_m')}; deflection Z{first} − z{first} at "
            f"{_peaks(lightest, f'deflection_{first}_m')}; the paper says 8–9 and 53–54 rad/s.",
        ),
    )


# --- units a road reaches, and their partners -------------------------------------------------


def _units_reached(run) -> tuple[int, ...]:
    """1-based units whose road height is not zero somewhere in a time-domain run."""
    return tuple(int(i) + 1 for i in np.flatnonzero(np.abs(run.response.h).max(axis=0) > 0.0))


def _others(results, units: Sequence[int]) -> tuple[int, ...]:
    return tuple(i for i in range(1, results.vehicle.n_units + 1) if i not in units)


def _partner(results, unit: int) -> int:
    """The unit nearest to the mirror image (x, -y) of ``unit`` (1-based)."""
    xy = np.array([(u.x, u.y) for u in results.vehicle.units])
    mirror = xy[unit - 1] * (1.0, -1.0)
    return int(np.argmin(np.hypot(*(xy - mirror).T))) + 1


def _names(units: Sequence[int]) -> str:
    return " and ".join(str(i) for i in units) if len(units) < 3 else ", ".join(map(str, units))


def _sum(units: Sequence[int]) -> str:
    return "+".join(str(i) for i in units)


# --- 2: right-side road moves the right side more ----------------------------------------------


def right_more_than_left(results) -> Claim:
    right = results.spectra["right"]
    # The front-most right unit against its partner on the left (units 1 and 2 of the sedan).
    x = [results.vehicle.units[i - 1].x for i in right[0].units_hit]
    one_unit = right[0].units_hit[int(np.argmax(x))]
    two_unit = _partner(results, one_unit)
    checks = []
    for name, symbol in (("unsprung", "z"), ("body_point", "Z"), ("deflection", "Z − z")):
        peaks, shares = [], []
        for s in right:
            c = s.columns()
            one, two = c[f"{name}_{one_unit}_m"], c[f"{name}_{two_unit}_m"]
            peaks.append(one.max() / two.max())
            shares.append(np.mean(one > two))
        checks.append(
            Check(
                f"peak |{symbol}| at unit {one_unit} (right) above unit {two_unit} (left), every "
                "damping case",
                min(peaks) > 1.0,
                f"peak ratio unit {one_unit} / unit {two_unit} = {_g(min(peaks))}–"
                f"{_g(max(peaks))}; unit {one_unit} larger on {100 * min(shares):.1f}–"
                f"{100 * max(shares):.1f} % of the frequencies",
            )
        )
    runs = results.sine_runs
    if runs:
        ratios = []
        dofs = results.model.dofs
        a, b = one_unit, two_unit
        for run in runs:
            q, zp = np.abs(run.response.q), np.abs(run.body_points)
            ratios.append(
                (
                    zp[:, a - 1].max() / zp[:, b - 1].max(),
                    q[:, dofs.index(f"unsprung_{a}")].max()
                    / q[:, dofs.index(f"unsprung_{b}")].max(),
                )
            )
        checks.append(
            Check(
                f"time histories (right-side sinusoid): max |Z{a}| > max |Z{b}| and max |z{a}| "
                f"> max |z{b}| at every speed",
                all(za > 1 and zu > 1 for za, zu in ratios),
                "; ".join(
                    f"V = {r.speed:g} m/s: Z{a}/Z{b} = {_g(za)}, z{a}/z{b} = {_g(zu)}"
                    for r, (za, zu) in zip(runs, ratios, strict=True)
                ),
            )
        )
    return Claim(
        "right-side-moves-right-more",
        "docs/model.md (claims); paper Sec. 4.3.2, Figs. 7, 8, 10",
        "The right-side excitation moves the right side more than the left.",
        tuple(checks),
        (
            "The paper calls the left-side response 'much smaller'; that holds for the unsprung "
            "masses but the body points differ far less (see the ratios).",
        ),
    )


# --- 3: collection ratio close to 1 ------------------------------------------------------------


def collection_ratio_near_one(results) -> Claim:
    checks, notes = [], []
    for pattern, specs in results.spectra.items():
        lows, highs, fails = [], [], []
        for s in specs:
            ratio = s.powers.collection_ratio
            lows.append(np.nanmin(ratio))
            highs.append(np.nanmax(ratio))
            below = s.omega[ratio < CLOSE_TO_ONE]
            if below.size:
                fails.append(f"{_pct(s)}: below {CLOSE_TO_ONE} for ω ≤ {_g(below.max())} rad/s")
        checks.append(
            Check(
                f"{pattern} sinusoid: collection ratio ⟨P̂⟩/⟨P⟩ ≥ {CLOSE_TO_ONE} over the band "
                "for every damping case",
                not fails,
                f"range {_g(min(lows))}–{_g(max(highs))} over {_band(specs[0])}"
                + (f" ({'; '.join(fails)})" if fails else ""),
            )
        )
        physical = [
            np.nanmin(s.harvested_power_total / s.powers.road_power_w.sum(axis=1)) for s in specs
        ]
        notes.append(
            f"{pattern} sinusoid, harvested power over the power the road delivers through the "
            f"tire (physical split): minimum {_g(min(physical))} over the band (at the high "
            "end, where the tire damper's loss c (ż − ḣ)² grows with ω²)."
        )
    # "because tire damping is small": without it the harvesters are the only sink.
    pattern, specs = next(iter(results.spectra.items()))
    p = results.lossless_spectra.powers
    gap = float(np.max(np.abs(p.total_input_w - p.total_harvested_w)) / np.max(p.total_input_w))
    resolved = p.total_input_w > 1e-6 * np.max(p.total_input_w)
    deviation = float(np.max(np.abs(p.collection_ratio[resolved] - 1.0)))
    checks.append(
        Check(
            "with the tire damping c_l set to 0, ⟨P⟩ = ⟨P̂⟩ (the tire damper is the only other "
            f"sink): |⟨P⟩ − ⟨P̂⟩| below {ROUND_OFF:g} of the largest ⟨P⟩",
            gap < ROUND_OFF,
            f"max |⟨P⟩ − ⟨P̂⟩| / max ⟨P⟩ = {_g(gap)} with c_l = 0 ({pattern}, {_pct(specs[0])} "
            f"C); |ratio − 1| ≤ {_g(deviation)} wherever ⟨P⟩ exceeds 1e-6 of its maximum",
        )
    )
    notes.append(
        "In the paper's split the tire damper dissipates c ż_l² (absolute wheel velocity), so at "
        "low frequency, where the wheels follow the road and the suspension hardly deflects, the "
        "symmetric road's ratio falls towards 0."
    )
    return Claim(
        "collection-ratio-near-one",
        "docs/model.md (claims); paper Sec. 4.3.2, Figs. 5, 9",
        "The collection ratio is close to 1 because tire damping is small.",
        tuple(checks),
        tuple(notes),
    )


# --- 4, 5, 6, 7, 8: the time histories ---------------------------------------------------------


def _shares(run) -> tuple[float, float]:
    """Shares of the harvested energy of the units the bump reaches and of the others."""
    e = run.ledger.harvested_energy_j
    hit = np.array(_units_reached(run)) - 1
    return float(e[hit].sum() / e.sum()), float(1.0 - e[hit].sum() / e.sum())


def bump_shares(results) -> Claim:
    runs = sorted(results.bump_runs, key=lambda r: r.speed)
    slow, fast = runs[0], runs[-1]
    hit = _units_reached(slow)
    rest = _others(results, hit)
    table = "; ".join(
        f"V = {r.speed:g} m/s: units {_sum(hit)} {100 * _shares(r)[0]:.2f} %, units {_sum(rest)} "
        f"{100 * _shares(r)[1]:.2f} %"
        for r in runs
    )
    return Claim(
        "bump-share-by-speed",
        "docs/model.md (claims); paper Sec. 4.3.2, Fig. 14",
        f"For the bump on units {_names(hit)}, at V = {slow.speed:g} m/s units {_names(rest)} "
        f"(not hit) collect a large share, while at {fast.speed:g} m/s units {_names(hit)} "
        "dominate.",
        (
            Check(
                f"at V = {slow.speed:g} m/s units {_sum(rest)} collect more energy than units "
                f"{_sum(hit)}",
                _shares(slow)[1] > _shares(slow)[0],
                table,
            ),
            Check(
                f"at V = {fast.speed:g} m/s units {_sum(hit)} collect more energy than units "
                f"{_sum(rest)}",
                _shares(fast)[0] > _shares(fast)[1],
                f"units {_sum(hit)} collect {100 * _shares(fast)[0]:.2f} %",
            ),
        ),
        (f"Energies collected over {results.config.duration:g} s (harvested, in the loads).",),
    )


def bump_energy_grows_with_speed(results) -> Claim:
    runs = sorted(results.bump_runs, key=lambda r: r.speed)
    energy = [r.ledger.total_harvested_j for r in runs]
    hit = _names(_units_reached(runs[0]))
    peak = [float(r.harvested_power_w.sum(axis=1).max()) for r in runs]
    return Claim(
        "bump-energy-grows-with-speed",
        "docs/model.md (claims); paper Sec. 4.3.2, Fig. 15",
        f"Total collected energy grows with speed (bump on units {hit}).",
        (
            Check(
                "total harvested energy strictly increasing with speed",
                bool(np.all(np.diff(energy) > 0)),
                "; ".join(
                    f"V = {r.speed:g} m/s: {_g(e)} J" for r, e in zip(runs, energy, strict=True)
                ),
            ),
        ),
        (
            "Peak total collected power: "
            + "; ".join(f"V = {r.speed:g} m/s: {_g(p)} W" for r, p in zip(runs, peak, strict=True))
            + ".",
        ),
    )


def sine_power_peaks_at_50(results) -> Claim:
    steady = results.sine_steady  # at the sorted speeds of the time histories
    speeds = np.array(sorted(results.config.sine_speeds))
    harvested = steady.harvested_power_total
    best = float(speeds[int(np.argmax(harvested))])
    runs = sorted(results.sine_runs, key=lambda r: r.speed)
    late = [float(r.harvested_power_w.sum(axis=1)[r.t >= r.t[-1] - 0.5].mean()) for r in runs]
    return Claim(
        "sine-power-peaks-at-50",
        "paper Sec. 4.3.2, Fig. 11",
        "Right-side sinusoid of 0.2 m: the input and collected powers are largest at V = 50 m/s "
        "(near the wheel-hop resonance).",
        (
            Check(
                "steady-state mean collected power largest at V = 50 m/s among the speeds run",
                best == 50.0,
                "; ".join(
                    f"V = {v:g} m/s: {_g(p)} W" for v, p in zip(speeds, harvested, strict=True)
                ),
            ),
            Check(
                "steady-state mean input power largest at V = 50 m/s",
                float(speeds[int(np.argmax(steady.input_power_total))]) == 50.0,
                "; ".join(
                    f"V = {v:g} m/s: {_g(p)} W"
                    for v, p in zip(speeds, steady.input_power_total, strict=True)
                ),
            ),
        ),
        (
            "Mean collected power over the last 0.5 s of the Newmark runs: "
            + "; ".join(f"V = {r.speed:g} m/s: {_g(p)} W" for r, p in zip(runs, late, strict=True))
            + ".",
        ),
    )


def _rear_wheel(results, run) -> tuple[int, float]:
    """The rear-most unit the bump reaches (1-based) and its delay (x_front - x_l) / V [s]."""
    x = np.array([u.x for u in results.vehicle.units])
    hit = _units_reached(run)
    rear = hit[int(np.argmin(x[np.array(hit) - 1]))]
    return rear, float((x.max() - x[rear - 1]) / run.speed)


def rear_wheel_delay(results) -> Claim:
    """Runs that last beyond the rear wheel's delay only (``evaluate_claims`` checks)."""
    details, passed = [], True
    for run in results.bump_runs:
        rear, tau = _rear_wheel(results, run)
        if not 0.0 < tau < run.t[-1]:  # the run ends before a rear wheel meets the bump
            continue
        before = run.t < tau - 1e-12
        p = run.input_power_w[:, rear - 1]
        quiet = float(np.abs(p[before]).max())
        active = float(np.abs(p[~before]).max())
        passed &= quiet == 0.0 and active > 0.0
        details.append(
            f"V = {run.speed:g} m/s: (a + b)/V = {tau:.4f} s, max |P{rear}| before {_g(quiet)} "
            f"W, after {_g(active)} W"
        )
    return Claim(
        "rear-wheel-delay",
        "paper Sec. 4.3.2, Fig. 14",
        f"Until (a + b)/V the rear wheel {rear} gets no input power (the bump reaches it later).",
        (
            Check(
                f"P{rear} = 0 before (a + b)/V and non-zero after, every speed",
                passed,
                "; ".join(details),
            ),
        ),
    )


def hit_units_dominate(results) -> Claim:
    runs = sorted(results.bump_runs, key=lambda r: r.speed)
    hit = _units_reached(runs[0])
    rest = _others(results, hit)
    cols = np.array(rest) - 1
    zero_input = all(float(np.abs(r.input_power_w[:, cols]).max()) == 0.0 for r in runs)
    powers = ", ".join(f"|P{i}|" for i in rest)
    return Claim(
        "bump-hit-units-dominate",
        "paper Sec. 4.3.2, Figs. 12, 14",
        f"For the bump, responses and collected power at the hit units {_names(hit)} are much "
        f"larger than at units {_names(rest)}, whose input power is zero.",
        (
            Check(
                f"units {_sum(hit)} collect more energy than units {_sum(rest)} at every speed",
                all(_shares(r)[0] > _shares(r)[1] for r in runs),
                "; ".join(f"V = {r.speed:g} m/s: {100 * _shares(r)[0]:.2f} %" for r in runs),
            ),
            Check(
                f"input power at wheels {_names(rest)} is exactly zero",
                zero_input,
                f"max {powers} = 0 W" if zero_input else f"non-zero input at wheel {_names(rest)}",
            ),
        ),
        (
            f"The paper's own claim that units {_names(rest)} collect a large share at the "
            "lowest speed (bump-share-by-speed) sits uneasily with this statement.",
        ),
    )


def evaluate_claims(results) -> list[Claim]:
    """All claims whose inputs ``results`` holds, in report order."""
    claims = []
    if "symmetric" in results.spectra:
        claims.append(symmetric_modes_only(results))
    if "right" in results.spectra:
        claims.append(right_more_than_left(results))
    if results.spectra and results.lossless_spectra is not None:
        claims.append(collection_ratio_near_one(results))
    if len(results.bump_runs) >= 2:
        claims += [bump_shares(results), bump_energy_grows_with_speed(results)]
    if results.sine_steady is not None and 50.0 in results.config.sine_speeds:
        if len(results.config.sine_speeds) >= 2:
            claims.append(sine_power_peaks_at_50(results))
    if any(0.0 < _rear_wheel(results, r)[1] < r.t[-1] for r in results.bump_runs):
        claims.append(rear_wheel_delay(results))
    if results.bump_runs:
        claims.append(hit_units_dominate(results))
    return claims
