"""The converter and its store over a run: from each unit's load power to the stored energy.

The converter emulates each unit's load resistance R for its coil, so the mechanics of a run
are those of the plain load and the store is a post-processing of the run's per-unit load
power P_R(t) = R i(t)^2 (so i^2 = P_R / R exactly, with or without inductance or rectifier).
The converter delivers

    P_c(t) = sum_l (P_R,l - r_s i_l^2) - N (P_q + P_ctl)

into the store (quiescent P_q and controller P_ctl per unit, drawn whenever the vehicle runs).
On each step of the run's grid the delivered energy is the trapezoid of P_c on its samples
(exact for the constant-power check); the store's terminal voltage at the step's start
(battery: its constant V; supercapacitor: v = sqrt(2 E / C)) and its series resistance R_s
split the step's mean power p = v I + R_s I^2 into stored v I and lost R_s I^2. A full store
curtails the excess (``curtailed_j``); an empty one, or one that cannot deliver p
(v^2 + 4 R_s p < 0), leaves the demand unmet (``unmet_j``) and the run is not self-powered.
The ledger offered = stored + converter loss + storage loss + electronics + curtailed - unmet
closes to ``LEDGER_RTOL`` or the result is an error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import IllConditionedError, InputError
from ..vehicle import Vehicle
from ..vehicle.types import Battery, Electronics

LEDGER_RTOL = 1e-9
"""Largest relative residual of the store's ledger (of the energy offered and drawn)."""

_J_PER_WH = 3600.0


@dataclass(frozen=True)
class StorageResult:
    """The store over a run [J, V, s].

    Attributes
    ----------
    kind : str
        "battery" or "supercapacitor".
    t : numpy.ndarray
        Sample times [s].
    energy_j : numpy.ndarray
        Stored energy at each sample [J] (battery: above empty; supercapacitor: C v^2 / 2).
    offered_j : float
        Energy of the units' loads, int sum P_R dt [J].
    stored_energy_j : float
        Change of the stored energy over the run [J].
    converter_loss_j, storage_loss_j, electronics_energy_j, curtailed_j, unmet_j : float
        Conduction loss i^2 r_s, the store's series-resistance loss, the quiescent and
        controller draws, the energy a full store could not take and the draw an empty store
        could not deliver [J].
    empty_time_s : float or None
        When the store first could not deliver the draw [s], None if never.
    level : numpy.ndarray
        SOC [1] (battery) or voltage [V] (supercapacitor) at each sample.
    """

    kind: str
    t: np.ndarray
    energy_j: np.ndarray
    offered_j: float
    stored_energy_j: float
    converter_loss_j: float
    storage_loss_j: float
    electronics_energy_j: float
    curtailed_j: float
    unmet_j: float
    empty_time_s: float | None
    level: np.ndarray

    @property
    def self_powered(self) -> bool:
        """True when the store never emptied."""
        return self.empty_time_s is None

    @property
    def level_column(self) -> str:
        """CSV column name of ``level``."""
        return "soc" if self.kind == "battery" else "storage_voltage_v"

    def fields(self) -> dict:
        """The CLI's JSON fields (``simulate``, ``drive``, ``semi-active``)."""
        return {
            "storage_kind": self.kind,
            "stored_energy_j": self.stored_energy_j,
            "converter_loss_j": self.converter_loss_j,
            "storage_loss_j": self.storage_loss_j,
            "electronics_energy_j": self.electronics_energy_j,
            "curtailed_j": self.curtailed_j,
            "unmet_j": self.unmet_j,
            self.level_column: float(self.level[-1]),
            "self_powered": self.self_powered,
            "store_empty_time_s": self.empty_time_s,
        }

    def text(self) -> str:
        """One paragraph for the CLI's text output."""
        level = (
            f"SOC {self.level[-1]:.6g}"
            if self.kind == "battery"
            else f"voltage {self.level[-1]:.6g} V"
        )
        powered = (
            "self-powered (the store never emptied)"
            if self.self_powered
            else f"NOT self-powered: the store emptied at t = {self.empty_time_s:.6g} s "
            f"({self.unmet_j:.4g} J unmet)"
        )
        return (
            f"{self.kind}: stored {self.stored_energy_j:.6g} J, converter loss "
            f"{self.converter_loss_j:.4g} J, storage loss {self.storage_loss_j:.4g} J, "
            f"electronics {self.electronics_energy_j:.4g} J, curtailed "
            f"{self.curtailed_j:.4g} J; final {level}; {powered}"
        )


