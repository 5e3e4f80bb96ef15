"""Emit the generated CasADi source of one topology (number of units) and keep it fresh.

``generate(n)`` returns the text of ``vehicle_n{n}.py``; ``write_topology`` writes it;
``compare_or_update`` checks a folder against freshly generated text (the freshness test) or
rewrites it. Run ``python -m regen_suspension.derivation.codegen --update`` to refresh the
checked-in topologies.
"""

from __future__ import annotations

import argparse
import difflib
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import sympy as sp

from .casadi_source import CasadiSourceWriter
from .equations import LINEAR_OUTPUTS, DerivedModel, FirstOrder
from .provenance import inputs_hash
from .symbols import (
    BAR_PARAMETER,
    BODY_PARAMETERS,
    CIRCUIT_PARAMETERS,
    RECTIFIER_PARAMETERS,
    UNIT_PARAMETERS,
    bar_pairs,
)

CHECKED_IN_TOPOLOGIES = (4, 6)
REGENERATE_COMMAND = "python -m regen_suspension.derivation.codegen --update"


def module_name(n: int) -> str:
    return f"vehicle_n{n}"


@dataclass(frozen=True)
class Output:
    """A named output: a SymPy matrix, or a first-order form whose mass block is solved."""

    name: str
    value: sp.Matrix | FirstOrder


@dataclass(frozen=True)
class Input:
    name: str
    symbols: tuple[sp.Symbol, ...]


def _blocks(out: Output) -> list[tuple[str, sp.Matrix]]:
    """(variable, matrix) pairs to emit for an output, in order."""
    v = out.value
    if isinstance(v, sp.MatrixBase):
        return [(f"out_{out.name}", v)]
    rows, scales = v.update if v.update is not None else (None, None)
    parts = [("upper", v.upper), ("mass", v.mass), ("rhs", v.rhs), ("lower", v.lower)]
    parts += [("rows", rows), ("scales", scales)]
    return [(f"_{out.name}_{part}", m) for part, m in parts if m is not None]


def _combine(out: Output) -> list[str]:
    """Lines that turn the emitted blocks of a first-order output into ``out_<name>``."""
    v = out.value
    if isinstance(v, sp.MatrixBase):
        return []
    # M is symmetric positive definite; CasADi's solve factorises it (QR) in the expression.
    name = f"_{out.name}"
    lines, solved = [], f"ca.solve({name}_mass, {name}_rhs)"
    if v.update is not None:
        # Woodbury with E = diag(e): (M + R^T E^2 R)^-1 b = a - U E S^-1 E R a, where
        # a = M^-1 b, U = M^-1 R^T and S = I + E R U E is symmetric positive definite with
        # eigenvalues >= 1, so its Cholesky factor always exists (half the work of a QR).
        e = f"{name}_scales"
        lines = [
            f"{name}_solved = ca.solve({name}_mass, ca.horzcat({name}_rhs, {name}_rows.T))",
            f"{name}_u = {name}_solved[:, 1:]",
            f"{name}_factor = ca.chol(ca.SX.eye({v.update[1].rows}) + ca.mtimes({e}, {e}.T) * "
            f"ca.mtimes({name}_rows, {name}_u))",
            f"{name}_y = {e} * ca.solve({name}_factor, ca.solve({name}_factor.T, "
            f"{e} * ca.mtimes({name}_rows, {name}_solved[:, 0])))",
        ]
        solved = f"{name}_solved[:, 0] - ca.mtimes({name}_u, {name}_y)"
    rows = [f"{name}_upper", solved]
    if v.lower is not None:
        rows.append(f"{name}_lower")
    return [*lines, f"out_{out.name} = ca.vertcat({', '.join(rows)})"]


