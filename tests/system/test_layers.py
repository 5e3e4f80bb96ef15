"""The package's layers: imports only go down the pipeline, no import circles, no borrowed
private names (docs/architecture.md).

Imports are read with ``ast``, also those inside functions, so an upward import or a circle
fails here even when it is only executed on some path. Imports under ``if TYPE_CHECKING:``
are annotations, not imports at run time: they must respect the layers but may close a circle.
"""

from __future__ import annotations

import ast
import functools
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
# Lowest first: one layer per subpackage (or foundation module). A module may import its own
# layer and the layers below it. The package root is the public API façade on top.
LAYERS = (
    ("foundation", {"errors", "lazy", "tomldata", "tables", "version", "output_files", "numerics"}),
    ("roads", {"roads"}),
    ("vehicle", {"vehicle"}),
    ("derivation", {"derivation", "generated"}),
    ("model", {"model"}),
    ("linear", {"linear"}),
    ("full_vehicle", {"full_vehicle"}),
    ("road analyses", {"random_road", "time_domain"}),
    ("control/export", {"ride_control", "export"}),
    ("design", {"design"}),
    ("figures", {"figures"}),
    ("report", {"report"}),
    ("cli", {"cli"}),
    ("api", {""}),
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


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """ids of the import nodes inside ``if TYPE_CHECKING:`` blocks."""
    guarded = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.body:
                guarded |= {id(n) for n in ast.walk(child)}
    return guarded


def import_edges(source: str, module: str, is_package: bool) -> list[tuple[str, list[str], bool]]:
    """(imported module, names taken from it, typing only) for each package import in source."""
    here = module.split(".") if is_package else module.split(".")[:-1]
    tree = ast.parse(source)
    typing_only = _type_checking_nodes(tree)
    edges = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - (node.level - 1)]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            for alias in node.names:
                # `from X import a` imports module X.a when there is one, else a name of X.
                sub = f"{name}.{alias.name}"
                target, taken = (sub, []) if sub in MODULES else (name, [alias.name])
                edges.append((target, taken, id(node) in typing_only))
        elif isinstance(node, ast.Import):
            edges += [(a.name, [], id(node) in typing_only) for a in node.names]
    return [e for e in edges if e[0] == PACKAGE or e[0].startswith(PACKAGE + ".")]


@functools.cache
def module_edges(module: str) -> list[tuple[str, list[str], bool]]:
    """:func:`import_edges` of a module of the package, parsed once for all the tests (the
    generated modules are large)."""
    path, is_package = MODULES[module]
    return import_edges(path.read_text(encoding="utf-8"), module, is_package)


def imported_modules(source: str, module: str, is_package: bool) -> set[str]:
    """Absolute names of the package's modules that ``source`` (module ``module``) imports."""
    return {target for target, _, _ in import_edges(source, module, is_package)}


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


def _parents(module: str) -> set[str]:
    parts = module.split(".")
    return {".".join(parts[:i]) for i in range(1, len(parts))}


def _graph(include_typing: bool) -> dict[str, set[str]]:
    """module -> the modules its imports run: the target and the target's parent packages
    (their ``__init__`` runs first), except the importing module's own parents, which are
    already running."""
    graph = {}
    for module, (_, is_package) in MODULES.items():
        edges = module_edges(module)
        own = _parents(module) | ({module} if is_package else set())
        targets = set()
        for target, _, typing in edges:
            if include_typing or not typing:
                targets |= ({target} | _parents(target)) - own
        graph[module] = targets
    return graph


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (or a module importing itself)."""
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v: str) -> None:  # Tarjan (a few hundred modules: recursion is fine)
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph.get(v, ()):
                circles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return circles


def _package_of(module: str) -> str:
    """The package a module belongs to (a package ``__init__`` belongs to itself)."""
    path, is_package = MODULES.get(module, (None, False))
    return module if is_package else module.rpartition(".")[0]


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
    for module in MODULES:
        imports = {target for target, _, _ in module_edges(module)}
        problems += upward_imports(module, imports)
    assert not problems, "\n".join(problems)


def test_no_import_circles():
    circles = import_circles(_graph(include_typing=False))
    assert not circles, "\n".join(" <-> ".join(c) for c in circles)


def test_no_package_imports_another_packages_private_names():
    problems = []
    for module in MODULES:
        for target, taken, _ in module_edges(module):
            private = [n for n in taken if n.startswith("_") and not n.startswith("__")]
            if private and _package_of(target) != _package_of(module):
                problems.append(f"{module} imports {', '.join(private)} from {target}")
            if target.rsplit(".", 1)[-1].startswith("_") and _package_of(target) != _package_of(
                module
            ):
                problems.append(f"{module} imports the private module {target}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize(
    ("module", "is_package", "source", "bad"),
    [
        ("regen_suspension.model.batch", False, "from ..design.sweep import x", True),
        ("regen_suspension.model.batch", False, "def f():\n    from ..cli import main", True),
        ("regen_suspension.model.batch", False, "import regen_suspension.linear.modes", True),
        ("regen_suspension.random_road.batch", False, "from ..model.batch import x", False),
        ("regen_suspension.random_road", True, "from .metrics import x", False),
        ("regen_suspension.random_road", True, "from ..report import claims", True),
        ("regen_suspension.vehicle.types", False, "from .. import model", True),
        ("regen_suspension.cli.modes", False, "from ..linear.modes import natural_modes", False),
    ],
)
def test_the_checker_resolves_relative_and_nested_imports(module, is_package, source, bad):
    """The checker itself: relative levels, `from . import x`, imports inside functions."""
    assert bool(upward_imports(module, imported_modules(source, module, is_package))) is bad


def test_the_circle_finder_finds_circles_and_only_those():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}, "f": set()}
    assert sorted(import_circles(graph)) == [["a", "b", "c"], ["e"]]