def electronics_of(vehicle: Vehicle) -> Electronics:
    """The vehicle's ``[electronics]``, or an InputError naming what is missing."""
    if vehicle.electronics is None:
        raise InputError(f"{vehicle.name}: the vehicle file has no [electronics] table")
    return vehicle.electronics


def store_power(
    electronics: Electronics,
    t: np.ndarray,
    load_power_w: np.ndarray,
    load_resistance: np.ndarray,
) -> StorageResult:
    """Integrate the converter's output into the store on the samples ``t`` (trapezoid).

    Parameters
    ----------
    electronics : Electronics
        Converter and store.
    t : numpy.ndarray, shape (nt,)
        Sample times [s], increasing.
    load_power_w : numpy.ndarray, shape (nt, N)
        Power in each unit's emulated load resistance, P_R = R i^2 [W].
    load_resistance : numpy.ndarray, shape (N,)
        R of each unit [ohm].

    Returns
    -------
    StorageResult
        The store's history and ledger.

    Raises
    ------
    IllConditionedError
        If the ledger does not close to ``LEDGER_RTOL``.
    """
    t = np.asarray(t, dtype=float)
    p_r = np.atleast_2d(np.asarray(load_power_w, dtype=float)).sum(axis=1)
    conduction = np.atleast_2d(np.asarray(load_power_w, dtype=float)) @ (
        electronics.converter_series_resistance / np.asarray(load_resistance, dtype=float)
    )
    dt = np.diff(t)
    offered = 0.5 * dt * (p_r[:-1] + p_r[1:])
    converter = 0.5 * dt * (conduction[:-1] + conduction[1:])
    n_units = np.shape(load_power_w)[1]
    return store_steps(electronics, t, offered, converter, n_units)


def store_steps(
    electronics: Electronics,
    t: np.ndarray,
    offered_j: np.ndarray,
    converter_loss_j: np.ndarray,
    n_units: int,
) -> StorageResult:
    """Charge the store step by step from the energy each step offers.

    Parameters
    ----------
    electronics : Electronics
        Converter and store.
    t : numpy.ndarray, shape (nt,)
        Sample times [s], increasing.
    offered_j : numpy.ndarray, shape (nt - 1,)
        Energy into the units' loads on each step, all units [J].
    converter_loss_j : numpy.ndarray, shape (nt - 1,)
        Conduction loss i^2 r_s on each step, all units [J].
    n_units : int
        Units that draw the quiescent and controller power.

    Returns
    -------
    StorageResult
        The store's history and ledger.

    Raises
    ------
    IllConditionedError
        If the ledger does not close to ``LEDGER_RTOL``.
    """
    dt = np.diff(t)
    draw = n_units * (electronics.converter_quiescent_power + electronics.controller_power)
    step_j = offered_j - converter_loss_j - draw * dt
    s = electronics.storage
    battery = isinstance(s, Battery)
    if battery:
        e_max = s.capacity_wh * _J_PER_WH
        e = s.initial_soc * e_max
        r_s = s.internal_resistance
    else:
        e_max = 0.5 * s.capacitance * s.max_voltage**2
        e = 0.5 * s.capacitance * s.initial_voltage**2
        r_s = s.esr
    energy = np.empty(t.size)
    energy[0] = e
    storage_loss = curtailed = unmet = 0.0
    empty_time = None
    for k, (w, h) in enumerate(zip(step_j, dt, strict=True)):
        v = s.voltage if battery else math.sqrt(2.0 * e / s.capacitance)
        p = w / h
        disc = v * v + 4.0 * r_s * p
        if disc < 0.0 or (v == 0.0 and p < 0.0):  # the store cannot deliver this power
            unmet -= w
            target = e
            empty_time = float(t[k]) if empty_time is None else empty_time
        else:
            root = v + math.sqrt(disc)
            current = 2.0 * p / root if root > 0.0 else 0.0  # of v I + r_s I^2 = p
            loss = r_s * current * current * h
            storage_loss += loss
            target = e + w - loss
            if target < 0.0:  # empties within the step
                unmet -= target
                target = 0.0
                empty_time = float(t[k]) if empty_time is None else empty_time
            elif target > e_max:
                curtailed += target - e_max
                target = e_max
        e = target
        energy[k + 1] = e

    offered = float(np.sum(offered_j))
    converter_loss = float(np.sum(converter_loss_j))
    electronics_energy = draw * float(t[-1] - t[0])
    stored = float(energy[-1] - energy[0])
    # unmet is a negative contribution: the demand an empty store did not deliver.
    residual = offered - (
        stored + converter_loss + storage_loss + electronics_energy + curtailed - unmet
    )
    scale = offered + converter_loss + electronics_energy + abs(stored) + curtailed + unmet
    if abs(residual) > LEDGER_RTOL * max(scale, 1e-300):
        raise IllConditionedError(
            f"the store's energy ledger does not close: residual {residual:.3g} J of "
            f"{scale:.3g} J (tolerance {LEDGER_RTOL:g} relative)"
        )
    level = energy / e_max if battery else np.sqrt(2.0 * energy / s.capacitance)
    return StorageResult(
        kind=s.kind,
        t=t,
        energy_j=energy,
        offered_j=offered,
        stored_energy_j=stored,
        converter_loss_j=converter_loss,
        storage_loss_j=storage_loss,
        electronics_energy_j=electronics_energy,
        curtailed_j=curtailed,
        unmet_j=unmet,
        empty_time_s=empty_time,
        level=level,
    )