def _function_source(name: str, doc: str, inputs: list[Input], outputs: list[Output]) -> str:
    """Source of a Python function returning a ``casadi.Function`` with named I/O."""
    names = {s: str(s) for inp in inputs for s in inp.symbols}
    writer = CasadiSourceWriter(names)
    blocks = [block for out in outputs for block in _blocks(out)]
    entries = [
        (var, i, j, matrix[i, j])
        for var, matrix in blocks
        for i in range(matrix.rows)
        for j in range(matrix.cols)
        if matrix[i, j] != 0
    ]
    for *_, expr in entries:
        writer.count(expr)
    assignments = [f"{var}[{i}, {j}] = {writer.emit(e)}" for var, i, j, e in entries]

    body = [f'    """{doc}"""']
    for inp in inputs:
        body.append(f'    {inp.name} = ca.SX.sym("{inp.name}", {len(inp.symbols)})')
        body.append(f"    {', '.join(map(str, inp.symbols))}, = ca.vertsplit({inp.name})")
    body += [f"    {line}" for line in writer.lines]
    for var, matrix in blocks:
        body.append(f"    {var} = ca.SX({matrix.rows}, {matrix.cols})")
    body += [f"    {line}" for line in assignments]
    body += [f"    {line}" for out in outputs for line in _combine(out)]
    in_names = ", ".join(f'"{i.name}"' for i in inputs)
    out_names = ", ".join(f'"{o.name}"' for o in outputs)
    body.append(
        f'    return ca.Function("{name}", [{", ".join(i.name for i in inputs)}], '
        f"[{', '.join('out_' + o.name for o in outputs)}], [{in_names}], [{out_names}])"
    )
    header = (
        f"# {name}: {len(entries)} nonzero entries, "
        f"{writer.temporaries} shared subexpressions\n"
        f"def {name}() -> ca.Function:\n"
    )
    return header + "\n".join(body) + "\n"


def _ordering_doc(model: DerivedModel) -> str:
    n, s = model.n, model.symbols
    nb, nu = len(BODY_PARAMETERS), len(UNIT_PARAMETERS)
    lines = [
        f"Parameter vector p ({len(s.parameters)} entries, SI units). Look positions up by name "
        "in PARAMETERS (model.ParameterLayout does); never hard-code them:"
    ]
    for i, (sym_name, meaning, unit) in enumerate(BODY_PARAMETERS):
        lines.append(f"  p[{i}] {sym_name}: {meaning} [{unit}]")
    lines.append(f"  then for unit l = 1..{n}, at p[{nb} + {nu} (l - 1) + j]:")
    for j, (sym_name, meaning, unit) in enumerate(UNIT_PARAMETERS):
        lines.append(f"    j = {j}: {sym_name}_l: {meaning} [{unit}]")
    sym_name, meaning, unit = BAR_PARAMETER
    lines.append(
        f"  then {sym_name}_i_j for every unit pair i < j in lexical order: {meaning} [{unit}]"
    )
    nc = len(CIRCUIT_PARAMETERS)
    lines.append(f"Circuit parameters e ({nc * n} entries), for unit l at e[{nc} (l - 1) + j]:")
    for j, (sym_name, meaning, unit) in enumerate(CIRCUIT_PARAMETERS):
        lines.append(f"    j = {j}: {sym_name}_l: {meaning} [{unit}]")
    nm = len(RECTIFIER_PARAMETERS)
    lines.append(
        f"Motion-rectifier parameters mmr ({nm * n} entries), unit l at mmr[{nm} (l - 1) + j]:"
    )
    for j, (sym_name, meaning, unit) in enumerate(RECTIFIER_PARAMETERS):
        lines.append(f"    j = {j}: {sym_name}_l: {meaning} [{unit}]")
    lines.append("Generalised coordinates q (m, rad): " + ", ".join(map(str, s.q)))
    lines.append(
        "State x = [q; q'] (m, rad, m/s, rad/s), q from the static equilibrium; circuit state "
        "x_e = [q; q'; I] (A); q_static: the equilibrium measured from the unloaded state."
    )
    lines.append("Road input u = [h_1..h_n; h_dot_1..h_dot_n] (m, m/s).")
    return "\n".join(lines)


