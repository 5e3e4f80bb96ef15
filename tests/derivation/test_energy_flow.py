"""Symbolic energy-flow identities (paper, physical, RL circuit) and the generated energy code."""

from __future__ import annotations

import importlib

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from regen_suspension.derivation import energy_flow

# Symbolic proofs: slow. The derivations are the session's (energy_flow builds its models
# through the derived_model fixture too).
pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("derived_model")]


@pytest.mark.parametrize("n", [4, 6])
@pytest.mark.parametrize("split", energy_flow.SPLITS)
@pytest.mark.parametrize("circuit", [False, True], ids=["damper", "rl-circuit"])
def test_energy_identity_holds_along_solutions(n, split, circuit):
    assert energy_flow.identity_residual(n, split, circuit) == 0


@pytest.mark.parametrize("n", [4, 6])
def test_harvester_two_port_conserves_power(n):
    assert energy_flow.two_port_residual(n) == 0


def test_proof_detects_a_wrong_balance(derived_model):
    """Negative controls: mixing the splits, or dropping the magnetic energy, leaves terms."""
    model = derived_model(4)
    s = model.symbols
    paper = energy_flow.balance(model, "paper")
    physical = energy_flow.balance(model, "physical")
    power = energy_flow.multiplied_residuals(s)
    mixed = energy_flow.time_derivative(paper.stored, s) + paper.dissipation
    assert sp.expand(mixed - physical.inflow - power) != 0

    with_coil = energy_flow.balance(model, "paper", circuit=True)
    power = energy_flow.multiplied_residuals(s, circuit=True)
    no_magnetic = energy_flow.time_derivative(paper.stored, s) + with_coil.dissipation
    assert sp.expand(no_magnetic - with_coil.inflow - power) != 0


def test_time_derivative_refuses_road_rate_terms(derived_model):
    s = derived_model(4).symbols
    with pytest.raises(ValueError, match="road acceleration"):
        energy_flow.time_derivative(s.hd[0] ** 2, s)


def test_balance_rejects_unknown_split(derived_model):
    with pytest.raises(ValueError, match="split"):
        energy_flow.balance(derived_model(4), "other")


def _symbolic_vs_generated(n, name, exprs, inputs, rng):
    """Evaluate the SymPy expressions (lambdified) and the generated function at random points."""
    module = importlib.import_module(f"regen_suspension.generated.vehicle_n{n}")
    function = getattr(module, name)()
    values = {key: rng.uniform(0.5, 2.0, len(syms)) for key, syms in inputs.items()}
    out = function(**{k: ca.DM(v) for k, v in values.items()})
    flat_symbols = [sym for syms in inputs.values() for sym in syms]
    flat_values = np.concatenate(list(values.values()))
    for key, matrix in exprs.items():
        expected = sp.lambdify(flat_symbols, matrix, "numpy")(*flat_values)
        np.testing.assert_allclose(
            np.asarray(out[key].full()), np.asarray(expected, dtype=float), rtol=1e-12, atol=1e-12
        )


@pytest.mark.parametrize("n", [4, 6])
def test_generated_energy_functions_equal_sympy(n, derived_model):
    rng = np.random.default_rng(n)
    model = derived_model(n)
    s = model.symbols
    mech = {
        "x": tuple(model.state),
        "h": tuple(s.h),
        "h_dot": tuple(s.hd),
        "p": s.parameters,
        "load_share": tuple(model.load_share),
    }
    for _ in range(3):
        _symbolic_vs_generated(n, "energy", model.energy, mech, rng)
        circuit = {"x_e": tuple(model.circuit_state), "p": s.parameters, "e": s.circuit_parameters}
        _symbolic_vs_generated(n, "circuit_energy", model.circuit_energy, circuit, rng)
