"""Energy ledgers: where the road's energy goes, per unit and per mechanism.

Two books are kept side by side (docs/model.md and the seed paper's Eq. 10):

- paper split (Eq. 10): input P_l = z_l' (k_l h_l + c_l h_l'), store T + Pi with
  Pi = q^T K q / 2, tire dissipation c_l z_l'^2;
- physical split: road power h_l' (k_l (h_l - z_l) + c_l (h_l' - z_l')), store T + Pi_phys with
  the tire potential k_l (z_l - h_l)^2 / 2, tire loss c_l (z_l' - h_l')^2.

Both share the harvester dissipation C_l (Z_l' - z_l')^2, of which R/(R + r) is collected in
the load and r/(R + r) lost in the coil. With the RL-circuit model (every unit has an
inductance) the harvester terms come from the coil currents instead: load R I^2, coil r I^2,
and the magnetic energy L I^2 / 2 joins the store.

Every term is evaluated by the generated CasADi ``energy`` / ``circuit_energy`` functions, so a
ledger that balances is also a numerical check of the generated code (the symbolic proof of the
same identity is :mod:`regen_suspension.derivation.energy_flow`).

Self-check: a ledger whose balance residual exceeds ``TIME_LEDGER_RTOL`` (time histories) or
``HARMONIC_LEDGER_RTOL`` (mean powers) of its energy flows raises
:class:`~regen_suspension.errors.IllConditionedError` instead of being returned.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import IllConditionedError, InputError
from ..model import VehicleModel

if TYPE_CHECKING:
    from .harmonic import HarmonicResponse
    from .simulation import TimeResponse

# Mean of a quadratic form of sinusoids of one frequency: constant + a 2 w harmonic. Averaging
# over K equally spaced phases cancels the 2 w harmonic exactly for any K >= 3.
HARMONIC_PHASES = 4

TIME_LEDGER_RTOL = 1e-2
"""Largest accepted |E_in - dT - dPi - D| / (|E_in| + sum |D|) of a time history's
midpoint-rule ledger in the paper split (the rule under which Newmark balances it exactly).
Accurate runs stay below 1e-3 (Newmark ~1e-15 on any road; the exact method 5e-6 on a rough
ISO 8608 road, 3e-4 on a bump or a 48 Hz sinusoid at the paper's step). Its energies err by
up to about 3 times the residual (a coil of L = 1e-16 H: 5e-3, harvested energy 1.6 % high),
so this refuses gross failures (L = 1e-20 H: 0.65; the exact method on a bump met by two
samples: 0.1), not percent-level errors."""
STORED_ROUND_OFF = 1e-12
"""A residual within this fraction of the largest stored energy is round-off, whatever the
flows (they may be far smaller than the energy stored at rest on an uneven start)."""
HARMONIC_LEDGER_RTOL = 1e-8
"""Largest accepted |mean input - mean dissipation| / (the sum of their magnitudes) of a
harmonic steady state, per frequency, in both splits (exact up to rounding)."""


def energy_terms(
    model: VehicleModel,
    x: np.ndarray,
    h: np.ndarray,
    h_dot: np.ndarray,
    current: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Instantaneous energy terms at nt samples.

    x (nt, 2 (3+N)) = [q; q'] [m, rad, m/s, rad/s]; h, h_dot (nt, N) [m, m/s]; ``current``
    (nt, N) coil currents [A] for the RL-circuit model, None for the damper model.
    Returns (nt,) energies [J] ``kinetic``, ``potential_paper``, ``potential_physical``,
    ``magnetic`` and (nt, N) powers [W] ``input_power_paper``, ``tire_dissipation_paper``,
    ``road_power_physical``, ``tire_loss_physical``, ``harvester_dissipation``,
    ``harvested_power``, ``coil_loss``.
    """
    x, h, h_dot = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, h, h_dot))
    if current is None:
        terms = model.energy(x, h, h_dot)
        terms["magnetic"] = np.zeros(x.shape[0])
        return terms
    current = np.atleast_2d(np.asarray(current, dtype=float))
    p, e = model.circuit_parameters
    # Mechanical terms with C_l = 0 (the coil is the harvester); load_share is then irrelevant.
    terms = model.evaluate("energy", x=x, h=h, h_dot=h_dot, p=p, load_share=np.ones(model.n_units))
    coil = model.evaluate("circuit_energy", x_e=np.hstack([x, current]), p=p, e=e)
    terms["harvested_power"] = coil["harvested_power"]
    terms["coil_loss"] = coil["coil_loss"]
    terms["harvester_dissipation"] = coil["harvested_power"] + coil["coil_loss"]
    terms["magnetic"] = coil["magnetic"].sum(axis=1)
    return terms


