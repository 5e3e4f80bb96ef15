"""The rigid-ring envelope against independent computations (closed form, offset curve)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from regen_suspension.errors import InputError
from regen_suspension.roads.envelope import EnvelopedProfile
from regen_suspension.roads.profiles import HalfSineBump, Sinusoid, Step

R = 0.3


def test_step_envelope_is_the_closed_form_circle():
    """A 0.1 m kerb: the ring rests on the kerb's corner while |x_c| <= R before it, so
    z_e = max(0, H + sqrt(R^2 - x_c^2) - R) there, H on top and 0 far before."""
    height = 0.1
    xc = np.linspace(-0.6, 0.6, 2401)
    inside = (xc < 0.0) & (xc >= -R)
    corner = height + np.sqrt(np.clip(R**2 - xc**2, 0.0, None)) - R
    expected = np.where(xc >= 0.0, height, np.where(inside, np.maximum(0.0, corner), 0.0))
    envelope = EnvelopedProfile(Step(height), R)
    assert np.max(np.abs(envelope.height(xc) - expected)) < 1e-9
    # Slope of the circle: -x_c / sqrt(R^2 - x_c^2) on the arc, 0 elsewhere.
    on_arc = inside & (corner > 1e-6)
    slope = -xc[on_arc] / np.sqrt(R**2 - xc[on_arc] ** 2)
    np.testing.assert_allclose(envelope.slope(xc[on_arc]), slope, rtol=1e-6, atol=1e-9)


def _offset_curve_envelope(bump: HalfSineBump, xc: float) -> tuple[float, float]:
    """(z_e, slope) from the parametric offset of the smooth bump: the contact point x has the
    ring centre on its normal, x_c = x - R h'/sqrt(1 + h'^2); outside its range the ring
    rests on the even road (z_e = 0)."""
    h = lambda x: float(bump.height(x))  # noqa: E731
    dh = lambda x: float(bump.slope(x))  # noqa: E731
    centre = lambda x: x - R * dh(x) / math.sqrt(1.0 + dh(x) ** 2)  # noqa: E731
    lo, hi = 0.0, bump.length
    if not centre(lo) <= xc <= centre(hi):
        return 0.0, 0.0
    x = brentq(lambda s: centre(s) - xc, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    z = h(x) + R / math.sqrt(1.0 + dh(x) ** 2) - R
    return (z, dh(x)) if z > 0.0 else (0.0, 0.0)


def test_paper_bump_envelope_matches_the_offset_curve():
    bump = HalfSineBump(0.2, 1.0)
    xc = np.linspace(-0.5, bump.length + 0.5, 801)
    envelope = EnvelopedProfile(bump, R)
    reference = np.array([_offset_curve_envelope(bump, x) for x in xc])
    assert np.max(np.abs(envelope.height(xc) - reference[:, 0])) < 1e-9
    np.testing.assert_allclose(envelope.slope(xc), reference[:, 1], atol=1e-7)
    # The ring rides over the bump: never below the surface under its centre.
    assert np.all(envelope.height(xc) >= bump.height(xc) - 1e-12)


def test_long_wavelength_gives_the_point_contact_back():
    """On a 20 m sine z_e - h = R h'^2 / 2 + ...: 1e-4 of the amplitude for H = 5 mm."""
    sine = Sinusoid(0.005, 2 * math.pi / 20.0)
    s = np.linspace(0.0, 40.0, 4001)
    envelope = EnvelopedProfile(sine, R)
    assert np.max(np.abs(envelope.height(s) - sine.height(s))) < 1e-4 * 0.005
    tolerance = 1e-4 * 0.005 * sine.wavenumber
    np.testing.assert_allclose(envelope.slope(s), sine.slope(s), atol=tolerance)


def test_radius_must_be_positive():
    with pytest.raises(InputError):
        EnvelopedProfile(Step(0.1), 0.0)


def test_a_rise_as_high_as_the_radius_is_refused():
    with pytest.raises(InputError, match="as high as its radius"):
        EnvelopedProfile(Step(0.5), R).slope(np.linspace(-1.0, 0.0, 11))