def _parameter_meanings(n: int) -> str:
    """Source lines of PARAMETER_INFO: every name of p and e -> (meaning, SI unit)."""
    rows = [(name, meaning, unit) for name, meaning, unit in BODY_PARAMETERS]
    for tables in (UNIT_PARAMETERS, CIRCUIT_PARAMETERS, RECTIFIER_PARAMETERS):
        for i in range(1, n + 1):
            rows += [
                (f"{base}_{i}", f"{meaning}, unit {i}", unit) for base, meaning, unit in tables
            ]
    base, meaning, unit = BAR_PARAMETER
    rows += [
        (f"{base}_{i + 1}_{j + 1}", f"{meaning} {i + 1} and {j + 1}", unit) for i, j in bar_pairs(n)
    ]
    return "".join(f"    {name!r}: ({meaning!r}, {unit!r}),\n" for name, meaning, unit in rows)


def _names(symbols) -> str:
    return "(" + "".join(f'"{sym}", ' for sym in symbols).rstrip(" ") + ")"


def generate(n: int) -> str:
    """Full text of the generated module for ``n`` units (deterministic)."""
    model = DerivedModel(n)
    s = model.symbols
    p = Input("p", s.parameters)
    e = Input("e", s.circuit_parameters)
    x = Input("x", tuple(model.state))
    xe = Input("x_e", tuple(model.circuit_state))
    h = Input("h", tuple(s.h))
    hd = Input("h_dot", tuple(s.hd))
    share = Input("load_share", tuple(model.load_share))
    qs = Input("q_static", tuple(s.q_static))
    mmr = Input("mmr", s.rectifier_parameters)
    engaged = Input("engaged", tuple(s.engaged))
    direction = Input("direction", tuple(s.direction))
    w = Input("w", tuple(s.flywheel_speed))
    a = Input("a", tuple(s.qdd))
    m, ss, cs = model.matrices, model.state_space, model.circuit_state_space

    def dict_outputs(d):
        return [Output(k, v) for k, v in d.items()]

    functions = [
        _function_source(
            "matrices",
            "M q'' + C q' + K q = K_road h + C_road h_dot; inputs p.",
            [p],
            dict_outputs(m),
        ),
        _function_source(
            "static_load",
            "K q_static = gravity_force (weight as generalised force, N and N m); inputs p.",
            [p],
            [Output("K", m["K"]), Output("gravity_force", model.gravity_force)],
        ),
        _function_source(
            "state_space", "x' = A x + B u, u = [h; h_dot]; inputs p.", [p], dict_outputs(ss)
        ),
        _function_source(
            "dynamics",
            "x' = f(x, h, h_dot, p) of the damper model.",
            [x, h, hd, p],
            [Output("x_dot", model.dynamics)],
        ),
        _function_source(
            "energy",
            "Energies (J) and per-unit powers (W) at (x, h, h_dot, p, load_share).",
            [x, h, hd, p, share],
            dict_outputs(model.energy),
        ),
        _function_source(
            "outputs",
            "Per-unit outputs of the linear model at (x, h, h_dot, p, load_share): body points, "
            "travel and its rate (m, m/s), tire deflection (m), tire loads (N), harvested "
            "power (W).",
            [x, h, hd, p, share],
            dict_outputs(model.outputs),
        ),
        _function_source(
            "output_matrices",
            "Linear outputs y = C_out x + D_out [h; h_dot], rows LINEAR_OUTPUTS (N each); "
            "inputs p.",
            [p],
            dict_outputs(model.output_matrices),
        ),
        _function_source(
            "circuit_state_space",
            "RL-circuit model x_e' = A x_e + B u; inputs p (C_l: parallel damping) and e.",
            [p, e],
            dict_outputs(cs),
        ),
        _function_source(
            "circuit_energy",
            "Per-unit magnetic energy (J), coil loss, load power, absorbed power (W).",
            [xe, p, e],
            dict_outputs(model.circuit_energy),
        ),
        _function_source(
            "nonlinear_dynamics",
            "Full vehicle x' = f(x, h, h_dot, p, e, q_static): weight, contact tire, stops, "
            "rectifier (C_l: parallel damping; Bl_l = 0 for no electrical harvester).",
            [x, h, hd, p, e, qs],
            [Output("x_dot", model.nonlinear_dynamics)],
        ),
        _function_source(
            "nonlinear_energy",
            "Full vehicle energies (J), tire forces (N), currents (A), powers (W), extensions (m).",
            [x, h, hd, p, e, qs],
            dict_outputs(model.nonlinear_energy),
        ),
        _function_source(
            "rectifier_dynamics",
            "Full vehicle with motion rectifiers, [x; w]' = f(x, w, h, h_dot, p, e, q_static, "
            "mmr, engaged): engaged units add J n^2 at the strut, coasting flywheels decay.",
            [x, w, h, hd, p, e, qs, mmr, engaged],
            [Output("x_dot", model.rectifier_dynamics)],
        ),
        _function_source(
            "rectifier_terms",
            "Motion rectifiers per unit: flywheel speed (rad/s), clutch torque (N m), speed gap "
            "(rad/s), strut force (N), powers (W), current (A), flywheel energy (J).",
            [x, a, w, p, mmr, engaged, direction],
            dict_outputs(model.rectifier_terms),
        ),
    ]
    banner = (
        f"# AUTOGENERATED by regen_suspension.derivation.codegen -- DO NOT EDIT.\n"
        f"# Regenerate with: {REGENERATE_COMMAND}  (or: regen-suspension derive)\n"
        f"# Inputs hash: {inputs_hash(n)}\n"
    )
    doc = f'"""CasADi functions of the {n}-unit vehicle model.\n\n{_ordering_doc(model)}\n"""\n'
    bars = ", ".join(f"({i + 1}, {j + 1})" for i, j in bar_pairs(n))
    meanings = _parameter_meanings(n)
    constants = (
        f"N_UNITS = {n}\n"
        f"PARAMETERS = {_names(s.parameters)}\n"
        f"UNIT_PARAMETERS = {_names(base for base, _, _ in UNIT_PARAMETERS)}\n"
        f"CIRCUIT_PARAMETERS = {_names(s.circuit_parameters)}\n"
        f"CIRCUIT_UNIT_PARAMETERS = {_names(base for base, _, _ in CIRCUIT_PARAMETERS)}\n"
        f"RECTIFIER_PARAMETERS = {_names(s.rectifier_parameters)}\n"
        f"RECTIFIER_UNIT_PARAMETERS = {_names(base for base, _, _ in RECTIFIER_PARAMETERS)}\n"
        f"BAR_PAIRS = ({bars},)\n"
        f"PARAMETER_INFO = {{\n{meanings}}}\n"
        f"DOFS = ({', '.join(repr(d) for d in s.dof_names)},)\n"
        f"LINEAR_OUTPUTS = {_names(LINEAR_OUTPUTS)}\n"
        f'INPUTS_HASH = "{inputs_hash(n)}"\n'
    )
    return (
        "\n\n".join(
            [banner + doc + "\nimport casadi as ca\n", constants.rstrip("\n"), *functions]
        ).rstrip("\n")
        + "\n"
    )


