"""Every public name (``__all__`` of the package root and of each public subpackage) has a
numpydoc docstring whose parameter list matches its signature, as python-control's docstring
test checks: a parameter missing from the docstring, or documented but not in the signature,
fails. Classes document their constructor's parameters under Parameters or Attributes."""

from __future__ import annotations

import doctest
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
            if not inspect.isclass(value) and callable(value):
                value = inspect.unwrap(value)  # functools.cache and friends
            if inspect.isfunction(value) or inspect.isclass(value):
                objects.setdefault(id(value), (f"{package}.{name}", value))
    return sorted(objects.values(), key=lambda item: item[0])


OBJECTS = public_objects()


def signature_parameters(value: object) -> list[str]:
    """Documentable parameter names of a function or a class constructor, in order."""
    target = value.__init__ if inspect.isclass(value) else value
    if inspect.isclass(value) and getattr(value, "_is_protocol", False):
        return []  # a Protocol describes an interface; it is not constructed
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


@pytest.mark.parametrize(("name", "value"), OBJECTS, ids=[n for n, _ in OBJECTS])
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


EXAMPLES = [(n, v) for n, v in OBJECTS + [("regen_suspension", rs)] if ">>>" in (v.__doc__ or "")]


@pytest.mark.parametrize(("name", "value"), EXAMPLES, ids=[n for n, _ in EXAMPLES])
def test_docstring_examples_run(name, value):
    """The Examples sections show what the code prints (a stale number fails here)."""
    finder = doctest.DocTestFinder(recurse=False)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for test in finder.find(value, name, globs={}):
        runner.run(test)
    assert runner.failures == 0, f"{name}: {runner.failures} example(s) print something else"