# --- time domain -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Ledger:
    """Energy balance of a time history from its first to its last sample [J].

    Attributes
    ----------
    input_energy_j : numpy.ndarray, shape (N,)
        int z_l' (k_l h_l + c_l h_l') dt (paper split).
    road_energy_j : numpy.ndarray, shape (N,)
        int h_l' (k_l (h_l - z_l) + c_l (h_l' - z_l')) dt (physical split).
    harvester_dissipation_j : numpy.ndarray, shape (N,)
        ``harvested_energy_j`` + ``coil_loss_j``.
    harvested_energy_j : numpy.ndarray, shape (N,)
        Energy collected in the loads.
    coil_loss_j : numpy.ndarray, shape (N,)
        Energy lost in the coil resistances.
    tire_dissipation_j : numpy.ndarray, shape (N,)
        int c_l z_l'^2 dt (paper split).
    tire_loss_j : numpy.ndarray, shape (N,)
        int c_l (z_l' - h_l')^2 dt (physical split).
    kinetic_change_j : float
        Change of kinetic energy.
    potential_change_j : float
        Change of q^T K q / 2.
    potential_change_physical_j : float
        Change of the physical potential energy.
    residual_j : float
        E_in - (dT + dPi + dW_mag + D) in the paper split.
    residual_physical_j : float
        The same in the physical split.
    magnetic_change_j : float
        Change of L I^2 / 2 (RL-circuit model only).
    duration_s : float
        Duration of the history [s].
    quadrature : str
        The rule the powers were integrated with (see :func:`time_ledger`).
    stored_scale_j : float
        Largest stored energy of the run; its round-off bounds the residual of a run whose
        energy flows are tiny beside it.
    """

    input_energy_j: np.ndarray
    road_energy_j: np.ndarray
    harvester_dissipation_j: np.ndarray
    harvested_energy_j: np.ndarray
    coil_loss_j: np.ndarray
    tire_dissipation_j: np.ndarray
    tire_loss_j: np.ndarray
    kinetic_change_j: float
    potential_change_j: float
    potential_change_physical_j: float
    residual_j: float
    residual_physical_j: float
    magnetic_change_j: float = 0.0
    duration_s: float = 0.0
    quadrature: str = "trapezoid"
    # Largest stored energy of the run [J]: its round-off bounds the residual of a run whose
    # energy flows are tiny beside it (a vehicle settled on an uneven start, barely moving).
    stored_scale_j: float = 0.0

    @property
    def total_input_j(self) -> float:
        return float(self.input_energy_j.sum())

    @property
    def total_harvested_j(self) -> float:
        return float(self.harvested_energy_j.sum())

    @property
    def collection_ratio(self) -> float:
        """Total harvested / total input energy (paper split; NaN if no input)."""
        total = self.total_input_j
        return self.total_harvested_j / total if total != 0.0 else float("nan")

    @property
    def relative_residual(self) -> float:
        """|residual| / (|E_in| + sum |D|): the paper-split balance error as a fraction."""
        return abs(self.residual_j) / self._scale(self.input_energy_j, self.tire_dissipation_j)

    @property
    def relative_residual_physical(self) -> float:
        return abs(self.residual_physical_j) / self._scale(self.road_energy_j, self.tire_loss_j)

    def _scale(self, inflow: np.ndarray, tire: np.ndarray) -> float:
        scale = np.abs(inflow).sum() + np.abs(tire).sum() + np.abs(self.harvester_dissipation_j)
        return float(np.sum(scale)) or 1.0

    def check(self, what: str = "time history") -> None:
        """Raise IllConditionedError unless the paper split balances to ``TIME_LEDGER_RTOL``.

        (The physical split differs from it by terms of the road alone, h' k (h - z) and the
        tire potential, so its extra residual is the quadrature of the sampled road, not an
        error of the time history.)"""
        worst = self.relative_residual
        round_off = STORED_ROUND_OFF * self.stored_scale_j
        if not (worst <= TIME_LEDGER_RTOL or abs(self.residual_j) <= round_off):  # also NaN
            raise IllConditionedError(
                f"the energy ledger of the {what} does not balance: E_in - dT - dPi - D = "
                f"{self.residual_j:.4g} J, {worst:.2g} of the energy flows (tolerance "
                f"{TIME_LEDGER_RTOL:g}); the time history is not accurate: use a smaller time "
                "step (--dt) that resolves the road and the fastest dynamics (e.g. a coil time "
                "constant L/(R + r)), or the vehicle's parameters differ too much in scale"
            )


