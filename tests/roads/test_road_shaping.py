"""Road spectra of any waviness or a measured table, and their rational shaping filters."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from regen_suspension.errors import InputError
from regen_suspension.roads.profiles import ISO8608_CLASSES, iso8608_psd
from regen_suspension.roads.shaping import (
    FIT_RTOL,
    PSD_COLUMNS,
    RoadSpectrum,
    shaping_filter,
)

BAND = (0.01 / 20.0, 100.0 / 20.0)  # the default fit band at 20 m/s [cycles/m]


@pytest.mark.parametrize("waviness", [1.05, 1.5, 1.8, 2.5, 3.0, 3.5, 4.0])
def test_power_law_filter_follows_the_law_within_the_bound(waviness):
    spectrum = RoadSpectrum.power_law("C", waviness)
    np.testing.assert_allclose(
        spectrum.psd([0.05, 0.1, 1.0]), iso8608_psd([0.05, 0.1, 1.0], "C", waviness=waviness)
    )
    filt = shaping_filter(spectrum, BAND)
    assert filt.max_error <= FIT_RTOL
    # Independently of the fit's own check: scipy's frequency response of the realisation.
    n = np.geomspace(*BAND, 777)
    A, B, C, D = filt.state_space(speed=20.0)
    _, h = signal.freqresp(signal.StateSpace(A, B, C, D), 2 * math.pi * 20.0 * n)
    target = (n / 0.1) ** (2.0 - waviness)
    assert np.max(np.abs(np.abs(h) ** 2 / target - 1.0)) <= FIT_RTOL * 1.01
    assert np.all(np.linalg.eigvals(A).real < 0.0)  # stable
    zeros = np.linalg.eigvals(A - B @ C / D[0, 0])
    assert np.all(zeros.real < 0.0)  # minimum phase


def test_white_velocity_has_no_filter_and_bad_waviness_is_refused():
    assert RoadSpectrum.power_law("c").white_velocity
    with pytest.raises(InputError, match="no shaping filter"):
        shaping_filter(RoadSpectrum.power_law("C"), BAND)
    for w in (1.0, 4.5, math.nan):
        with pytest.raises(InputError, match="waviness"):
            RoadSpectrum.power_law("C", w)


def test_table_interpolates_in_log_log_and_extends_by_its_own_slope(tmp_path):
    n = np.geomspace(0.02, 2.0, 21)
    psd = ISO8608_CLASSES["D"] * (n / 0.1) ** -2.3
    table = RoadSpectrum.from_table(n, psd, "test")
    assert table.waviness == pytest.approx(2.3, rel=1e-9)
    assert table.roughness_m3 == pytest.approx(ISO8608_CLASSES["D"], rel=1e-9)
    probe = np.array([1e-3, 0.031, 0.5, 20.0])  # below, inside, above the table
    np.testing.assert_allclose(table.psd(probe), ISO8608_CLASSES["D"] * (probe / 0.1) ** -2.3)
    path = table.to_csv(tmp_path / "psd.csv")
    assert path.read_text().splitlines()[0] == ",".join(PSD_COLUMNS)
    again = RoadSpectrum.from_file(path)
    assert again.table_n == table.table_n and again.table_psd == table.table_psd
    filt = shaping_filter(again, BAND)
    assert filt.max_error <= FIT_RTOL


def test_bad_tables_are_refused(tmp_path):
    with pytest.raises(InputError, match="increasing"):
        RoadSpectrum.from_table([0.1, 0.1, 0.2], [1e-6, 1e-6, 1e-6])
    with pytest.raises(InputError, match="> 0"):
        RoadSpectrum.from_table([0.1, 0.2, 0.3], [1e-6, 0.0, 1e-6])
    with pytest.raises(InputError, match="at least"):
        RoadSpectrum.from_table([0.1, 0.2], [1e-6, 1e-6])
    bad = tmp_path / "bad.csv"
    bad.write_text("n,g\n0.1,1\n")
    with pytest.raises(InputError, match="missing column"):
        RoadSpectrum.from_file(bad)
    with pytest.raises(InputError, match="cannot read"):
        RoadSpectrum.from_file(tmp_path / "absent.csv")
    jagged = RoadSpectrum.from_table(
        np.geomspace(0.01, 5.0, 60), 1e-4 * (1.0 + 0.9 * (-1.0) ** np.arange(60)), "jagged"
    )
    with pytest.raises(InputError, match="smooth"):
        shaping_filter(jagged, BAND)
