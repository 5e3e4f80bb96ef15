"""Road inputs: closed forms, paper delays, CSV, ISO 8608 spectra and coherence (Welch)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, linalg, signal, special

from regen_suspension.roads import profiles as roads

# Paper layout (Sec. 4.1): units 1 FR, 2 FL, 3 RR, 4 RL; a = 1.016 m, b = 1.524 m, d = 1.5 m.
A, B, D = 1.016, 1.524, 1.5
X = np.array([A, A, -B, -B])
Y = np.array([-D / 2, D / 2, -D / 2, D / 2])


def _central_difference(f, s, ds=1e-6):
    return (f(s + ds) - f(s - ds)) / (2 * ds)


# ---------------------------------------------------------------- deterministic profiles


def test_sinusoid_values_and_slope():
    p = roads.Sinusoid(height=0.2, wavenumber=1.7)
    s = np.linspace(-5.0, 5.0, 41)
    np.testing.assert_allclose(p.height(s), 0.2 * np.sin(1.7 * s), rtol=0, atol=1e-15)
    np.testing.assert_allclose(p.slope(s), _central_difference(p.height, s), atol=1e-8)
    assert p.height(np.pi / (2 * 1.7)) == pytest.approx(0.2)


def test_half_sine_bump_values_slope_and_support():
    p = roads.HalfSineBump(height=0.2, wavenumber=2.0)
    x0 = np.pi / 2.0
    assert p.length == pytest.approx(x0)
    s = np.array([-1.0, -1e-9, 0.0, x0 / 2, x0, x0 + 1e-9, 10.0])
    np.testing.assert_allclose(p.height(s), [0, 0, 0, 0.2, 0.2 * np.sin(np.pi), 0, 0], atol=1e-15)
    inner = np.linspace(0.01, x0 - 0.01, 25)
    np.testing.assert_allclose(p.slope(inner), _central_difference(p.height, inner), atol=1e-8)
    np.testing.assert_array_equal(p.slope(np.array([-0.5, x0 + 0.5])), [0.0, 0.0])


def test_half_sine_bump_concave_is_negated_and_length_is_honoured():
    s = np.linspace(-1, 5, 61)
    convex = roads.HalfSineBump(0.1, 1.0, length=2.0)
    concave = roads.HalfSineBump(0.1, 1.0, length=2.0, concave=True)
    np.testing.assert_array_equal(concave.height(s), -convex.height(s))
    np.testing.assert_array_equal(concave.slope(s), -convex.slope(s))
    assert concave.height(1.0) < 0 and convex.height(2.5) == 0.0


def test_flat_is_zero_with_input_shape():
    s = np.zeros((3, 4))
    assert roads.Flat().height(s).shape == (3, 4) and not roads.Flat().slope(s).any()


@pytest.mark.parametrize(
    "make",
    [
        lambda: roads.Sinusoid(wavenumber=0.0),
        lambda: roads.Sinusoid(height=math.inf),
        lambda: roads.HalfSineBump(length=-1.0),
        lambda: roads.HalfSineBump(wavenumber=-2.0),
    ],
)
def test_profile_parameter_errors(make):
    with pytest.raises(ValueError):
        make()


# ---------------------------------------------------------------- sampled profiles and CSV


def test_sampled_profile_interpolates_and_is_zero_outside():
    p = roads.SampledProfile([0.0, 1.0, 3.0], [0.0, 0.2, -0.2])
    s = np.array([-0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 3.5])
    np.testing.assert_allclose(p.height(s), [0, 0, 0.1, 0.2, 0.0, -0.2, 0])
    np.testing.assert_allclose(p.slope(s), [0, 0.2, 0.2, -0.2, -0.2, -0.2, 0])


def test_periodic_sampled_profile_wraps():
    p = roads.SampledProfile([0.0, 1.0, 2.0], [0.0, 0.3, 0.0], periodic=True)
    s = np.array([0.5, 1.5])
    for shift in (-4.0, 2.0, 10.0):
        np.testing.assert_allclose(p.height(s + shift), p.height(s), atol=1e-15)
        np.testing.assert_allclose(p.slope(s + shift), p.slope(s))
    with pytest.raises(ValueError, match="height\\[-1\\] == height\\[0\\]"):
        roads.SampledProfile([0.0, 1.0], [0.0, 0.1], periodic=True)


@pytest.mark.parametrize(
    ("distance", "height", "message"),
    [
        ([0.0, 1.0, 1.0], [0, 0, 0], "strictly increasing"),
        ([0.0, 2.0, 1.0], [0, 0, 0], "strictly increasing"),
        ([0.0, np.nan], [0, 0], "finite"),
        ([0.0, 1.0], [0, np.inf], "finite"),
        ([0.0], [0.0], "at least 2"),
        ([0.0, 1.0], [0.0], "equal length"),
    ],
)
def test_sampled_profile_validation(distance, height, message):
    with pytest.raises(ValueError, match=message):
        roads.SampledProfile(distance, height)


def test_csv_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(3)
    original = roads.SampledProfile(np.cumsum(rng.uniform(0.01, 1.0, 50)), rng.normal(0, 0.01, 50))
    path = tmp_path / "road.csv"
    original.to_csv(path)
    assert path.read_text().splitlines()[0] == "distance_m,height_m"
    back = roads.SampledProfile.from_csv(path)
    np.testing.assert_array_equal(back.distance, original.distance)
    np.testing.assert_array_equal(back.height_samples, original.height_samples)


def test_csv_tolerates_spaces_and_blank_lines(tmp_path):
    path = tmp_path / "road.csv"
    path.write_text(" distance_m , height_m\n0, 0\n\n1.5 ,0.25\n")
    p = roads.SampledProfile.from_csv(path)
    assert p.height(0.75) == pytest.approx(0.125)


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("", 1, "expected header"),
        ("s,h\n0,0\n1,0\n", 1, "expected header"),
        ("distance_m,height_m\n0,0\n1,abc\n", 3, "not a number"),
        ("distance_m,height_m\n0,0\n1,0,7\n", 3, "expected 2 fields"),
        ("distance_m,height_m\n0,0\n1,nan\n", 3, "finite"),
        ("distance_m,height_m\n0,0\n2,0\n1,0\n", 4, "does not exceed"),
        ("distance_m,height_m\n0,__import__('os')\n", 2, "not a number"),
    ],
)
def test_bad_csv_names_file_and_line(tmp_path, text, line, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as err:
        roads.SampledProfile.from_csv(path)
    assert f"{path}, line {line}" in str(err.value)


def test_csv_with_one_sample_is_rejected(tmp_path):
    path = tmp_path / "short.csv"
    path.write_text("distance_m,height_m\n0,0\n")
    with pytest.raises(ValueError, match="at least 2 samples"):
        roads.SampledProfile.from_csv(path)


# ---------------------------------------------------------------- per-unit inputs


def test_unit_delays_paper_layout():
    np.testing.assert_allclose(roads.unit_delays(X, 20.0), [0, 0, (A + B) / 20, (A + B) / 20])
    with pytest.raises(ValueError, match="speed"):
        roads.unit_delays(X, 0.0)
    with pytest.raises(ValueError, match="x_positions"):
        roads.unit_delays([], 10.0)


@pytest.mark.parametrize("speed", [30.0, 50.0, 70.0])
def test_bump_on_units_1_and_3_meets_rear_after_wheelbase(speed):
    """Paper Figs. 12-15: ramp on units 1 and 3, rear lag (a+b)/V, end at (a+b+x0)/V."""
    bump = roads.HalfSineBump(height=0.2)
    x0 = bump.length
    road = roads.pattern_road_input(X, Y, speed, bump, which=[1, 3])
    lag = (A + B) / speed
    eps = 1e-9
    t = np.array([-eps, eps, x0 / speed - eps, x0 / speed + eps])
    h = road.heights(t + lag)[2]  # unit 3 (rear right) around its own window
    assert h[0] == 0.0 and h[1] > 0.0 and h[2] >= 0.0 and h[3] == 0.0
    inside = np.linspace(lag, lag + x0 / speed, 50)
    np.testing.assert_allclose(
        road.heights(inside)[2], 0.2 * np.sin(speed * inside - (A + B)), atol=1e-12
    )
    np.testing.assert_allclose(
        road.heights(inside - lag)[0], 0.2 * np.sin(speed * (inside - lag)), atol=1e-12
    )
    tt = np.linspace(-0.1, 1.5, 3001)
    heights = road.heights(tt)
    assert not heights[[1, 3]].any()  # units 2 and 4 are not hit
    front_on, rear_on = tt[heights[0] > 0], tt[heights[2] > 0]
    assert front_on.min() >= 0 and front_on.max() <= x0 / speed
    assert rear_on.min() >= lag and rear_on.max() <= lag + x0 / speed


def test_rates_are_time_derivatives_of_heights():
    road = roads.pattern_road_input(X, Y, 25.0, roads.Sinusoid(0.05, 1.3), which="right")
    t = np.linspace(0.0, 2.0, 101)
    dt = 1e-7
    fd = (road.heights(t + dt) - road.heights(t - dt)) / (2 * dt)
    np.testing.assert_allclose(road.rates(t), fd, atol=1e-6)
    assert road.heights(t).shape == (4, 101) and road.heights(0.3).shape == (4, 1)


def test_harmonic_phasors_match_the_time_domain_sinusoid():
    beta, speed = 1.0, 17.0
    units = roads.hit_units(Y, "right")
    phasors = roads.harmonic_road_phasors(X, units, beta)
    road = roads.pattern_road_input(X, Y, speed, roads.Sinusoid(1.0, beta), which="right")
    t = np.linspace(0.0, 3.0, 200)
    expected = np.imag(phasors[:, None] * np.exp(1j * beta * speed * t)[None, :])
    np.testing.assert_allclose(road.heights(t), expected, atol=1e-12)
    # Paper Eq. 39: rear wheels lag the front ones by the phase beta (a + b).
    assert np.angle(phasors[0] / phasors[2]) == pytest.approx(beta * (A + B))
    assert phasors[1] == 0 and phasors[3] == 0


def test_hit_unit_patterns_and_errors():
    assert roads.hit_units(Y, "all") == (1, 2, 3, 4)
    assert roads.hit_units(Y, "right") == (1, 3)
    assert roads.hit_units(Y, "left") == (2, 4)
    assert roads.hit_units(Y, [3, 1]) == (1, 3)
    for bad, message in [
        ([0], "out of range"),
        ([5], "out of range"),
        ([1, 1], "twice"),
        ([True], "integers"),
        ([1.0], "integers"),
        ("front", "which must be"),
    ]:
        with pytest.raises(ValueError, match=message):
            roads.hit_units(Y, bad)
    with pytest.raises(ValueError, match="out of range"):
        roads.harmonic_road_phasors(X, [7], 1.0)


def test_road_input_validation():
    with pytest.raises(ValueError, match="2 profiles but 3 delays"):
        roads.RoadInput([roads.Flat(), roads.Flat()], [0, 0, 0], 10.0)
    with pytest.raises(TypeError, match="not a road profile"):
        roads.RoadInput([roads.Flat(), 3.0], [0, 0], 10.0)
    with pytest.raises(ValueError, match="speed"):
        roads.road_input(X, -1.0, [roads.Flat()] * 4)
    with pytest.raises(ValueError, match="4 x positions but 3"):
        roads.pattern_road_input(X, Y[:3], 10.0, roads.Flat())


def test_track_road_input_assigns_left_and_right():
    left, right = roads.Sinusoid(0.1, 1.0), roads.Sinusoid(0.2, 2.0)
    road = roads.track_road_input(X, Y, 10.0, left, right)
    assert road.profiles == (right, left, right, left)
    with pytest.raises(ValueError, match="y = 0"):
        roads.track_road_input(X, [0.0, 1, -1, 1], 10.0, left, right)


# ---------------------------------------------------------------- ISO 8608


def test_iso8608_class_table():
    """Geometric means, 1e-6 m^3 (ISO 8608 Table; not the class upper limits)."""
    expected = dict(zip("ABCDEFGH", [16, 64, 256, 1024, 4096, 16384, 65536, 262144], strict=True))
    assert roads.ISO8608_CLASSES == pytest.approx({k: v * 1e-6 for k, v in expected.items()})
    assert roads.iso8608_psd(0.1, "C") == pytest.approx(256e-6)
    assert roads.iso8608_psd(1.0, "c") == pytest.approx(2.56e-6)
    with pytest.raises(ValueError, match="class"):
        roads.iso8608_psd(0.1, "Z")
    with pytest.raises(ValueError, match="> 0"):
        roads.iso8608_psd([0.0, 0.1], "A")


# Welch with a Hann window and 50 % overlap: each bin is chi^2 with nu ~ 1.89 K degrees of
# freedom for K segments (Welch 1967; Percival & Walden 1993, Sec. 6.17), relative variance
# 2/nu, for a Gaussian process. Periodogram bins j apart are correlated by |rho_j|^2 with
# rho_1 = 2/3, rho_2 = 1/6 for Hann, so a mean over M bins has variance (2/nu)(1 + 2(4/9 + 1/36))
# / M. The random-phase synthesis scatters less than a Gaussian process, so this is an upper bound.
_HANN_BIN_CORRELATION = 1.0 + 2.0 * (4.0 / 9.0 + 1.0 / 36.0)


def _welch_segments(n_samples, nperseg):
    return (n_samples - nperseg) // (nperseg // 2) + 1


def _band_mean_sigma(relative_variance_per_bin, n_bins):
    return math.sqrt(relative_variance_per_bin * _HANN_BIN_CORRELATION / n_bins)


@pytest.mark.parametrize(("road_class", "seed"), [("A", 1), ("C", 2), ("E", 3), ("H", 4)])
def test_iso8608_profile_welch_psd_matches_class(road_class, seed):
    dx, nperseg = 0.05, 2048
    profile = roads.iso8608_profile(road_class, 2000.0, dx=dx, seed=seed)
    h = profile.height_samples[:-1]  # one period (the last sample closes it)
    n, psd = signal.welch(h, fs=1 / dx, nperseg=nperseg)
    rel_var = 2.0 / (1.89 * _welch_segments(h.size, nperseg))
    # Octaves inside the band, clear of the band edges and of the lowest (leaky) Welch bins.
    for lo in (0.0625, 0.125, 0.25, 0.5, 1.0):
        m = (n >= lo) & (n < 2 * lo)
        ratio = np.mean(psd[m] / roads.iso8608_psd(n[m], road_class))
        assert ratio == pytest.approx(1.0, abs=4 * _band_mean_sigma(rel_var, m.sum())), lo
    m = (n >= 0.0625) & (n < 2.0)  # all of them at once: the tightest bound on the level
    ratio = np.mean(psd[m] / roads.iso8608_psd(n[m], road_class))
    assert ratio == pytest.approx(1.0, abs=4 * _band_mean_sigma(rel_var, m.sum()))
    above = n > 3.5  # outside the band: only leakage, orders of magnitude down
    assert psd[above].max() < 1e-3 * roads.iso8608_psd(2.83, road_class)


def test_iso8608_profile_scales_with_class_and_is_reproducible():
    c = roads.iso8608_profile("C", 300.0, seed=7)
    for road_class, factor in [("A", 1 / 16), ("D", 4.0), ("H", 1024.0)]:
        other = roads.iso8608_profile(road_class, 300.0, seed=7)
        np.testing.assert_allclose(other.height_samples, math.sqrt(factor) * c.height_samples)
    again = roads.iso8608_profile("C", 300.0, seed=np.random.default_rng(7))
    np.testing.assert_array_equal(again.height_samples, c.height_samples)
    assert not np.allclose(
        roads.iso8608_profile("C", 300.0, seed=8).height_samples, c.height_samples
    )


def test_iso8608_profile_grid_and_periodicity():
    p = roads.iso8608_profile("B", 250.0, dx=0.1)
    assert p.periodic and p.period >= 250.0
    np.testing.assert_allclose(np.diff(p.distance), 0.1)
    assert abs(p.height_samples[:-1].mean()) < 1e-15  # no DC bin in the band
    s = np.array([-3.3, 0.0, 17.25])  # continuous across the period, defined for s < 0
    np.testing.assert_allclose(p.height(s + p.period), p.height(s), atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dx": 0.2}, "Nyquist"),
        ({"band": (0.5, 0.1)}, "band"),
        ({"length": 50.0}, "length >="),
        ({"length": -1.0}, "length"),
    ],
)
def test_iso8608_profile_argument_errors(kwargs, message):
    args = {"length": 200.0, **kwargs}
    with pytest.raises(ValueError, match=message):
        roads.iso8608_profile("C", args.pop("length"), **args)


def test_isotropic_coherency_matches_quadrature_of_the_isotropic_surface():
    """Cross-/auto-spectrum of two tracks on a 2-D spectrum ~ |k|^-(w+1), by direct quadrature."""
    width = 1.5
    for w in (2.0, 2.6):
        for n in (0.01, 0.05, 0.1, 0.3):
            k1 = 2 * np.pi * n

            def spectrum(k2, k1=k1, w=w):
                return (k1**2 + k2**2) ** (-(w + 1) / 2)

            auto = integrate.quad(spectrum, 0, np.inf)[0]
            cross = integrate.quad(spectrum, 0, np.inf, weight="cos", wvar=width)[0]
            rho = roads.isotropic_coherency(n, width, waviness=w)
            assert rho == pytest.approx(cross / auto, rel=1e-6), (w, n)
    x = np.array([0.5, 2.0])
    np.testing.assert_allclose(
        roads.isotropic_coherency(x / (2 * np.pi), 1.0), x * special.k1(x), rtol=1e-12
    )
    assert roads.isotropic_coherency(0.0, 1.5) == 1.0
    assert roads.isotropic_coherency(1e3, 1.5) == 0.0


def _track_spectra(coherence, seed, length=4000.0, dx=0.1, nperseg=1024):
    left, right = roads.iso8608_tracks(
        "C", length, track_width=D, tracks=coherence, dx=dx, seed=seed
    )
    hl, hr = left.height_samples[:-1], right.height_samples[:-1]
    n, msc = signal.coherence(hl, hr, fs=1 / dx, nperseg=nperseg)
    _, pxy = signal.csd(hl, hr, fs=1 / dx, nperseg=nperseg)
    _, pxx = signal.welch(hl, fs=1 / dx, nperseg=nperseg)
    _, pyy = signal.welch(hr, fs=1 / dx, nperseg=nperseg)
    return n, msc, pxy.real / np.sqrt(pxx * pyy), pyy, _welch_segments(hl.size, nperseg)


def test_coherent_tracks_match_the_isotropic_model():
    n, msc, coherency, pyy, k = _track_spectra("coherent", seed=11)
    # Band means of the magnitude-squared coherence. Estimator: variance per bin
    # 2 g (1 - g)^2 / nu and upward bias (1 - g)^2 / K (Carter, Knapp & Nuttall 1973), plus
    # resolution bias from the steep n^-2 spectrum; allow 4 sigma + 2/K.
    for lo, hi in [(0.02, 0.06), (0.06, 0.12), (0.12, 0.25)]:
        m = (n >= lo) & (n < hi)
        model = roads.isotropic_coherency(n[m], D) ** 2
        g = model.mean()
        sigma = math.sqrt(2 * g * (1 - g) ** 2 / (1.89 * k) * _HANN_BIN_CORRELATION / m.sum())
        assert msc[m].mean() == pytest.approx(g, abs=4 * sigma + 2 / k), (lo, hi)
    # The coherent part is in phase (rho > 0), and the right track keeps the ISO spectrum.
    m = (n >= 0.02) & (n < 0.12)
    rho = roads.isotropic_coherency(n[m], D)
    assert coherency[m].mean() == pytest.approx(rho.mean(), abs=0.05)
    m = (n >= 0.125) & (n < 2.0)
    rel_sigma = _band_mean_sigma(2.0 / (1.89 * k), m.sum())
    assert np.mean(pyy[m] / roads.iso8608_psd(n[m], "C")) == pytest.approx(1.0, abs=4 * rel_sigma)


def test_identical_and_independent_tracks():
    n, msc, _, _, k = _track_spectra("identical", seed=5)
    band = (n > 0.012) & (n < 2.8)
    assert msc[band].min() > 1 - 1e-9
    n, msc, coherency, _, k = _track_spectra("independent", seed=5)
    # Independent tracks: the estimate is biased to ~1/K only.
    assert msc[band].mean() < 2.0 / k
    assert abs(coherency[band].mean()) < 4 / math.sqrt(k * band.sum() / _HANN_BIN_CORRELATION)
    left, _ = roads.iso8608_tracks("C", 4000.0, track_width=D, dx=0.1, seed=5)
    np.testing.assert_array_equal(
        left.height_samples, roads.iso8608_profile("C", 4000.0, dx=0.1, seed=5).height_samples
    )
    with pytest.raises(ValueError, match="tracks must be"):
        roads.iso8608_tracks("C", 200.0, track_width=D, tracks="partial")
    with pytest.raises(ValueError, match="track_width"):
        roads.iso8608_tracks("C", 200.0, track_width=0.0)


# ---------------------------------------------------------------- road velocity intensity


def test_road_velocity_intensity_conventions_against_lyapunov_and_quadrature():
    """A first-order filter y' = -a y + dh/dt driven by the ISO road: the Lyapunov variance with
    q = two_sided_hz equals the integral of the ideal temporal PSD G_d(f/V)/V times |H(f)|^2."""
    speed, a = 20.0, 3.0
    level = roads.road_velocity_intensity("D", speed)
    assert level.one_sided_hz == pytest.approx((2 * np.pi * 0.1) ** 2 * 1024e-6 * speed)
    assert level.two_sided_hz == pytest.approx(level.one_sided_hz / 2)
    assert level.two_sided_rad == pytest.approx(level.two_sided_hz / (2 * np.pi))
    p = linalg.solve_continuous_lyapunov(np.array([[-a]]), -np.array([[level.two_sided_hz]]))

    def filtered_displacement_psd(f):
        omega = 2 * np.pi * f
        return roads.iso8608_psd(f / speed, "D") / speed * omega**2 / (omega**2 + a**2)

    variance = integrate.quad(filtered_displacement_psd, 0, 1, limit=200)[0]
    variance += integrate.quad(filtered_displacement_psd, 1, np.inf, limit=200)[0]
    assert p[0, 0] == pytest.approx(variance, rel=1e-6)
    rad_variance = 2 * integrate.quad(lambda w: level.two_sided_rad / (w**2 + a**2), 0, np.inf)[0]
    assert rad_variance == pytest.approx(variance, rel=1e-6)
    with pytest.raises(ValueError, match="speed"):
        roads.road_velocity_intensity("D", 0.0)


def test_generated_road_velocity_variance_matches_intensity():
    """dh/dt of a generated profile seen at V: variance = one_sided_hz * V * (n2 - n1)."""
    speed, dx, band = 15.0, 0.01, (0.02, 2.0)
    profile = roads.iso8608_profile("C", 200.0, dx=dx, band=band, seed=9)
    road = roads.road_input([0.0], speed, [profile])
    t = (np.arange(profile.distance.size - 1) + 0.5) * dx / speed  # one segment each
    rates = road.rates(t)[0]
    expected = roads.road_velocity_intensity("C", speed).one_sided_hz * speed * (band[1] - band[0])
    assert np.mean(rates**2) == pytest.approx(expected, rel=0.01)


def test_iso8608_lines_every_pair_at_its_own_separation():
    """Lines at any lateral positions: each line has the class's spectrum, and the mean
    square difference of two lines is sum a_k^2 (1 - rho(n_k, |y_i - y_j|)) per pair."""
    y = np.array([0.8, 0.78, -0.78, -0.8, 0.0])
    band, dx, length = (0.05, 2.0), 0.05, 4000.0
    lines = roads.iso8608_lines("C", length, y, dx=dx, band=band, seed=3)
    reference = roads.iso8608_profile("C", length, dx=dx, band=band, seed=3)
    h = np.array([p.height_samples[:-1] for p in lines])
    n = np.fft.rfftfreq(h.shape[1], dx)
    inside = (n >= band[0]) & (n <= band[1])
    a2 = 2.0 * roads.iso8608_psd(n[inside], "C") / (h.shape[1] * dx)  # a_k^2
    for i in range(y.size):
        assert np.mean(h[i] ** 2) == pytest.approx(np.mean(reference.height_samples**2), rel=0.1)
        for j in range(i + 1, y.size):
            rho = roads.isotropic_coherency(n[inside], abs(y[i] - y[j]))
            expected = np.sum(a2 * (1.0 - rho))
            assert np.mean((h[i] - h[j]) ** 2) == pytest.approx(expected, rel=0.15), (i, j)
    same = roads.iso8608_lines("C", length, y, dx=dx, band=band, seed=3, tracks="identical")
    assert all(np.array_equal(p.height_samples, same[0].height_samples) for p in same)
