"""C export of the generated model functions (CasADi's code generator), for embedded use.

``export_c(vehicle, out_dir)`` writes, for the vehicle's number of units N:

- ``regen_suspension_nN.c`` / ``.h``: every generated function as plain C99 (no CasADi at run
  time), named ``regen_nN_<function>`` (e.g. ``regen_n4_matrices``); the files start with the
  CasADi version banner. Outputs are densified: each output is a full column-major array.
- ``regen_suspension_nN_vehicle.h``: the vehicle's parameter vector ``p`` (and ``e``, the
  RL-circuit parameters, and the load shares, where the vehicle defines them) as C arrays.
- ``example.c``: a complete program that evaluates ``matrices`` and ``state_space`` for the
  vehicle and prints them (the tests compile and run it).
- ``README.md``: how to build and call them, with the parameter ordering.

C source, not serialized ``.casadi`` files, is the exported artefact: serialized functions are
tied to the CasADi version that wrote them.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import casadi as ca
import numpy as np

from ..model import circuit_vector, generated_function, load_topology, parameter_vector
from ..vehicle import Vehicle

__all__ = ["FUNCTIONS", "c_name", "export_c"]

FUNCTIONS = (
    "matrices",
    "state_space",
    "dynamics",
    "energy",
    "circuit_state_space",
    "circuit_energy",
    "static_load",
    "nonlinear_dynamics",
    "nonlinear_energy",
)


def c_name(n_units: int, function: str) -> str:
    """C symbol of a generated function, e.g. ``regen_n4_matrices``."""
    return f"regen_n{n_units}_{function}"


def _dense_copy(f: ca.Function, name: str) -> ca.Function:
    """``f`` renamed, with every output dense (column-major, structural zeros included)."""
    sx = f.sx_in()
    out = f.call(sx)
    return ca.Function(name, sx, [ca.densify(o) for o in out], f.name_in(), f.name_out())


def _c_array(name: str, values: np.ndarray, comment: str) -> str:
    body = ",\n".join(
        "    " + ", ".join(f"{v:.17g}" for v in values[i : i + 4]) for i in range(0, values.size, 4)
    )
    return f"/* {comment} */\nstatic const casadi_real {name}[{values.size}] = {{\n{body}\n}};\n"


def _vehicle_header(vehicle: Vehicle, stem: str) -> str:
    n = vehicle.n_units
    guard = f"{stem.upper()}_VEHICLE_H"
    parts = [
        # any vehicle name: one that contains "*/" must not end the comment
        f"/* Parameters of vehicle {vehicle.name.replace('*/', '* /')!r} for {stem}.c (SI "
        "units). */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "#ifndef casadi_real",
        "#define casadi_real double",
        "#endif",
        _c_array(f"REGEN_N{n}_P", parameter_vector(vehicle), "p: see README.md for the order"),
        _c_array(
            f"REGEN_N{n}_LOAD_SHARE",
            np.array([u.load_share for u in vehicle.units]),
            "load_share R/(R + r) per unit (input of energy)",
        ),
    ]
    if all(u.harvester is not None and u.harvester.inductance for u in vehicle.units):
        parts.append(
            _c_array(f"REGEN_N{n}_E", circuit_vector(vehicle), "e: see README.md for the order")
        )
    parts.append(f"#endif /* {guard} */\n")
    return "\n".join(parts)


def _example(n: int, stem: str) -> str:
    """A C program printing matrices(p) and state_space(p) of the exported vehicle."""
    calls = []
    for function in ("matrices", "state_space"):
        f = generated_function(n, function)
        sym = c_name(n, function)
        buffers = "\n".join(
            f"  static casadi_real {function}_{o}[{f.numel_out(j)}];"
            for j, o in enumerate(f.name_out())
        )
        res = ", ".join(f"{function}_{o}" for o in f.name_out())
        prints = "\n".join(
            f'  print_matrix("{o}", {function}_{o}, {f.size1_out(j)}, {f.size2_out(j)});'
            for j, o in enumerate(f.name_out())
        )
        calls.append(
            f"""{buffers}
  {{
    const casadi_real* arg[{sym}_SZ_ARG] = {{REGEN_N{n}_P}};
    casadi_real* res[{sym}_SZ_RES] = {{{res}}};
    casadi_int iw[{sym}_SZ_IW + 1];
    casadi_real w[{sym}_SZ_W + 1];
    if ({sym}(arg, res, iw, w, 0) != 0) return 1;
  }}
{prints}"""
        )
    body = "\n".join(calls)
    return f"""/* Evaluate matrices(p) and state_space(p) of the exported vehicle and print them. */
#include <stdio.h>
#include "{stem}.h"
#include "{stem}_vehicle.h"

