"""MkDocs hook: pages generated from the code, so the site cannot disagree with it.

- ``cli/<command>.md``: one page per CLI command, its ``--help`` text from the argparse
  definition (``regen_suspension.cli.build_parser``), and ``cli/index.md`` listing them.
- ``api/<subpackage>.md``: one page per public subpackage, rendering by mkdocstrings every
  name of its ``__all__`` (and each root-API name defined in it) from the defining module;
  ``api/index.md`` lists the root API ``regen_suspension.__all__`` with links.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import importlib.util
import inspect
import os
import pkgutil
import sys
from pathlib import Path

from mkdocs.structure.files import File

import regen_suspension as rs
from regen_suspension.cli import COMMANDS, build_parser
from regen_suspension.cli.commands import SUMMARIES

sys.path.insert(0, str(Path(__file__).parent))  # the griffe extension beside this hook
from sphinx_roles import ROLE  # noqa: E402

PACKAGE = "regen_suspension"
# Public subpackages in pipeline order, with their page titles.
SUBPACKAGES = {
    "vehicle": "Vehicles and vehicle files",
    "roads": "Roads",
    "model": "The runtime model",
    "linear": "Linear analyses",
    "full_vehicle": "The full (nonlinear) vehicle",
    "random_road": "Random-road metrics",
    "time_domain": "Time-domain runs",
    "ride_control": "Ride control",
    "export": "Exports (C, FMU)",
    "design": "Design",
    "design.sweep": "Design-space sweeps",
    "design.optimize": "Design optimisation",
    "errors": "Errors",
}


def _command_parsers() -> tuple[dict[str, argparse.ArgumentParser], argparse.ArgumentParser]:
    """Each command's full parser, and the top-level one (which lists only summaries)."""
    os.environ["COLUMNS"] = "100"  # argparse wraps --help to the terminal width
    parser = build_parser(every_command=True)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {name: sub.choices[name] for name in COMMANDS}, parser


def cli_pages() -> dict[str, str]:
    commands, parser = _command_parsers()
    index = [
        "# Command line",
        "",
        "`regen-suspension COMMAND [options]`; each page below is the command's `--help`,",
        "generated from its argparse definition when the site is built. Exit status: 0 success,",
        "2 an error you can fix (bad file or option), 70 an internal error (a bug: please",
        "report it), 130 interrupted.",
        "",
        "```text",
        parser.format_help().rstrip(),
        "```",
        "",
        "| command | what it does |",
        "| --- | --- |",
    ]
    pages = {}
    for name, command in commands.items():
        index.append(f"| [`{name}`]({name}.md) | {SUMMARIES[name]} |")
        help_text = command.format_help().rstrip()
        pages[f"cli/{name}.md"] = f"# `regen-suspension {name}`\n\n```text\n{help_text}\n```\n"
    pages["cli/index.md"] = "\n".join(index) + "\n"
    return pages


def _assigned_in(package: str, name: str) -> str | None:
    """The module whose top level assigns the constant ``name``: one of ``package`` if it
    has one, else any of the package tree (a constant re-exported from a lower layer)."""
    root = importlib.import_module(PACKAGE)
    names = [m.name for m in pkgutil.walk_packages(root.__path__, PACKAGE + ".")]
    for module in sorted(names, key=lambda m: not m.startswith(package + ".")):
        tree = ast.parse(Path(importlib.util.find_spec(module).origin).read_text("utf-8"))
        for node in tree.body:
            targets = getattr(node, "targets", [getattr(node, "target", None)])
            if any(isinstance(t, ast.Name) and t.id == name for t in targets):
                return module
    return None


def _defining(name: str, value: object, fallback: str) -> str:
    """Dotted path of the module that defines ``value`` (where mkdocstrings finds it)."""
    module = getattr(value, "__module__", None) or ""
    if hasattr(value, "__qualname__") and module.startswith(PACKAGE):  # also cached functions
        return f"{module}.{value.__qualname__}"
    return f"{_assigned_in(fallback, name) or fallback}.{name}"


def _owner(path: str) -> str | None:
    """The public subpackage whose page shows the object at ``path``."""
    rest = path.removeprefix(PACKAGE + ".")
    for sub in sorted(SUBPACKAGES, key=len, reverse=True):
        if rest.startswith(sub + "."):
            return sub
    return None


def api_pages() -> dict[str, str]:
    shown: dict[str, list[str]] = {sub: [] for sub in SUBPACKAGES}
    for sub in SUBPACKAGES:
        module = importlib.import_module(f"{PACKAGE}.{sub}")
        for name in getattr(module, "__all__", []):
            path = _defining(name, getattr(module, name), f"{PACKAGE}.{sub}")
            if _owner(path) == sub and path not in shown[sub]:
                shown[sub].append(path)
    root = []
    for name in rs.__all__:
        if name == "__version__":
            continue
        path = _defining(name, getattr(rs, name), PACKAGE)
        owner = _owner(path)
        if owner and path not in shown[owner]:
            shown[owner].append(path)
        summary = ROLE.sub(r"`\1`", (inspect.getdoc(getattr(rs, name)) or "").split("\n")[0])
        root.append(f"| [`rs.{name}`][{path}] | {summary} |")
    pages = {}
    for sub, paths in shown.items():
        module = importlib.import_module(f"{PACKAGE}.{sub}")
        # The module docstring through mkdocstrings too (numpydoc sections, roles as code).
        options = "    options:\n      members: false\n      show_root_heading: false"
        lines = [
            f"# {SUBPACKAGES[sub]}: `{PACKAGE}.{sub}`",
            "",
            f"::: {module.__name__}",
            options,
            "",
        ]
        for path in paths:
            lines += [f"::: {path}", ""]
        pages[f"api/{sub.replace('.', '-')}.md"] = "\n".join(lines)
    index = [
        "# API reference",
        "",
        "`import regen_suspension as rs` gives the curated surface below (`rs.__all__`); names",
        "are imported on first use, so the import itself is cheap. Each public subpackage has",
        "its own page with the rest of its public names (its `__all__`):",
        "",
        *[
            f"- [{title}]({sub.replace('.', '-')}.md): `{PACKAGE}.{sub}`"
            for sub, title in SUBPACKAGES.items()
        ],
        "",
        "| name | what it is |",
        "| --- | --- |",
        *root,
        "",
    ]
    pages["api/index.md"] = "\n".join(index)
    return pages


def on_files(files, config):
    for uri, content in {**cli_pages(), **api_pages()}.items():
        files.append(File.generated(config, uri, content=content))
    return files


def on_config(config):
    """Append the generated pages to the nav's "Command line" and "API reference" lists."""
    generated = {
        "Command line": [{f"regen-suspension {n}": f"cli/{n}.md"} for n in COMMANDS],
        "API reference": [
            {title: f"api/{sub.replace('.', '-')}.md"} for sub, title in SUBPACKAGES.items()
        ],
    }
    for entry in config["nav"]:
        for title, pages in generated.items():
            if isinstance(entry, dict) and isinstance(entry.get(title), list):
                entry[title].extend(pages)
    return config
