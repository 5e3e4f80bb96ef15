"""ISO 2631-1 weightings against the standards' printed values, and the state-space realisation.

Reference values (transcribed from public copies, cross-checked; see the report in the commit):
- ISO 2631-1:1997 Table 3 (Wk, Wd, We) and Table 4 (Wc, Wf): factors x1000 at the one-third-
  octave bands. The printed factors match the formulas to within their last printed digit at the
  NOMINAL band centres (0.125, 0.16, ..., 80, 160 Hz); at the exact centres 10^(n/10) they miss
  by up to 2.5 %, so the nominal frequencies are the table's convention.
- ISO 8041-1:2017 Annex B design-goal factors and ISO 8041 reference-frequency factors (4
  significant figures), which are stated at the exact frequencies 10^(n/10) and 100 rad/s.
Tolerances are set by the printed digits, not by our code: half a unit in the last digit for the
4-figure ISO 8041 values (pure rounding), one unit for the ISO 2631-1 tables, whose Wk column runs
up to 1.4 half-units (0.1 %) high at 1.25 and 16 Hz (the standard's own arithmetic). One unit is
<= 0.2 % for the 3-figure entries, far below what a wrong corner frequency, Q or gain gives.
"""

import math

import control as ct
import numpy as np
import pytest

from regen_suspension.numerics.comfort import (
    WEIGHTINGS,
    comfort_reaction,
    iso2631_weighting,
    weighting_gain,
)

NOMINAL_HZ = (
    "0.1 0.125 0.16 0.2 0.25 0.315 0.4 0.5 0.63 0.8 1 1.25 1.6 2 2.5 3.15 4 5 6.3 8 10 12.5 16 "
    "20 25 31.5 40 50 63 80 100 125 160 200 250 315 400"
).split()

# Factors x1000 as printed, band by band from 0.1 Hz; kept as strings to know their rounding.
TABLE_X1000 = {
    "Wk": "31.2 48.6 79.0 121 182 263 352 418 459 477 482 484 494 531 631 804 967 1039 1054 "
    "1036 988 902 768 636 513 405 314 246 186 132 88.7 54.0 28.5 15.2 7.90 3.98 1.95",
    "Wd": "62.4 97.3 158 243 365 530 713 853 944 992 1011 1008 968 890 776 642 512 409 323 253 "
    "212 161 125 100 80.0 63.2 49.4 38.8 29.5 21.1 14.1 8.63 4.55 2.43 1.26 0.64 0.31",
    "We": "62.5 97.5 159 245 368 536 723 862 939 941 880 772 632 512 409 323 253 202 160 125 "
    "100 80.1 62.5 50.0 39.9 31.6 24.7 19.4 14.8 10.5",
    "Wc": "62.4 97.2 158 243 364 527 708 843 929 972 991 1000 1007 1012 1017 1022 1024 1013 974 "
    "891 776 647 512 409 325 256 199 156 118 84.4",
}
# Wd at 10 Hz is printed as 212 in every copy, between 253 (8 Hz) and 161 (12.5 Hz); the
# formula and ISO 8041's 0.1261 at 15.9 Hz give 0.2017 there, so it is a misprint (202).
MISPRINTS = {("Wd", "10")}

WF_NOMINAL_HZ = (
    "0.02 0.025 0.0315 0.04 0.05 0.063 0.08 0.1 0.125 0.16 0.2 0.25 0.315 0.4 0.5 0.63 0.8 1 "
    "1.25 1.6 2 2.5 3.15 4"
).split()
WF_X1000 = (
    "24.2 37.7 59.7 97.1 157 267 461 695 895 1006 992 854 619 384 224 116 53.0 23.5 9.98 3.77 "
    "1.55 0.64 0.25 0.097"
)


def last_digit(printed: str) -> float:
    """One unit in the last printed digit, e.g. '88.7' -> 0.1, '1039' -> 1, '0.1263' -> 1e-4."""
    return 10.0 ** -len(printed.partition(".")[2])


def table_cases():
    for name, row in TABLE_X1000.items():
        for f, value in zip(NOMINAL_HZ, row.split(), strict=False):
            if (name, f) not in MISPRINTS:
                yield name, f, value
    for f, value in zip(WF_NOMINAL_HZ, WF_X1000.split(), strict=True):
        yield "Wf", f, value


def test_table_rows_are_complete():
    # Guards the transcription: Wk and Wd run 0.1-400 Hz (37 bands), We and Wc 0.1-80 Hz.
    lengths = {name: len(row.split()) for name, row in TABLE_X1000.items()}
    assert lengths == {"Wk": 37, "Wd": 37, "We": 30, "Wc": 30}
    assert len(WF_X1000.split()) == len(WF_NOMINAL_HZ)


@pytest.mark.parametrize(("name", "f", "printed"), list(table_cases()))
def test_iso2631_table_values_at_nominal_band_centres(name, f, printed):
    computed = 1000.0 * weighting_gain(name, float(f))
    assert abs(computed - float(printed)) <= last_digit(printed)


