"""Random-road metrics from one Lyapunov solution, against time-domain Monte Carlo simulations
and an exact frequency-domain integration.

Monte Carlo runs use the absolute-coordinate model (generated A, B with road heights h as the
input; no quasi-static offset, no road model of the package except where stated) and the
generated energy function for the harvested power. Each comparison allows 4 standard errors
of the Monte Carlo mean (batch means or replications, computed here) plus a small stated bias
allowance for the time discretisation.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import control as ct
import numpy as np
import pytest
from scipy import signal
from spectral_reference import spectral_covariance
from threadpoolctl import threadpool_limits

from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import vehicle_state_space
from regen_suspension.numerics.comfort import iso2631_weighting
from regen_suspension.numerics.integrators import exact_foh
from regen_suspension.random_road import (
    COHERENCE_XC,
    RoadSpec,
    band_filter,
    coherence_model,
    output_covariance,
    random_road_response,
    road_system,
)
from regen_suspension.roads.profiles import (
    ISO8608_CLASSES,
    iso8608_profile,
    isotropic_coherency,
    road_input,
)
from regen_suspension.vehicle import Harvester, load_vehicle, paper_vehicle, vehicle_to_toml

N_SIGMA = 4.0


@pytest.fixture(scope="module")
def model():
    return VehicleModel(paper_vehicle())


@pytest.fixture(autouse=True, scope="module")
def _one_blas_thread():
    # The long simulations are skinny matrix products; BLAS threads only contend on them.
    with threadpool_limits(limits=1):
        yield


# --- Monte Carlo machinery ---------------------------------------------------------------------


def simulate(model, h, dt):
    """Exact response x = [q; q'] to road heights h (nt, N) linear between samples.

    x^ = x - B_hdot h removes the derivative input: x^' = A x^ + (A B_hdot + B_h) h, so the
    piecewise-linear h (piecewise-constant hdot) is integrated exactly by the first-order hold.
    """
    A, B = model.state_space
    N = model.n_units
    B_h, B_hd = B[:, :N], B[:, N:]
    _, x_hat = exact_foh(A, A @ B_hd + B_h, h, dt)
    return x_hat + h @ B_hd.T


def accelerations(model, x, h, hdot):
    A, B = model.state_space
    n = model.n_dofs
    return (x @ A.T + np.hstack([h, hdot]) @ B.T)[:, n:]


def weighted(signal, dt, name="Wk"):
    W = iso2631_weighting(name)
    _, xw = exact_foh(W.A, W.B, signal, dt)
    return xw @ np.asarray(W.C).T[:, 0]


def batch_mean(samples, n_batches=20):
    """Mean and its standard error from batch means (batches much longer than the memory)."""
    samples = np.asarray(samples)
    size = samples.shape[0] // n_batches
    means = samples[: size * n_batches].reshape(n_batches, size, *samples.shape[1:]).mean(axis=1)
    return means.mean(axis=0), means.std(axis=0, ddof=1) / math.sqrt(n_batches)


def assert_mc(estimate, stderr, expected, bias=0.005, what="", teeth=0.10):
    """|MC - expected| <= 4 standard errors + bias * |expected| (elementwise), and that
    allowance at most ``teeth`` of |expected| (so the comparison can catch a real error)."""
    estimate, stderr, expected = (
        np.atleast_1d(np.asarray(a, dtype=float)) for a in (estimate, stderr, expected)
    )
    allowed = N_SIGMA * stderr + bias * np.abs(expected)
    assert np.all(np.abs(estimate - expected) <= allowed), (
        f"{what}: MC {estimate} +- {stderr}, expected {expected}"
    )
    assert np.all(allowed <= teeth * np.abs(expected)), f"{what}: MC too noisy ({stderr})"


def white_road(model, spec, duration, dt, seed):
    """Independent piecewise-constant white road velocities of two-sided intensity q."""
    q = spec.intensity.two_sided_hz
    nt = int(round(duration / dt)) + 1
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((nt, model.n_units)) * math.sqrt(q / dt)
    h = np.vstack([np.zeros(model.n_units), np.cumsum(v[:-1] * dt, axis=0)])
    return h, v


# --- tests -----------------------------------------------------------------------------------


def test_white_road_velocity_intensity_convention():
    spec = RoadSpec("C", 20.0, tracks="independent", wheelbase_delay=False)
    level = spec.intensity
    # one-sided velocity PSD (2 pi n0)^2 G_d(n0) V; Lyapunov intensity is its half
    assert level.one_sided_hz == pytest.approx((2 * math.pi * 0.1) ** 2 * 256e-6 * 20.0)
    assert level.two_sided_hz == pytest.approx(level.one_sided_hz / 2)
    assert ISO8608_CLASSES["C"] == 256e-6


def test_independent_white_road_against_monte_carlo(model):
    """Ideal ISO 8608 road, independent tracks: every finite metric against MC."""
    spec = RoadSpec("C", 20.0, tracks="independent", wheelbase_delay=False)
    res = random_road_response(model, spec)
    dt, skip = 2.5e-3, 4000
    h, v = white_road(model, spec, 500.0, dt, seed=11)
    x = simulate(model, h, dt)
    acc = accelerations(model, x, h, v)
    n = model.n_dofs
    body = acc[skip:, :3] ** 2
    m, se = batch_mean(body)
    expected = np.array(
        [res.ride["rms_body_acceleration_m_s2"][k] for k in ("heave", "roll", "pitch")]
    )
    assert_mc(m, se, expected**2, what="body accelerations")
    bp = (acc[skip:, :3] @ model.body_point_matrix[:, :3].T) ** 2
    m, se = batch_mean(bp)
    assert_mc(
        m, se, np.array(res.ride["rms_body_point_acceleration_m_s2"]) ** 2, what="body points"
    )
    aw = weighted(acc[:, 0], dt)[skip:]
    m, se = batch_mean(aw**2)
    assert_mc(m, se, res.ride["rms_weighted_acceleration_m_s2"] ** 2, what="Wk")
    rotational = res.ride["rms_weighted_rotational_acceleration_rad_s2"]
    for i, dof in ((1, "roll"), (2, "pitch")):
        m, se = batch_mean(weighted(acc[:, i], dt, "We")[skip:] ** 2)
        # We weights the slow body motion (below 1 Hz): fewer independent cycles in 500 s
        assert_mc(m, se, rotational[dof] ** 2, what=f"We {dof}", teeth=0.16)
    rate = (x[skip:, n:] @ model.deflection_matrix.T) ** 2
    m, se = batch_mean(rate)
    assert_mc(m, se, np.array(res.ride["rms_travel_rate_m_s"]) ** 2, what="travel rate")
    # harvested power from the generated energy function (every 4th sample suffices for a mean)
    e = model.energy(x[skip::4], h[skip::4], v[skip::4])
    m, se = batch_mean(e["harvested_power"])
    assert_mc(m, se, res.harvested_power_w, what="harvested power")
    m, se = batch_mean(e["harvester_dissipation"])
    assert_mc(m, se, res.harvester_dissipation_w, what="harvester dissipation")
    assert res.harvested_power_total_w == pytest.approx(sum(res.harvested_power_w))

    # unbounded ones: the warp of independent tracks, and white feedthrough
    for key in ("rms_suspension_travel_m", "rms_tire_load_n", "rms_unsprung_acceleration_m_s2"):
        assert all(math.isinf(value) for value in res.ride[key])
        assert key in res.unbounded
    assert "statically" in res.unbounded["rms_suspension_travel_m"]
    # ... and in the simulation the travel's mean square keeps growing (random-walk warp)
    travel2 = np.mean((x[:, :n] @ model.deflection_matrix.T) ** 2, axis=1)
    half = travel2.size // 2
    assert travel2[half:].mean() > 2.0 * travel2[:half].mean()
    assert "feedthrough" in res.unbounded["rms_unsprung_acceleration_m_s2"]
    assert all(math.isinf(p) for p in res.input_power_w)
    assert "c hdot^2" in res.unbounded["input_power_w"]


def band_limited_road(model, spec, duration, dt, seed):
    """Road heights and velocities of white noise through the band filter, simulated exactly.

    Per unit, the band filter F_b and F_b / s (height) driven by piecewise-constant white
    noise, discretised exactly (zero-order hold) and run as difference equations.
    """
    band = band_filter(spec)
    q = spec.intensity.two_sided_hz
    nt = int(round(duration / dt)) + 1
    rng = np.random.default_rng(seed)
    w = rng.standard_normal((nt, model.n_units)) * math.sqrt(q / dt)
    tf = ct.tf(band)
    num, den = np.ravel(tf.num[0][0]), np.ravel(tf.den[0][0])
    out = []
    for tf_num, tf_den in ((num, den), (num, np.append(den, 0.0))):  # hdot = F_b w, h = F_b w / s
        b, a, _ = signal.cont2discrete((tf_num, tf_den), dt, method="zoh")
        out.append(signal.lfilter(np.ravel(b), a, w, axis=0))
    hdot, h = out
    return h, hdot


@pytest.mark.slow  # Monte Carlo
def test_band_limited_road_against_monte_carlo(model):
    """With --band every metric is finite, including travel, tire load and input power."""
    spec = RoadSpec(
        "C", 20.0, tracks="independent", wheelbase_delay=False, band=(0.05, 0.75)
    )  # 1 .. 15 Hz
    res = random_road_response(model, spec)
    assert res.unbounded == {}
    # The smooth banded road enters the vehicle as piecewise-linear h: a hold error of
    # (pi f dt)^2 / 3 in amplitude, 0.1 % at 15 Hz with this step.
    dt, skip = 1.25e-3, 8000
    h, hdot = band_limited_road(model, spec, 1000.0, dt, seed=5)
    x = simulate(model, h, dt)
    n = model.n_dofs
    m_ = model.matrices
    k, c = np.diag(m_.K_road[3:]), np.diag(m_.C_road[3:])
    z, zdot = x[skip:, 3:n], x[skip:, n + 3 :]
    h, hdot = h[skip:], hdot[skip:]
    travel = x[skip:, :n] @ model.deflection_matrix.T
    elastic = k * (h - z)
    total = elastic + c * (hdot - zdot)
    acc = accelerations(model, x[skip:], h, hdot)
    checks = {
        "rms_suspension_travel_m": travel**2,
        "rms_tire_load_n": elastic**2,
        "rms_tire_load_total_n": total**2,
        "rms_unsprung_acceleration_m_s2": acc[:, 3:] ** 2,
    }
    for key, samples in checks.items():
        m, se = batch_mean(samples)
        assert_mc(m, se, np.array(res.ride[key]) ** 2, what=key)
    m, se = batch_mean(hdot * total)
    assert_mc(m, se, res.input_power_w, what="input power")
    m, se = batch_mean(c * (hdot - zdot) ** 2)
    assert_mc(m, se, res.tire_dissipation_w, what="tire dissipation")
    e = model.energy(x[skip::16], h[::16], hdot[::16])
    m, se = batch_mean(e["harvested_power"])
    assert_mc(m, se, res.harvested_power_w, what="harvested power")
    # stationary energy balance: what the road delivers is what harvesters and tires dissipate
    assert sum(res.input_power_w) == pytest.approx(
        sum(res.harvester_dissipation_w) + sum(res.tire_dissipation_w), rel=1e-8
    )


def test_generated_iso8608_road_identical_tracks_with_wheelbase_delay(model):
    """A generated ISO 8608 road (roads.iso8608_profile), one track for all wheels, rear delayed.

    The profile is periodic: after the transient, one whole period is averaged. Replications
    (seeds) give the Monte Carlo error; with the FFT synthesis' fixed amplitudes and a single
    track it is tiny (the period average is a sum over the spectral lines whatever the phases),
    so the 0.5 % allowance for the line spacing and the linear interpolation of the profile
    dominates. The generated road holds only the ISO band
    0.011..2.83 cycles/m; the white-road Lyapunov values are corrected by the out-of-band part
    computed by exact frequency-domain integration.
    """
    V = 20.0
    spec = RoadSpec("C", V, tracks="identical", wheelbase_delay=True)
    res = random_road_response(model, spec)
    assert "rms_suspension_travel_m" not in res.unbounded
    band = (0.011, 2.83)
    outputs = ["heave_acc", "pitch_acc", "heave_acc_Wk"]
    outputs += [f"{b}_{i}" for b in ("travel", "tire_load", "travel_rate") for i in (1, 3)]
    full = np.diag(spectral_covariance(model, spec, outputs))
    inband = np.diag(spectral_covariance(model, spec, outputs, f_range=(band[0] * V, band[1] * V)))
    lyap = [
        res.ride["rms_body_acceleration_m_s2"]["heave"] ** 2,
        res.ride["rms_body_acceleration_m_s2"]["pitch"] ** 2,
        res.ride["rms_weighted_acceleration_m_s2"] ** 2,
    ]
    for key in ("rms_suspension_travel_m", "rms_tire_load_n", "rms_travel_rate_m_s"):
        lyap += [res.ride[key][0] ** 2, res.ride[key][2] ** 2]
    lyap = np.array(lyap)
    np.testing.assert_allclose(lyap, full, rtol=2e-3)  # Pade delay vs exact delay

    x_units = [u.x for u in model.vehicle.units]
    dx = 2.54 / 100  # wheelbase a + b = 100 samples: rear breakpoints fall on the time grid
    dt = dx / V
    k = np.diag(model.matrices.K_road[3:])
    n = model.n_dofs
    estimates = []
    for seed in (1, 2, 3):
        profile = iso8608_profile("C", 1200.0, dx=dx, band=band, seed=seed)
        period = profile.distance.size - 1
        skip = int(round(8.0 / dt))
        t = dt * np.arange(skip + period + 1)
        ri = road_input(x_units, V, [profile] * model.n_units)
        h, hdot = ri.heights(t).T, ri.rates(t).T
        x = simulate(model, h, dt)
        sl = slice(skip, skip + period)  # exactly one period of the steady state
        acc = accelerations(model, x[sl], h[sl], hdot[sl])
        aw = weighted(accelerations(model, x, h, hdot)[:, 0], dt)[sl]
        travel = x[sl, :n] @ model.deflection_matrix.T
        rate = x[sl, n:] @ model.deflection_matrix.T
        tire = k * (h[sl] - x[sl, 3:n])
        row = [np.mean(acc[:, 0] ** 2), np.mean(acc[:, 2] ** 2), np.mean(aw**2)]
        for sig in (travel, tire, rate):
            row += [np.mean(sig[:, 0] ** 2), np.mean(sig[:, 2] ** 2)]
        estimates.append(row)
    estimates = np.array(estimates)
    mean = estimates.mean(axis=0)
    se = estimates.std(axis=0, ddof=1) / math.sqrt(len(estimates))
    expected = lyap - (full - inband)
    assert_mc(mean, se, expected, bias=0.005, what="generated ISO road")


@pytest.mark.parametrize(
    "tracks, delay, speed, band, rtol",
    [
        ("independent", False, 20.0, (0.05, 0.75), 2e-3),  # static warp part included
        ("independent", True, 20.0, None, 2e-3),
        ("identical", False, 20.0, None, 2e-3),
        ("identical", True, 5.0, None, 2e-3),
        ("coherent", False, 10.0, None, 0.03),
        ("coherent", True, 20.0, None, 0.03),
    ],
)
def test_lyapunov_equals_exact_frequency_domain(model, tracks, delay, speed, band, rtol):
    """One Lyapunov solution vs integration with exact e^(-j w tau) and the exact coherency.

    Pade delays agree to 0.2 % of the RMS; the rational coherence model to 3 % (its stated
    bound, docs/random-road.md). The frequency-domain side works in absolute coordinates, so
    it checks the quasi-static offset and its static road-height terms too.
    """
    spec = RoadSpec("C", speed, tracks=tracks, wheelbase_delay=delay, band=band)
    cov = output_covariance(
        vehicle_state_space(model, coordinates="quasi_static"), road_system(model, spec)
    )
    outputs = ["heave_acc", "roll_acc", "pitch_acc", "heave_acc_Wk", "roll_acc_We", "pitch_acc_We"]
    outputs += [f"{b}_{i}" for b in ("travel", "tire_load", "travel_rate") for i in (1, 2, 3)]
    if tracks == "identical":
        outputs.remove("roll_acc")  # zero: nothing to compare
        outputs.remove("roll_acc_We")
    exact = np.sqrt(np.diag(spectral_covariance(model, spec, outputs)))
    lyap = np.sqrt([cov.variance(o) for o in outputs])
    np.testing.assert_allclose(lyap, exact, rtol=rtol)


def test_circuit_harvester_power_from_the_current():
    """RL circuit: harvested R E[I^2], dissipation (R + r) E[I^2]; E[I^2] vs frequency domain."""
    base = paper_vehicle()
    units = tuple(
        replace(u, harvester=Harvester(140.0, 4.0, 140.0**2 / u.harvester_damping - 4.0, 0.02))
        for u in base.units
    )
    model = VehicleModel(replace(base, units=units))
    spec = RoadSpec("C", 20.0, tracks="independent", wheelbase_delay=False)
    res = random_road_response(model, spec)
    assert res.harvester_model == "circuit"
    currents = [f"current_{i}" for i in range(1, 5)]
    i2 = np.diag(spectral_covariance(model, spec, currents, kind="circuit"))
    R = np.array([u.harvester.load_resistance for u in units])
    np.testing.assert_allclose(res.harvested_power_w, R * i2, rtol=1e-3)
    np.testing.assert_allclose(res.harvester_dissipation_w, (R + 4.0) * i2, rtol=1e-3)
    damper = random_road_response(model, spec, kind="damper")
    # the coil's lag (L/(R+r) = 2.6 ms) changes the power by a few per cent, not more
    np.testing.assert_allclose(
        res.harvester_dissipation_w, damper.harvester_dissipation_w, rtol=0.1
    )


def test_static_unboundedness_follows_the_road_pattern(model):
    """Travel is unbounded exactly when the random-walk height pattern cannot be followed."""
    expect_finite = {
        ("independent", False): False,  # 4 independent heights: warp
        ("independent", True): True,  # two tracks: roll and pitch follow
        ("identical", False): True,  # independent axles: heave and pitch follow
        ("identical", True): True,
        ("coherent", False): True,  # left/right difference height is stationary
        ("coherent", True): True,
    }
    for (tracks, delay), finite in expect_finite.items():
        res = random_road_response(model, RoadSpec("C", 20.0, tracks=tracks, wheelbase_delay=delay))
        travel = res.ride["rms_suspension_travel_m"]
        assert all(math.isfinite(t) for t in travel) == finite, (tracks, delay)
        assert all(math.isfinite(a) for a in res.ride["rms_body_acceleration_m_s2"].values())
        assert all(math.isfinite(p) for p in res.harvested_power_w)


def test_three_axles_identical_tracks_without_delay_is_unbounded(examples_dir):
    """A truck's three independent axle heights: no pitch line fits them, travel unbounded."""
    truck = VehicleModel(load_vehicle(examples_dir / "truck_6.toml"))
    res = random_road_response(
        truck, RoadSpec("C", 20.0, tracks="identical", wheelbase_delay=False)
    )
    assert "rms_suspension_travel_m" in res.unbounded
    res = random_road_response(truck, RoadSpec("C", 20.0, tracks="identical", wheelbase_delay=True))
    assert "rms_suspension_travel_m" not in res.unbounded


def test_coherence_model_bound_and_power_complementarity():
    x = np.geomspace(1e-3, 1e2, 4000)
    rho_exact = isotropic_coherency(x / (2 * math.pi * 1.5), 1.5)  # x = 2 pi n B
    rho_model = COHERENCE_XC**2 / (COHERENCE_XC**2 + x**2)
    assert np.abs(rho_model - rho_exact).max() < 0.034
    f_s, f_d = coherence_model(1.5, 20.0)
    s = 1j * x * 20.0 / 1.5  # omega = x V / B
    gs, gd = np.ravel(f_s(s)), np.ravel(f_d(s))
    np.testing.assert_allclose(np.abs(gs) ** 2 + np.abs(gd) ** 2, 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.abs(gs) ** 2 - np.abs(gd) ** 2, rho_model, atol=1e-12)


def test_road_spec_validation():
    with pytest.raises(ValueError, match="class"):
        RoadSpec("Z", 20.0)
    with pytest.raises(ValueError, match="speed"):
        RoadSpec("C", 0.0)
    with pytest.raises(ValueError, match="band"):
        RoadSpec("C", 20.0, band=(1.0, 0.5))
    with pytest.raises(ValueError, match="tracks"):
        RoadSpec("C", 20.0, tracks="parallel")
    assert RoadSpec("c", 5).road_class == "C"


def test_cli_json_contract(capsys):
    from regen_suspension.cli import main

    assert main(["random-road", "--road-class", "C", "--speed", "20", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in (
        "harvested_power_w",
        "harvester_dissipation_w",
        "input_power_w",
        "rms_suspension_travel_m",
        "rms_tire_load_n",
    ):
        assert len(data[key]) == 4, key
    assert data["harvested_power_total_w"] == pytest.approx(sum(data["harvested_power_w"]))
    assert set(data["rms_body_acceleration_m_s2"]) == {"heave", "roll", "pitch"}
    assert data["rms_weighted_acceleration_m_s2"] > 0.0
    assert data["input_power_w"] == [None] * 4  # c hdot^2: unbounded, never a number
    # The default road model (coherent tracks, wheelbase delay) bounds travel and tire load.
    assert data["road"]["tracks"] == "coherent" and data["road"]["wheelbase_delay"]
    assert all(isinstance(v, float) for v in data["rms_suspension_travel_m"])
    assert all(isinstance(v, float) for v in data["rms_tire_load_n"])
    assert "input_power_w" in data["unbounded"]
    assert "rms_suspension_travel_m" not in data["unbounded"]
    legacy = ["--tracks", "independent", "--no-wheelbase-delay", "--json"]
    assert main(["random-road", "--road-class", "C", "--speed", "20", *legacy]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["rms_suspension_travel_m"] == [None] * 4  # warp of independent tracks
    argv = ["random-road", "--road-class", "C", "--speed", "20", "--band", "0.011,2.83"]
    assert main([*argv, "--json", "--tracks", "coherent", "--wheelbase-delay"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert all(isinstance(p, float) for p in data["input_power_w"])
    assert data["unbounded"] == {}
    assert main(argv) == 0
    assert "total harvested" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args, message",
    [
        (["--road-class", "J", "--speed", "20"], "class"),
        (["--road-class", "C", "--speed", "0"], "speed"),
        (["--road-class", "C", "--speed", "20", "--band", "3,1"], "band"),
    ],
)
def test_cli_errors(capsys, args, message):
    from regen_suspension.cli import main

    assert main(["random-road", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_a_delay_too_long_to_represent_is_explained_in_cli_terms(capsys):
    """At 0.05 m/s the rear wheels see the road 50.8 s late, 878 periods of the fastest mode:
    the advice names what a CLI user can change, not the Python arguments phase_tol / f_max."""
    from regen_suspension.cli import main

    assert main(["random-road", "--road-class", "C", "--speed", "0.05"]) == 2
    err = capsys.readouterr().err
    assert "wheelbase delay at 0.05 m/s" in err and "a delay of 50.8 s" in err
    assert "--no-wheelbase-delay" in err and "phase_tol" not in err and "f_max" not in err


def test_a_rectifier_solved_as_a_resistor_is_a_warning(tmp_path, capsys):
    """The random-road model is linear: it says so for a vehicle with rectifiers, as the
    validity fields of simulate do, and names where the rectifier is modelled."""
    from regen_suspension.cli import main
    from regen_suspension.design.load_resistance import with_harvesters

    electrical = with_harvesters(paper_vehicle(), 60.0, 4.0, 8.0)
    units = list(electrical.units)
    units[0] = replace(units[0], harvester=replace(units[0].harvester, diode_drop=0.7))
    path = tmp_path / "rectified.toml"
    path.write_text(vehicle_to_toml(replace(electrical, units=tuple(units))))
    argv = ["random-road", "--road-class", "C", "--speed", "20", "--vehicle", str(path)]
    assert main([*argv, "--json"]) == 0
    (warning,) = json.loads(capsys.readouterr().out)["warnings"]
    assert "ignores the rectifier" in warning and "units 1:" in warning
    assert "simulate --model nonlinear" in warning
    assert main(argv) == 0
    assert "warning: the linear model ignores the rectifier" in capsys.readouterr().out
    path.write_text(vehicle_to_toml(electrical))
    assert main([*argv, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["warnings"] == []


@pytest.mark.parametrize("waviness", [2.5, 1.8])
def test_waviness_against_the_exact_power_law_in_the_frequency_domain(model, waviness):
    """Issue 20: class C, 20 m/s, independent tracks without the delay; the shaping filter's
    metrics against a direct integral of the exact law G_d(n0) (n/n0)^-w to 0.5 %."""
    spec = RoadSpec("C", 20.0, tracks="independent", waviness=waviness)
    res = random_road_response(model, spec)
    assert res.road["shaping_filter"]["max_psd_error"] <= 2e-3
    assert res.road["waviness"] == waviness
    outputs = [f"travel_rate_{i}" for i in range(1, 5)] + ["heave_acc_Wk"]
    exact = np.diag(spectral_covariance(model, spec, outputs))
    share = np.array([u.load_share for u in model.vehicle.units])
    harvested = share * np.array(model.wheel_damping) * exact[:4]
    np.testing.assert_allclose(res.harvested_power_w, harvested, rtol=5e-3)
    assert res.ride["rms_weighted_acceleration_m_s2"] == pytest.approx(
        math.sqrt(exact[4]), rel=5e-3
    )
    white = random_road_response(model, RoadSpec("C", 20.0, tracks="independent"))
    # Teeth: the waviness changes the power by far more than the tolerance.
    assert abs(res.harvested_power_total_w / white.harvested_power_total_w - 1.0) > 0.05


def test_waviness_two_is_todays_white_path(model):
    """w = 2 builds no filter: the same road model (states, matrices) as before the option."""
    spec = RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=True, waviness=2.0)
    assert spec.shaping is None
    road = road_system(model, spec)
    legacy = road_system(model, RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=True))
    for name in "ABCD":
        assert np.array_equal(getattr(road.system, name), getattr(legacy.system, name))


def test_steep_waviness_needs_a_band(model):
    with pytest.raises(ValueError, match="band"):
        RoadSpec("C", 20.0, waviness=3.5)
    spec = RoadSpec("C", 20.0, tracks="coherent", waviness=3.5, band=(0.011, 2.83))
    res = random_road_response(model, spec)
    exact = np.diag(spectral_covariance(model, spec, ["heave_acc_Wk", "travel_1"]))
    lyap = [res.ride["rms_weighted_acceleration_m_s2"], res.ride["rms_suspension_travel_m"][0]]
    np.testing.assert_allclose(np.square(lyap), exact, rtol=0.07)  # coherence model: 3 % RMS


def test_measured_table_against_its_exact_spectrum(model):
    """A smooth measured-like table (w = 2.2 with a bump): metrics vs its exact interpolant."""
    from regen_suspension.roads.shaping import RoadSpectrum

    n = np.geomspace(0.01, 10.0, 61)
    psd = 3e-4 * (n / 0.1) ** -2.2 * (1.0 + 0.5 * np.exp(-(np.log(n / 0.5) ** 2)))
    spec = RoadSpec(None, 20.0, tracks="independent", road_psd=RoadSpectrum.from_table(n, psd))
    res = random_road_response(model, spec)
    assert res.road["road_psd"]["table_rows"] == 61
    exact = np.diag(spectral_covariance(model, spec, ["travel_rate_1", "heave_acc_Wk"]))
    share = model.vehicle.units[0].load_share
    assert res.harvested_power_w[0] == pytest.approx(
        share * model.wheel_damping[0] * exact[0], rel=5e-3
    )
    assert res.ride["rms_weighted_acceleration_m_s2"] == pytest.approx(
        math.sqrt(exact[1]), rel=5e-3
    )


def _track_widths(vehicle, rear_factor: float):
    """The vehicle with the rear units' lateral positions scaled by ``rear_factor``."""
    x_max = max(u.x for u in vehicle.units)
    units = tuple(u if u.x == x_max else replace(u, y=u.y * rear_factor) for u in vehicle.units)
    return replace(vehicle, units=units)


def test_coherence_factor_of_two_lines_is_the_closed_form():
    from regen_suspension.random_road import coherence_factor

    general = coherence_factor(np.array([0.75, -0.75]), 20.0)
    f_s, f_d = coherence_model(1.5, 20.0)
    w = np.geomspace(1e-2, 1e3, 200)
    G = np.moveaxis(general(1j * w), -1, 0)
    S = G @ np.conj(np.swapaxes(G, 1, 2))
    gs, gd = np.ravel(f_s(1j * w)), np.ravel(f_d(1j * w))
    np.testing.assert_allclose(S[:, 0, 0].real, np.abs(gs) ** 2 + np.abs(gd) ** 2, atol=1e-7)
    np.testing.assert_allclose(S[:, 0, 1].real, np.abs(gs) ** 2 - np.abs(gd) ** 2, atol=1e-7)
    # All lines are one at zero frequency (the random-walk height pattern stays exact).
    dc = general.dcgain()
    np.testing.assert_allclose(dc[0], dc[1], rtol=1e-12)


def test_coherent_tracks_of_different_widths(model):
    """Issue 21: every pair of units at its own lateral separation. A car whose rear track is
    2 % narrower runs by default, agrees with the exact isotropic cross-spectra to the
    coherence model's bound, and approaches the two-line numbers as the widths meet."""
    spec = RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=True)
    paper = random_road_response(model, spec)
    narrow = VehicleModel(_track_widths(paper_vehicle(), 0.98))
    res = random_road_response(narrow, spec)
    assert res.unbounded.keys() == paper.unbounded.keys()
    outputs = ["heave_acc", "roll_acc", "pitch_acc", "heave_acc_Wk"]
    outputs += [f"{b}_{i}" for b in ("travel", "tire_load", "travel_rate") for i in (1, 3)]
    cov = output_covariance(
        vehicle_state_space(narrow, coordinates="quasi_static"), road_system(narrow, spec)
    )
    exact = np.sqrt(np.diag(spectral_covariance(narrow, spec, outputs)))
    np.testing.assert_allclose(np.sqrt([cov.variance(o) for o in outputs]), exact, rtol=0.03)
    close = random_road_response(VehicleModel(_track_widths(paper_vehicle(), 1 - 1e-4)), spec)
    np.testing.assert_allclose(close.harvested_power_w, paper.harvested_power_w, rtol=1e-5)
    np.testing.assert_allclose(
        close.ride["rms_suspension_travel_m"], paper.ride["rms_suspension_travel_m"], rtol=1e-4
    )