/* Outputs are dense column-major: entry (i, j) of an r x c output is x[i + r j]. */
static void print_matrix(const char* name, const casadi_real* x, int rows, int cols) {{
  printf("%s %d %d\\n", name, rows, cols);
  for (int i = 0; i < rows; ++i) {{
    for (int j = 0; j < cols; ++j) printf("%s%.17g", j ? " " : "", x[i + rows * j]);
    printf("\\n");
  }}
}}

int main(void) {{
{body}
  return 0;
}}
"""


def _signature(n: int, function: str) -> str:
    f = generated_function(n, function)
    ins = ", ".join(f"{f.name_in(j)}[{f.numel_in(j)}]" for j in range(f.n_in()))
    outs = ", ".join(
        f"{f.name_out(j)} ({f.size1_out(j)}x{f.size2_out(j)})" for j in range(f.n_out())
    )
    doc = inspect.getdoc(getattr(load_topology(n), function)) or ""
    return f"| `{c_name(n, function)}` | {ins} | {outs} | {doc.splitlines()[0]} |"


def _readme(vehicle: Vehicle, stem: str) -> str:
    n = vehicle.n_units
    ordering = (inspect.getdoc(load_topology(n)) or "").split("\n", 2)[-1].strip()
    rows = "\n".join(_signature(n, f) for f in FUNCTIONS)
    sym = c_name(n, "matrices")
    return f"""# C export of the {n}-unit model (vehicle {vehicle.name!r})

Written by `regen-suspension export-c` with CasADi {ca.__version__}'s code generator: plain C99,
no CasADi needed to build or run it. Files:

- `{stem}.c`, `{stem}.h`: the functions below.
- `{stem}_vehicle.h`: this vehicle's parameter vector `REGEN_N{n}_P` (and load shares, and the
  circuit parameters `REGEN_N{n}_E` when the vehicle defines them).
- `example.c`: a complete program that evaluates `matrices` and `state_space` and prints them.

Build and run the example (`-lm` for the math library):

    gcc -O2 -o example example.c {stem}.c -lm && ./example

or as a shared library: `gcc -O2 -shared -fPIC -o lib{stem}.so {stem}.c -lm`
(loadable from Python with `casadi.external("{sym}", "./lib{stem}.so")`).

## Calling convention (CasADi's)

    int {sym}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);

`arg[i]` points to input i, `res[j]` to a buffer for output j (NULL skips it); `iw` and `w` are
work arrays of `{sym}_SZ_IW` and `{sym}_SZ_W` entries (give at least one element each: the
sizes may be 0); `mem` is 0; the return value is 0 on success. `casadi_real` is `double`,
`casadi_int` is `long long int`. The functions have no state and are thread-safe with separate
work arrays.

Every output is **dense and column-major**: entry (i, j) of an r x c output is `x[i + r*j]`
(structural zeros included). Inputs are plain vectors in the orders below.

| function | inputs (length) | outputs (rows x cols) | what |
|---|---|---|---|
{rows}

## Orderings

```text
{ordering}
```

`load_share` (input of `energy`): per unit R/(R + r), the share of harvester dissipation
collected in the load (1 for the damper form). The RL-circuit functions expect the harvester's
mechanical damping C_l in p to be 0 unless a parallel damper exists (see
`regen_suspension.model.VehicleModel.circuit_parameters`).
"""


def file_names(n: int) -> list[str]:
    """The names of the files :func:`export_c` writes for ``n`` units, in its order."""
    stem = f"regen_suspension_n{n}"
    return [f"{stem}.c", f"{stem}.h", f"{stem}_vehicle.h", "example.c", "README.md"]


def export_c(vehicle: Vehicle, out_dir: Path) -> list[Path]:
    """Write the C source of ``vehicle``'s generated functions into ``out_dir``.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (its topology selects the generated functions; its numbers the defaults).
    out_dir : pathlib.Path
        The folder to write into (created if missing).

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    InputError
        The folder cannot be written, or the topology has no generated code.
    """
    n = vehicle.n_units
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    source, header, vehicle_header, example, readme = file_names(n)
    stem = Path(source).stem
    cg = ca.CodeGenerator(f"{stem}.c", {"with_header": True})
    for function in FUNCTIONS:
        cg.add(_dense_copy(generated_function(n, function), c_name(n, function)))
    cg.generate(f"{out_dir}/")
    files = {
        vehicle_header: _vehicle_header(vehicle, stem),
        example: _example(n, stem),
        readme: _readme(vehicle, stem),
    }
    for name, text in files.items():
        (out_dir / name).write_text(text)
    return [out_dir / source, out_dir / header, *(out_dir / name for name in files)]
