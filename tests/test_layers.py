"""Imports only go down the layers: vehicle -> model -> statespace/batch -> analyses ->
sweep/report -> cli (README, "Layout"). Imports are read with ``ast`` (also those inside
functions), so an upward import fails here even when it is only executed on some path."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from conftest import REPO

PACKAGE = "regen_suspension"
# The package's source folders (pyproject.toml maps derivation/ and generated/ into it).
SOURCES = {
    PACKAGE: REPO / "src" / PACKAGE,
    f"{PACKAGE}.derivation": REPO / "derivation",
    f"{PACKAGE}.generated": REPO / "generated",
}
# Lowest first. A module may import its own layer and the layers below it. The first layer
# holds what knows nothing of vehicles: TOML checks, errors, CSV tables, road and ISO 2631
# models, FRF and integrator kernels.
LAYERS = (
    (
        "foundation",
        {"", "errors", "tomldata", "tables", "roads", "comfort", "frf", "integrators"},
    ),
    ("vehicle", {"vehicle"}),
    ("model", {"model", "derivation", "generated"}),
    ("statespace/batch", {"statespace", "batch"}),
    (
        "analyses",
        {
            "modes",
            "harmonic",
            "energy",
            "harvester",
            "simulation",
            "exact_road",
            "spectra",
            "histories",
            "random_road",
            "active",
            "export_c",
            "export_fmu",
            "static",
            "nonlinear",
            "validity",
            "crg_road",
            "road_spectrum",
            "semi_active",
        },
    ),
    ("sweep/report", {"sweep", "report", "figures", "optimize"}),
    ("cli", {"cli"}),
)
LAYER_OF = {top: i for i, (_, tops) in enumerate(LAYERS) for top in tops}


def _module_name(package: str, root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join([package, *parts])


def package_modules() -> dict[str, tuple[Path, bool]]:
    """Every module of the package: dotted name -> (file, is a package __init__)."""
    modules = {}
    for package, root in SOURCES.items():
        for path in sorted(root.rglob("*.py")):
            modules[_module_name(package, root, path)] = (path, path.name == "__init__.py")
    return modules


MODULES = package_modules()


def imported_modules(source: str, module: str, is_package: bool) -> set[str]:
    """Absolute names of the package's modules that ``source`` (module ``module``) imports."""
    here = module.split(".") if is_package else module.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - (node.level - 1)]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            # `from X import a` imports module X.a when there is one, else a name of X.
            names = [f"{name}.{a.name}" for a in node.names]
            names = [n if n in MODULES else name for n in names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        found |= {n for n in names if n == PACKAGE or n.startswith(PACKAGE + ".")}
    return found


def layer(module: str) -> int:
    """Layer index of a module of the package, by its top-level name below the package."""
    parts = module.split(".")
    top = parts[1] if len(parts) > 1 else ""
    if top not in LAYER_OF:
        raise KeyError(f"{module} has no layer: add {top!r} to LAYERS in tests/test_layers.py")
    return LAYER_OF[top]


def upward_imports(module: str, imports: set[str]) -> list[str]:
    """Imports of ``module`` into a higher layer, as readable messages."""
    own = layer(module)
    return [
        f"{module} ({LAYERS[own][0]}) imports {name} ({LAYERS[layer(name)][0]})"
        for name in sorted(imports)
        if layer(name) > own
    ]


def test_every_module_has_a_layer():
    missing = []
    for module in MODULES:
        try:
            layer(module)
        except KeyError as err:
            missing.append(str(err))
    assert not missing, missing


def test_imports_only_go_down_the_layers():
    problems = []
    for module, (path, is_package) in MODULES.items():
        imports = imported_modules(path.read_text(encoding="utf-8"), module, is_package)
        problems += upward_imports(module, imports)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize(
    ("module", "is_package", "source", "bad"),
    [
        ("regen_suspension.batch", False, "from .sweep.designs import x", True),
        ("regen_suspension.batch", False, "def f():\n    from .cli import main", True),
        ("regen_suspension.model", False, "import regen_suspension.modes", True),
        ("regen_suspension.random_road.batch", False, "from ..batch import x", False),
        ("regen_suspension.random_road", True, "from .metrics import x", False),
        ("regen_suspension.random_road", True, "from ..report import claims", True),
        ("regen_suspension.vehicle", False, "from . import model", True),
        ("regen_suspension.cli.modes", False, "from ..modes import natural_modes", False),
    ],
)
def test_the_checker_resolves_relative_and_nested_imports(module, is_package, source, bad):
    """The checker itself: relative levels, `from . import x`, imports inside functions."""
    assert bool(upward_imports(module, imported_modules(source, module, is_package))) is bad