def write_topology(n: int, out_dir: Path) -> Path:
    """Write ``vehicle_n{n}.py`` into ``out_dir`` (created if needed); return its path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{module_name(n)}.py"
    path.write_text(generate(n))
    return path


def compare_or_update(directory: Path, topologies=CHECKED_IN_TOPOLOGIES, update=False) -> list[str]:
    """Compare ``directory`` with fresh output; with ``update`` rewrite it. Return the diffs."""
    diffs = []
    for n in topologies:
        path = directory / f"{module_name(n)}.py"
        fresh = generate(n)
        current = path.read_text() if path.exists() else ""
        if current == fresh:
            continue
        diff = difflib.unified_diff(
            current.splitlines(True), fresh.splitlines(True), str(path), "regenerated", n=1
        )
        diffs.append("".join(diff))
        if update:
            path.write_text(fresh)
    return diffs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Regenerate or check the checked-in topologies.")
    parser.add_argument("--update", action="store_true", help="rewrite out-of-date files")
    parser.add_argument(
        "--dir",
        type=Path,
        default=Path(str(resources.files("regen_suspension.generated"))),
        help="folder of the generated modules (default: the package's generated/)",
    )
    args = parser.parse_args(argv)
    diffs = compare_or_update(args.dir, update=args.update)
    if diffs and not args.update:
        sys.stdout.writelines(diffs)
        print(f"generated code is out of date; run: {REGENERATE_COMMAND}", file=sys.stderr)
        return 1
    print(f"generated code in {args.dir} is {'updated' if diffs else 'up to date'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
