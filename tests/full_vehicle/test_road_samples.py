"""The runs between road samples: the integrator evaluated straight into NumPy."""

import casadi as ca
import numpy as np
import pytest

from regen_suspension.errors import InputError
from regen_suspension.full_vehicle.road_samples import integrate_samples


def _integrator(rate):
    x, t = ca.MX.sym("x", 2), ca.MX.sym("t")
    dae = {"x": x, "t": t, "ode": rate(x), "quad": ca.sum1(x)}
    return ca.integrator(
        "decay", "cvodes", dae, 0.0, [0.5, 1.0, 2.0], {"reltol": 1e-10, "abstol": 1e-12}
    )


def test_states_and_quadratures_equal_the_usual_call():
    integrator = _integrator(lambda x: ca.vertcat(-x[0], -2 * x[1]))
    x0 = np.array([1.0, 3.0])
    states, quadratures = integrate_samples(integrator, x0)
    usual = integrator(x0=x0)
    np.testing.assert_array_equal(states, usual["xf"].full().T)
    np.testing.assert_array_equal(quadratures, usual["qf"].full().T)
    t = np.array([0.5, 1.0, 2.0])
    np.testing.assert_allclose(states, np.c_[np.exp(-t), 3 * np.exp(-2 * t)], rtol=1e-7)


def test_a_failed_integration_is_an_input_error_with_casadi_message():
    blow_up = _integrator(lambda x: x**2)  # x' = x^2 from 1 reaches infinity at t = 1
    with pytest.raises(InputError, match="the nonlinear integration failed: .*CV_"):
        integrate_samples(blow_up, np.array([1.0, 1.0]))