QUADRATURES = ("trapezoid", "midpoint")


def time_ledger(
    model: VehicleModel,
    response: TimeResponse,
    quadrature: str = "trapezoid",
    *,
    check: bool = True,
) -> Ledger:
    """Energy ledger of a linear time response (damper or RL-circuit model).

    ``quadrature="trapezoid"`` integrates each power over its samples: the residual is then the
    O(dt^2) quadrature error plus the integrator's own error. ``"midpoint"`` evaluates the powers
    at the mean of consecutive samples, the rule under which average-acceleration Newmark
    balances the paper split exactly, so its residual isolates algorithmic drift.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    response : TimeResponse
        A response of :func:`~regen_suspension.linear.simulation.simulate`.
    quadrature : str
        "trapezoid" or "midpoint".
    check : bool
        Raise when the midpoint-rule ledger of the same samples does not balance; False returns
        the ledger anyway (for studying the residual itself).

    Returns
    -------
    Ledger
        Energies [J] in, stored and dissipated per unit and mechanism, and the residual.

    Raises
    ------
    IllConditionedError
        With ``check``, the ledger does not balance within its tolerance.
    """
    if quadrature not in QUADRATURES:
        raise InputError(f"quadrature must be one of {QUADRATURES}, got {quadrature!r}")
    t = np.asarray(response.t, dtype=float)
    if t.size < 2:
        raise InputError("a ledger needs at least two time samples")
    samples = [response.state, response.h, response.h_dot, response.current]
    terms = energy_terms(model, *samples)
    if quadrature == "midpoint":
        means = [None if a is None else (a[1:] + a[:-1]) / 2 for a in samples]
        powers = energy_terms(model, *means)

        def integral(name: str) -> np.ndarray:
            return np.diff(t) @ powers[name]

    else:

        def integral(name: str) -> np.ndarray:
            return np.trapezoid(terms[name], t, axis=0)

    def change(name: str) -> float:
        return float(terms[name][-1] - terms[name][0])

    harvester = integral("harvester_dissipation")
    stored = change("kinetic") + change("magnetic")
    e_in, e_road = integral("input_power_paper"), integral("road_power_physical")
    tire, tire_loss = integral("tire_dissipation_paper"), integral("tire_loss_physical")
    ledger = Ledger(
        input_energy_j=e_in,
        road_energy_j=e_road,
        harvester_dissipation_j=harvester,
        harvested_energy_j=integral("harvested_power"),
        coil_loss_j=integral("coil_loss"),
        tire_dissipation_j=tire,
        tire_loss_j=tire_loss,
        kinetic_change_j=change("kinetic"),
        potential_change_j=change("potential_paper"),
        potential_change_physical_j=change("potential_physical"),
        residual_j=float(
            e_in.sum() - stored - change("potential_paper") - harvester.sum() - tire.sum()
        ),
        residual_physical_j=float(
            e_road.sum() - stored - change("potential_physical") - harvester.sum() - tire_loss.sum()
        ),
        magnetic_change_j=change("magnetic"),
        duration_s=float(t[-1] - t[0]),
        quadrature=quadrature,
        stored_scale_j=float(
            max(np.abs(terms[k]).max() for k in ("kinetic", "potential_paper", "magnetic"))
        ),
    )
    if check:
        # Judged by the midpoint balance: it isolates the time history's own error, where the
        # trapezoid's residual also holds its quadrature error, which on a sampled rough road
        # does not shrink with dt (0.05 s of ISO 8608 at 80 m/s: 3e-2 against 1e-16).
        balance = (
            ledger
            if quadrature == "midpoint"
            else time_ledger(model, response, "midpoint", check=False)
        )
        balance.check()
    return ledger


# --- harmonic steady state ---------------------------------------------------------------------