def mean_store_power(
    electronics: Electronics, harvested_power_w: np.ndarray, load_resistance: np.ndarray
) -> dict:
    """Mean power the converter delivers into the store on a stationary random road [W].

    The converter emulates R, so the mean load powers P_R,l of the random-road solution are
    unchanged; the mean conduction loss is r_s E[i^2] = r_s P_R,l / R_l (the coil current's
    variance), and the quiescent and controller draws are constant. The store's own loss
    depends on its state and is left out (the time-domain runs give it).

    Parameters
    ----------
    electronics : Electronics
        Converter and store.
    harvested_power_w : numpy.ndarray, shape (N,)
        Mean power in each unit's load [W].
    load_resistance : numpy.ndarray, shape (N,)
        R of each unit [ohm].

    Returns
    -------
    dict
        ``store_power_w`` (mean into the store), ``converter_loss_w`` and
        ``electronics_power_w`` [W].
    """
    p_r = np.asarray(harvested_power_w, dtype=float)
    converter = float(
        np.sum(p_r * electronics.converter_series_resistance / np.asarray(load_resistance))
    )
    draw = p_r.size * (electronics.converter_quiescent_power + electronics.controller_power)
    return {
        "store_power_w": float(p_r.sum()) - converter - draw,
        "converter_loss_w": converter,
        "electronics_power_w": draw,
    }


def load_resistances(vehicle: Vehicle) -> np.ndarray:
    """R of each unit [ohm] (every unit has a harvester when the vehicle has electronics)."""
    return np.array([u.harvester.load_resistance for u in vehicle.units])


def run_storage(run) -> StorageResult | None:
    """The store over a time-domain run (``TimeRun`` or ``NonlinearRun``), None without
    ``[electronics]``.

    Parameters
    ----------
    run : TimeRun or NonlinearRun
        A run of a vehicle (its ``harvested_power_w`` is the per-unit load power P_R [W]).

    Returns
    -------
    StorageResult or None
        The store's history and ledger, None if the vehicle has no electronics.
    """
    vehicle = run.model.vehicle
    if vehicle.electronics is None:
        return None
    return store_power(vehicle.electronics, run.t, run.harvested_power_w, load_resistances(vehicle))