# (weighting, frequency in Hz, printed factor): ISO 8041-1:2017 Annex B at 10^(n/10) Hz and the
# ISO 8041 reference-frequency factors at 100 rad/s.
REF_100_RAD_S = 100.0 / (2 * math.pi)
ISO8041_VALUES = [
    ("Wk", 10 ** (8 / 10), "1.054"),
    ("Wd", 1.0, "1.011"),
    ("We", 10 ** (9 / 10), "0.1263"),
    ("Wf", 10 ** (-8 / 10), "1.004"),
    ("Wf", 0.1, "0.6951"),
    ("Wj", 10 ** (8 / 10), "0.947"),
    ("Wj", 10 ** (9 / 10), "1.016"),
    ("Wd", REF_100_RAD_S, "0.1261"),
    ("We", REF_100_RAD_S, "0.06287"),
    ("Wc", REF_100_RAD_S, "0.5145"),
    ("Wj", REF_100_RAD_S, "1.019"),
]


@pytest.mark.parametrize(("name", "f_hz", "printed"), ISO8041_VALUES)
def test_iso8041_values_at_exact_frequencies(name, f_hz, printed):
    rounding = 0.5 * last_digit(printed)
    assert abs(weighting_gain(name, f_hz) - float(printed)) <= rounding * (1 + 1e-9)


def test_weighting_gain_is_vectorised_and_zero_at_dc():
    f = np.array([[0.0, 1.0], [6.3, 1000.0]])
    g = weighting_gain("Wk", f)
    assert g.shape == f.shape
    assert g[0, 0] == 0.0  # band-limiting high-pass: double zero at s = 0
    assert g[1, 1] < 1e-2  # low-pass beyond 100 Hz


@pytest.mark.parametrize("bad", [-1.0, np.nan, np.inf])
def test_weighting_gain_rejects_bad_frequencies(bad):
    with pytest.raises(ValueError, match="frequencies"):
        weighting_gain("Wk", [1.0, bad])


def test_unknown_weighting_name():
    for call in (iso2631_weighting, lambda n: weighting_gain(n, 1.0)):
        with pytest.raises(ValueError, match="Wk"):
            call("Wz")


ORDERS = {"Wk": 8, "Wd": 6, "We": 6, "Wc": 6, "Wj": 6, "Wf": 8}


@pytest.mark.parametrize("name", WEIGHTINGS)
def test_state_space_realisation(name):
    sys = iso2631_weighting(name)
    assert isinstance(sys, ct.StateSpace)
    assert sys.name == name
    assert sys.input_labels == ["a"] and sys.output_labels == ["a_w"]
    assert sys.nstates == ORDERS[name]
    assert np.all(sys.poles().real < 0)

    # Minimal: full-rank controllability and observability, so nothing cancels.
    wc, wo = ct.gram(sys, "c"), ct.gram(sys, "o")
    hsv = np.sqrt(np.linalg.eigvals(wc @ wo).real)
    assert hsv.min() > 1e-6 * hsv.max()
    # Balanced: both Gramians equal one diagonal matrix.
    scale = np.abs(wc).max()
    assert np.allclose(wc, wo, rtol=0, atol=1e-9 * scale)
    assert np.allclose(wc, np.diag(np.diag(wc)), rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("name", WEIGHTINGS)
def test_state_space_matches_weighting_gain(name):
    f = np.logspace(-2, 3, 400)
    response = ct.frequency_response(iso2631_weighting(name), 2 * np.pi * f)
    np.testing.assert_allclose(response.magnitude, weighting_gain(name, f), rtol=1e-7)


def test_wk_steady_state_in_time_domain():
    # A 4 Hz sine through the realisation settles to the tabulated Wk amplitude (0.967 at 4 Hz).
    t = np.linspace(0.0, 20.0, 20001)
    out = ct.forced_response(iso2631_weighting("Wk"), t, np.sin(2 * np.pi * 4.0 * t))
    assert np.max(np.abs(out.outputs[t > 15.0])) == pytest.approx(0.967, abs=2e-3)


@pytest.mark.parametrize(
    ("a_w", "expected"),
    [
        (0.0, "not uncomfortable"),
        (0.3149, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.55, "a little uncomfortable / fairly uncomfortable"),
        (0.63, "a little uncomfortable / fairly uncomfortable"),
        (0.7, "fairly uncomfortable"),
        (0.9, "fairly uncomfortable / uncomfortable"),
        (1.1, "uncomfortable"),
        (1.3, "uncomfortable / very uncomfortable"),
        (2.0, "very uncomfortable"),
        (2.2, "very uncomfortable / extremely uncomfortable"),
        (3.0, "extremely uncomfortable"),
    ],
)
def test_comfort_reaction_annex_c(a_w, expected):
    assert comfort_reaction(a_w) == expected


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_comfort_reaction_rejects_bad_values(bad):
    with pytest.raises(ValueError, match="a_w_rms"):
        comfort_reaction(bad)
