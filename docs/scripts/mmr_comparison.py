"""MMR against the plain rotary harvester of the same k_t, n, J on the paper car.

Runs the full vehicle (``simulate_nonlinear``) on a sine, a bump and a class C random road
for ``examples/mmr_sedan.toml`` and for the same file with ``motion_rectifier = false``, and
prints harvested energy, peak strut force and the ISO 2631 Wk-weighted rms heave
acceleration; writes ``docs/mmr_speeds.png`` (w(t) against n |s'(t)| of unit 1 on the sine).

    python docs/scripts/mmr_comparison.py
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.signal import lsim

from regen_suspension.model import VehicleModel
from regen_suspension.numerics.comfort import weighting_realisation
from regen_suspension.time_domain.runs import build_road, run_road
from regen_suspension.vehicle import load_vehicle

ROOT = Path(__file__).parents[2]
ROADS = {
    "sine 0.01 m, pi rad/m, 10 m/s, 3 s": (
        "sine",
        10.0,
        3.0,
        {"height": 0.01, "wavenumber": np.pi},
    ),
    "bump 0.05 m, 1 rad/m, 20 m/s, 1.5 s": ("ramp", 20.0, 1.5, {"height": 0.05}),
    "ISO 8608 class C, 20 m/s, 3 s": ("iso8608", 20.0, 3.0, {"road_class": "C"}),
}


def plain(vehicle):
    units = tuple(
        replace(u, harvester=replace(u.harvester, motion_rectifier=False)) for u in vehicle.units
    )
    return replace(vehicle, units=units, name=vehicle.name + " (plain rotary)")


def wk_rms(t, a):
    A, B, C, D = weighting_realisation("Wk")
    _, y, _ = lsim((A, B, C, D), a, t)
    return float(np.sqrt(np.mean(y**2)))


def strut_force(run):
    """Peak harvester force at the strut [N]: the rectifier's, or the plain rotary's
    b MR s'' + C MR s' (inertance and damping from the harvester)."""
    r = run.response
    if r.rectifier is not None:
        return float(np.abs(r.rectifier.terms["rectifier_force"]).max())
    model = run.model
    ext = model.body_point_matrix.copy()
    ext[:, 3:] -= np.eye(model.n_units)
    mr = np.array([u.motion_ratio for u in model.vehicle.units])
    b = np.array([u.harvester.inertance for u in model.vehicle.units])
    c = np.array([u.harvester.damping for u in model.vehicle.units])
    force = (r.a @ ext.T) * mr * b + (r.v @ ext.T) * mr * c
    return float(np.abs(force).max())


def main():
    mmr = load_vehicle(ROOT / "examples" / "mmr_sedan.toml")
    print("| road | harvester | harvested (J) | peak strut force (N) | Wk rms (m/s^2) | engaged |")
    print("|---|---|---|---|---|---|")
    sine_run = None
    for label, (kind, speed, duration, options) in ROADS.items():
        for vehicle in (mmr, plain(mmr)):
            road = build_road(vehicle, kind, speed, duration, **options)
            run = run_road(VehicleModel(vehicle), road, duration, kind="nonlinear")
            rect = run.response.rectifier
            engaged = "-" if rect is None else f"{rect.engaged_fraction.min():.3f}"
            name = "MMR" if rect is not None else "plain rotary"
            print(
                f"| {label} | {name} | {run.ledger.total_harvested_j:.2f} | "
                f"{strut_force(run):.0f} | {wk_rms(run.t, run.response.a[:, 0]):.3f} | {engaged} |"
            )
            if rect is not None and kind == "sine":
                sine_run = run
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rect = sine_run.response.rectifier
    fig, ax = plt.subplots(figsize=(6, 2.6))
    window = sine_run.t <= 0.6
    ax.plot(sine_run.t[window], rect.input_speed[window, 0], label="n |s'(t)|, input")
    ax.plot(sine_run.t[window], rect.flywheel_speed[window, 0], "--", label="w(t), flywheel")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("rad/s")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "mmr_speeds.png", dpi=80)


if __name__ == "__main__":
    main()
