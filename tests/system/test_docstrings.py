"""Every public name (``__all__`` of the package root and of each public subpackage) has a
numpydoc docstring whose parameter list matches its signature, as python-control's docstring
test checks: a parameter missing from the docstring, or documented but not in the signature,
fails. Classes document their constructor's parameters under Parameters or Attributes."""

from __future__ import annotations

import importlib
import inspect

import pytest
from numpydoc.docscrape import NumpyDocString

import regen_suspension as rs

PUBLIC_PACKAGES = (
    "regen_suspension",
    "regen_suspension.vehicle",
    "regen_suspension.roads",
    "regen_suspension.model",
    "regen_suspension.linear",
    "regen_suspension.full_vehicle",
    "regen_suspension.random_road",
    "regen_suspension.time_domain",
    "regen_suspension.ride_control",
    "regen_suspension.export",
    "regen_suspension.design",
    "regen_suspension.design.sweep",
    "regen_suspension.design.optimize",
)


def public_objects() -> list[tuple[str, object]]:
    """(qualified public name, object) for each function and class of every ``__all__``."""
    objects = {}
    for package in PUBLIC_PACKAGES:
        module = importlib.import_module(package)
        for name in module.__all__:
            value = getattr(module, name)
            if inspect.isfunction(value) or inspect.isclass(value):
                objects.setdefault(id(value), (f"{package}.{name}", value))
    return sorted(objects.values(), key=lambda item: item[0])


OBJECTS = public_objects()

# Subpackage names whose docstrings are not yet in numpydoc form (every root-API name is).
# Strict: converting one makes its entry fail here until it is removed from the list.
NOT_YET_NUMPYDOC = {
    "design.LoadChoice",
    "design.matched_load",
    "design.optimize.OptimizeSpec",
    "design.optimize.OptimizeSpecError",
    "design.optimize.Solution",
    "design.optimize.design_vehicle",
    "design.optimize.parse_spec",
    "design.sweep.RunSummary",
    "design.sweep.SweepSpec",
    "design.sweep.SweepSpecError",
    "design.sweep.best_designs",
    "design.sweep.pareto_mask",
    "design.sweep.parse_spec",
    "design.sweep.read_results",
    "design.trace_front",
    "full_vehicle.NonlinearLedger",
    "full_vehicle.NonlinearResponse",
    "full_vehicle.StaticState",
    "full_vehicle.TimeValidity",
    "full_vehicle.time_validity",
    "linear.HarmonicPowers",
    "linear.HarmonicResponse",
    "linear.Ledger",
    "linear.Modes",
    "linear.Spectra",
    "linear.TimeResponse",
    "linear.frequency_grid",
    "linear.harmonic_powers",
    "linear.sinusoid",
    "model.Matrices",
    "model.ParameterLayout",
    "model.cache_dir",
    "model.circuit_vector",
    "model.parameter_vector",
    "model.unit_parameters",
    "random_road.OutputCovariance",
    "random_road.RandomRoadResult",
    "random_road.RoadModel",
    "random_road.band_filter",
    "random_road.coherence_model",
    "random_road.output_covariance",
    "random_road.ride_fields",
    "random_road.ride_metrics",
    "random_road.road_description",
    "random_road.road_power_metrics",
    "random_road.road_system",
    "random_road.unbounded_reasons",
    "ride_control.HarvesterLimits",
    "ride_control.LqrDesign",
    "ride_control.harvester_limits",
    "ride_control.semi_active_law",
    "ride_control.tradeoff",
    "roads.CrgSurface",
    "roads.CrgTrack",
    "roads.HalfSineBump",
    "roads.RoadInput",
    "roads.RoadProfile",
    "roads.SampledProfile",
    "roads.Sinusoid",
    "roads.TrackSpectrum",
    "roads.crg_tracks",
    "roads.iso8608_class",
    "roads.iso8608_profile",
    "roads.iso8608_psd",
    "roads.iso8608_tracks",
    "roads.isotropic_coherency",
    "roads.road_input",
    "roads.road_response",
    "roads.road_velocity_intensity",
    "roads.track_spectrum",
    "time_domain.NonlinearRun",
    "time_domain.TimeRun",
    "time_domain.build_road",
    "vehicle.resolve_vehicle",
}


def signature_parameters(value: object) -> list[str]:
    """Documentable parameter names of a function or a class constructor, in order."""
    target = value.__init__ if inspect.isclass(value) else value
    if inspect.isclass(value) and not inspect.isfunction(target):
        return []  # a constructor inherited from a builtin (object, Exception): nothing to list
    names = []
    for parameter in inspect.signature(target).parameters.values():
        if parameter.name in ("self", "cls"):
            continue
        prefix = {parameter.VAR_POSITIONAL: "*", parameter.VAR_KEYWORD: "**"}.get(parameter.kind)
        names.append((prefix or "") + parameter.name)
    return names


def documented_parameters(doc: NumpyDocString, is_class: bool) -> list[str]:
    """Names in the Parameters (and, for a class, Attributes) sections; ``a, b : float``
    documents both."""
    sections = ["Parameters", "Other Parameters"] + (["Attributes"] if is_class else [])
    names = []
    for section in sections:
        for entry in doc[section]:
            names += [n.strip() for n in entry.name.split(",") if n.strip()]
    return names


def test_the_public_surface_is_not_empty():
    assert len(rs.__all__) >= 30
    assert len(OBJECTS) > len(rs.__all__)


def _case(name: str, value: object):
    if name.removeprefix("regen_suspension.") in NOT_YET_NUMPYDOC:
        reason = "docstring not yet converted to numpydoc"
        return pytest.param(
            name, value, id=name, marks=pytest.mark.xfail(strict=True, reason=reason)
        )
    return pytest.param(name, value, id=name)


def test_every_root_api_name_is_converted():
    assert not [n for n in rs.__all__ if n in NOT_YET_NUMPYDOC]


@pytest.mark.parametrize(("name", "value"), [_case(n, v) for n, v in OBJECTS])
def test_docstring_matches_signature(name, value):
    docstring = inspect.getdoc(value) if inspect.isclass(value) else value.__doc__
    assert docstring and docstring.strip(), f"{name} has no docstring"
    with_summary = inspect.cleandoc(value.__doc__ or "")
    doc = NumpyDocString(with_summary)
    assert doc["Summary"], f"{name}: no one-line summary"
    is_class = inspect.isclass(value)
    expected = signature_parameters(value)
    documented = documented_parameters(doc, is_class)
    if is_class and not expected:
        return
    missing = [p for p in expected if p.lstrip("*") not in {d.lstrip("*") for d in documented}]
    extra = [d for d in documented if d.lstrip("*") not in {p.lstrip("*") for p in expected}]
    if is_class:
        # Attributes may also list properties; only constructor parameters must all be there.
        extra = []
    assert not missing, f"{name}: parameters not documented: {missing}"
    assert not extra, f"{name}: documented but not in the signature: {extra}"
    if not is_class and inspect.signature(value).return_annotation not in (None, "None"):
        assert doc["Returns"] or doc["Yields"], f"{name}: no Returns section"
