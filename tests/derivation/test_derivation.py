"""The derived equations: two independent derivations agree, and equal the paper's Eq. 9."""

import numpy as np
import pytest
import sympy as sp
from regen_suspension.derivation import lagrange, paper_form
from regen_suspension.derivation.equations import linear_coefficients
from regen_suspension.derivation.symbols import ModelSymbols

from regen_suspension.model import VehicleModel
from regen_suspension.vehicle import paper_vehicle

NAMES = ("M", "C", "K", "K_road", "C_road")


def _is_zero(matrix: sp.Matrix) -> bool:
    return matrix.applyfunc(sp.expand) == sp.zeros(*matrix.shape)


pytestmark = pytest.mark.slow  # symbolic derivations and their symbolic comparisons


@pytest.fixture(params=[4, 6])
def derived(request, derived_model):
    return derived_model(request.param)


def test_newton_equals_lagrange(derived):
    s = derived.symbols
    from_lagrange = linear_coefficients(lagrange.residuals(s), s)
    for name in NAMES:
        assert _is_zero(derived.matrices[name] - from_lagrange[name]), name


def test_newton_equals_lagrange_with_weight(derived_model):
    """From the unloaded state the weight enters both derivations identically (N = 4: the
    weight adds no coupling between units that N = 6 would test beyond the case without it)."""
    from regen_suspension.derivation import newton

    s = derived_model(4).symbols
    assert _is_zero(newton.residuals(s, gravity=True) - lagrange.residuals(s, gravity=True))


def test_derived_equals_paper_eq9(derived):
    """The paper's vehicle is the special case MR = 1, no inerters, no anti-roll bars."""
    special = derived.symbols.paper_special_case
    reference = paper_form.paper_matrices(derived.symbols)
    for name in NAMES:
        assert _is_zero(derived.matrices[name].xreplace(special) - reference[name]), name


def test_residuals_are_linear_in_motion_and_road(derived):
    """Nothing is lost in the split: residual == M q'' + C q' + K q - K_road h - C_road h'."""
    from regen_suspension.derivation import newton

    s, m = derived.symbols, derived.matrices
    rebuilt = m["M"] * s.qdd + m["C"] * s.qd + m["K"] * s.q - m["K_road"] * s.h - m["C_road"] * s.hd
    assert _is_zero(newton.residuals(s) - rebuilt)


def test_matrices_are_symmetric(derived):
    for name in ("M", "C", "K"):
        assert _is_zero(derived.matrices[name] - derived.matrices[name].T), name


def _paper_numeric():
    """Eq. 9 assembled with NumPy from MODEL.md's case-study numbers, independently."""
    a, b, d = 1.016, 1.524, 1.5
    Xs = np.array([[-d / 2, d / 2, -d / 2, d / 2], [-a, -a, b, b]])
    Is = np.ones((4, 1))

    def blocks(S, s):
        return np.block(
            [
                [Is.T @ S @ Is, Is.T @ S @ Xs.T, -Is.T @ S],
                [Xs @ S @ Is, Xs @ S @ Xs.T, -Xs @ S],
                [-S @ Is, -S @ Xs.T, S + s],
            ]
        )

    Ks, Cs = np.diag([35e3, 35e3, 30e3, 30e3]), np.diag([2500.0, 2500.0, 2000.0, 2000.0])
    k, c = np.diag([2e5] * 4), np.diag([10.0] * 4)
    M = np.diag([1440.0, 900.0, 2000.0, 80.0, 80.0, 80.0, 80.0])
    road = lambda t: np.vstack([np.zeros((3, 4)), t])  # noqa: E731
    return {"M": M, "C": blocks(Cs, c), "K": blocks(Ks, k), "K_road": road(k), "C_road": road(c)}


def test_generated_matrices_equal_paper_eq9_numerically():
    model = VehicleModel(paper_vehicle())
    reference = _paper_numeric()
    for name in NAMES:
        ref = reference[name]
        # Round-off of sums like K_1 x_1 y_1 + ... that cancel exactly: absolute floor.
        atol = 1e-12 * np.abs(ref).max()
        np.testing.assert_allclose(getattr(model.matrices, name), ref, rtol=1e-14, atol=atol)


def test_fewer_than_three_units_rejected():
    with pytest.raises(ValueError, match=">= 3 units"):
        ModelSymbols(2)


def test_output_matrices_rebuild_the_linear_outputs(derived):
    """y = C_out x + D_out [h; h'] holds symbolically for every linear output row."""
    from regen_suspension.derivation.equations import LINEAR_OUTPUTS

    stacked = sp.Matrix.vstack(*(derived.outputs[name] for name in LINEAR_OUTPUTS))
    m = derived.output_matrices
    assert _is_zero(m["C_out"] * derived.state + m["D_out"] * derived.road - stacked)


def test_outputs_in_the_papers_terms(derived):
    """Body point (Eq. 3), travel and the tire load written out independently of newton."""
    s, out = derived.symbols, derived.outputs
    u = s.unit
    z, roll, pitch = s.q[:3]
    for i in range(s.n):
        Z = z + u["y"][i] * roll - u["x"][i] * pitch
        zl, zdl = s.q[3 + i], s.qd[3 + i]
        assert sp.expand(out["body_point"][i] - Z) == 0
        assert sp.expand(out["travel"][i] - (Z - zl)) == 0
        load = u["k"][i] * (s.h[i] - zl) + u["c"][i] * (s.hd[i] - zdl)
        assert sp.expand(out["tire_load"][i] - load) == 0
        assert sp.expand(out["tire_spring_load"][i] - u["k"][i] * (s.h[i] - zl)) == 0
