"""Trade-off figure: ride comfort against power and road holding, LQR against harvesters."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .style import grid, panel_label, save


def plot_tradeoff(
    sweep: Mapping[str, np.ndarray],
    designs: Sequence[Mapping],
    path: Path,
    *,
    title: str = "",
) -> Path:
    """Two panels against the Wk-weighted RMS heave acceleration [m/s^2].

    a) mean power [W]: what the LQR actuators must supply (E[(f v)+], and the net E[f v] they
       absorb when negative) and what the harvesters collect; b) mean RMS tire load [N] (drawn
       only where bounded). ``sweep`` is :func:`regen_suspension.ride_control.active.tradeoff`;
       ``designs``
       the rows of :func:`regen_suspension.ride_control.active.compare_lqr`, marked as points.
    """
    fig, axes = grid(1, 2, (4.2, 3.2), title)
    ax_p, ax_t = axes[0]
    acc_l, acc_p = sweep["lqr_weighted_acc"], sweep["passive_weighted_acc"]
    ax_p.loglog(sweep["lqr_supplied_power_w"], acc_l, "-o", ms=3, label="LQR: supplied E[(f v)+]")
    absorbed = -sweep["lqr_net_power_w"]
    keep = absorbed > 0
    ax_p.loglog(absorbed[keep], acc_l[keep], "--", label="LQR: net absorbed -E[f v]")
    ax_p.loglog(sweep["passive_harvested_w"], acc_p, "-s", ms=3, label="harvesters: collected")
    cases = [r for r in designs if r["design"] != "LQR"]
    ax_p.plot(
        [r["harvested_power_total_w"] for r in cases],
        [r["rms_weighted_acceleration_m_s2"] for r in cases],
        "kx",
        label="harvesters: " + ", ".join(r["design"].removeprefix("passive ") for r in cases),
    )
    for row in designs:
        if row["design"] == "LQR":
            ax_p.plot(
                row["actuator_supplied_power_total_w"],
                row["rms_weighted_acceleration_m_s2"],
                "k*",
                ms=9,
                label="LQR, given weights",
            )
    ax_p.set_xlabel("mean power (W)")
    ax_p.set_ylabel("Wk-weighted RMS heave acceleration (m/s²)")
    ax_p.legend(fontsize=7)
    panel_label(ax_p, 0)
    tl_l, tl_p = sweep["lqr_tire_load_n"], sweep["passive_tire_load_n"]
    if np.all(np.isfinite(tl_l)) and np.all(np.isfinite(tl_p)):
        ax_t.plot(tl_l, acc_l, "-o", ms=3, label="LQR")
        ax_t.plot(tl_p, acc_p, "-s", ms=3, label="harvesters")
        ax_t.set_yscale("log")
        ax_t.legend(fontsize=7)
    else:
        ax_t.text(
            0.5,
            0.5,
            "RMS tire load unbounded on this road\n(static response to road "
            "height;\nsee the 'unbounded' notes)",
            ha="center",
            va="center",
            transform=ax_t.transAxes,
            fontsize=8,
        )
    ax_t.set_xlabel("mean RMS dynamic tire load (N)")
    ax_t.set_ylabel("Wk-weighted RMS heave acceleration (m/s²)")
    panel_label(ax_t, 1)
    return save(fig, path)