@dataclass(frozen=True)
class HarmonicPowers:
    """Mean powers over one period of the steady state, per frequency and unit [W].

    Both residuals vanish in steady state up to round-off.

    Attributes
    ----------
    omega : numpy.ndarray, shape (nw,)
        Angular frequencies [rad/s].
    input_power_w, tire_dissipation_w : numpy.ndarray, shape (nw, N)
        Road input and tire dissipation in the paper split.
    road_power_w, tire_loss_w : numpy.ndarray, shape (nw, N)
        The same in the physical split.
    harvester_dissipation_w : numpy.ndarray, shape (nw, N)
        ``harvested_power_w`` (load) + ``coil_loss_w``.
    harvested_power_w, coil_loss_w : numpy.ndarray, shape (nw, N)
        Power collected in the loads and lost in the coils.
    collection_ratio : numpy.ndarray, shape (nw,)
        Total harvested / total input (paper split; NaN without input) [1].
    residual_w, residual_physical_w : numpy.ndarray, shape (nw,)
        Total input minus total dissipation in the paper and the physical split.
    """

    omega: np.ndarray
    input_power_w: np.ndarray
    tire_dissipation_w: np.ndarray
    road_power_w: np.ndarray
    tire_loss_w: np.ndarray
    harvester_dissipation_w: np.ndarray
    harvested_power_w: np.ndarray
    coil_loss_w: np.ndarray
    collection_ratio: np.ndarray
    residual_w: np.ndarray
    residual_physical_w: np.ndarray

    @property
    def total_input_w(self) -> np.ndarray:
        return self.input_power_w.sum(axis=1)

    @property
    def total_harvested_w(self) -> np.ndarray:
        return self.harvested_power_w.sum(axis=1)


def phase_samples(amplitudes: np.ndarray, phases: int = HARMONIC_PHASES) -> np.ndarray:
    """Real signals Im{a e^(j phi_k)} at phi_k = 2 pi k / phases: (nw, k) -> (nw, phases, k)."""
    rotation = np.exp(2j * np.pi * np.arange(phases) / phases)
    return np.imag(amplitudes[:, None, :] * rotation[None, :, None])


def _check_mean_balance(omega, inflow: np.ndarray, dissipation: np.ndarray, split: str) -> None:
    """Mean input = mean dissipation per frequency to HARMONIC_LEDGER_RTOL, else raise."""
    with np.errstate(all="ignore"):
        residual = np.abs(inflow.sum(axis=1) - dissipation.sum(axis=1))
        scale = np.abs(inflow).sum(axis=1) + np.abs(dissipation).sum(axis=1)
        relative = np.where(scale > 0.0, residual / scale, np.where(residual > 0, np.inf, 0.0))
    bad = ~(relative <= HARMONIC_LEDGER_RTOL)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise IllConditionedError(
            f"the mean-power ledger ({split} split) does not balance at omega = "
            f"{omega[i]:.6g} rad/s: input - dissipation = {relative[i]:.2g} of the flows "
            f"(tolerance {HARMONIC_LEDGER_RTOL:g}); the steady state is ill-conditioned"
        )


def harmonic_powers(model: VehicleModel, response: HarmonicResponse) -> HarmonicPowers:
    """Mean powers of a harmonic steady state.

    The generated energy function is evaluated at ``HARMONIC_PHASES`` equally spaced phases of
    one period and averaged, which is exact for these quadratic forms.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    response : HarmonicResponse
        The steady state (:func:`~regen_suspension.linear.harmonic.steady_state`).

    Returns
    -------
    HarmonicPowers
        Mean powers [W] per frequency and unit.

    Raises
    ------
    IllConditionedError
        The mean power balance does not close within its tolerance.
    """
    nw, n = response.omega.size, model.n_units
    k = HARMONIC_PHASES

    def rows(a: np.ndarray) -> np.ndarray:
        return phase_samples(a, k).reshape(nw * k, -1)

    current = None if response.current is None else rows(response.current)
    x = rows(np.hstack([response.q, response.velocity]))
    terms = energy_terms(model, x, rows(response.road), rows(response.road_rate), current)

    def mean(name: str) -> np.ndarray:
        return terms[name].reshape(nw, k, n).mean(axis=1)

    p_in, p_road = mean("input_power_paper"), mean("road_power_physical")
    tire, tire_loss = mean("tire_dissipation_paper"), mean("tire_loss_physical")
    harvester, harvested = mean("harvester_dissipation"), mean("harvested_power")
    total_in = p_in.sum(axis=1)
    ratio = np.full(nw, np.nan)
    np.divide(harvested.sum(axis=1), total_in, out=ratio, where=total_in != 0.0)
    _check_mean_balance(response.omega, p_in, harvester + tire, "paper")
    _check_mean_balance(response.omega, p_road, harvester + tire_loss, "physical")
    return HarmonicPowers(
        omega=response.omega,
        input_power_w=p_in,
        tire_dissipation_w=tire,
        road_power_w=p_road,
        tire_loss_w=tire_loss,
        harvester_dissipation_w=harvester,
        harvested_power_w=harvested,
        coil_loss_w=mean("coil_loss"),
        collection_ratio=ratio,
        residual_w=total_in - (harvester + tire).sum(axis=1),
        residual_physical_w=p_road.sum(axis=1) - (harvester + tire_loss).sum(axis=1),
    )
