"""FMU export: a vehicle as an FMI 3.0 Model Exchange FMU, for Simulink, Dymola, OpenModelica...

``export_fmu(vehicle, path)`` builds the FMU with CasADi's ``DaeBuilder`` (``export_fmu``,
``compile_fmu``, ``pack_fmu``) from the generated functions of the vehicle's topology; there is
no second model. The FMU holds the C sources, a compiled Linux x86_64 binary (built with gcc
against the FMI 3.0 headers shipped in ``data/fmi3``) and ``modelDescription.xml``.

Variables (SI units, each with its unit and a description in the model description):

- inputs ``h_1..h_N`` [m] and ``h_dot_1..h_dot_N`` [m/s]: the road under each unit;
- continuous states, also outputs: ``heave`` [m], ``roll``, ``pitch`` [rad], ``z_1..z_N`` [m]
  (unsprung masses), their rates ``heave_rate``, ``roll_rate``, ``pitch_rate``,
  ``z_1_rate..z_N_rate``, and for an RL-circuit vehicle the coil currents
  ``current_1..current_N`` [A]; the vehicle starts at rest (all states 0, their start values);
- outputs ``heave_acc`` [m/s2], ``roll_acc``, ``pitch_acc`` [rad/s2], ``travel_l`` (suspension
  extension Z_l - z_l [m], Z_l = heave + y_l roll - x_l pitch), ``tire_load_l`` (dynamic tire
  load, elastic part k_l (h_l - z_l) [N], as ``statespace``'s ``tire_load_l``) and
  ``harvested_power_l`` (power collected in the load [W]);
- tunable parameters: every entry of the generated ``PARAMETERS`` under its own name (and of
  the circuit parameters ``Bl_l, r_l, R_l, L_l`` for an RL-circuit vehicle; there the ``C_l``
  are the parallel mechanical damping, 0), plus ``load_share_l`` = R/(R + r) of the damper model;
  each starts at the vehicle file's value.

Which dynamics the FMU integrates is one choice (:func:`dynamics_for`): ``"linear"`` is the
generated ``dynamics`` (or the RL-circuit state space for a vehicle with inductances),
``"nonlinear"`` the generated ``nonlinear_dynamics`` once the derivation emits it.

The file is written atomically (a temporary file in the destination folder, renamed at the
end), so a failure never leaves half an FMU. The FMU contains no serialized CasADi objects:
those are tied to the CasADi version that wrote them.
"""

from __future__ import annotations

import contextlib
import os
import shlex
import shutil
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import casadi as ca
import numpy as np

from ..errors import InputError
from ..full_vehicle.nonlinear import HARVESTED
from ..full_vehicle.static import checked_static_state
from ..model import VehicleModel, load_topology
from ..model.state_space import unit_signals
from ..vehicle import Vehicle

__all__ = ["MODELS", "Dynamics", "FmuExportError", "dynamics_for", "build_dae", "export_fmu"]

MODELS = ("linear", "nonlinear")
FMI_HEADERS = resources.files("regen_suspension") / "data" / "fmi3"


class FmuExportError(InputError, RuntimeError):
    """The FMU cannot be built here (no compiler, model not available, compile failure)."""


# Units of the derivation's tables and of the FMU's own variables: the FMI unit name and its
# exponents of the SI base units (FMI 3.0 UnitDefinitions/BaseUnit).
_UNITS = {
    "1": ("1", {}),
    "m": ("m", {"m": 1}),
    "m/s": ("m/s", {"m": 1, "s": -1}),
    "m/s2": ("m/s2", {"m": 1, "s": -2}),
    "rad": ("rad", {"rad": 1}),
    "rad/s": ("rad/s", {"rad": 1, "s": -1}),
    "rad/s2": ("rad/s2", {"rad": 1, "s": -2}),
    "kg": ("kg", {"kg": 1}),
    "kg m^2": ("kg.m2", {"kg": 1, "m": 2}),
    "N": ("N", {"kg": 1, "m": 1, "s": -2}),
    "N/m": ("N/m", {"kg": 1, "s": -2}),
    "N s/m": ("N.s/m", {"kg": 1, "s": -1}),
    "N/A": ("N/A", {"kg": 1, "m": 1, "s": -2, "A": -1}),
    "m/s^2": ("m/s2", {"m": 1, "s": -2}),
    "V": ("V", {"kg": 1, "m": 2, "s": -3, "A": -1}),
    "W": ("W", {"kg": 1, "m": 2, "s": -3}),
    "A": ("A", {"A": 1}),
    "ohm": ("Ohm", {"kg": 1, "m": 2, "s": -3, "A": -2}),
    "H": ("H", {"kg": 1, "m": 2, "s": -2, "A": -2}),
}


def _fmi_unit(unit: str) -> str:
    return _UNITS[unit][0]


def _parameter_info(n_units: int) -> dict[str, tuple[str, str]]:
    """name -> (description, unit) of every model parameter, as the generated module has it."""
    return dict(load_topology(n_units).PARAMETER_INFO)


@dataclass(frozen=True)
class ParameterGroup:
    """One parameter input of the dynamics: FMU names, start values, descriptions, units."""

    names: tuple[str, ...]
    values: np.ndarray
    descriptions: tuple[str, ...]
    units: tuple[str, ...]


@dataclass(frozen=True)
class Dynamics:
    """x' = function(x, h, h_dot, *groups) and the names of the states x (FMU names)."""

    function: ca.Function
    groups: tuple[ParameterGroup, ...]
    states: tuple[str, ...]
    circuit: bool


def _group(names, values, n_units: int, overrides: dict[str, str]) -> ParameterGroup:
    info = _parameter_info(n_units)
    missing = [n for n in names if n not in info]
    if missing:
        raise FmuExportError(f"no description or unit for generated parameters {missing}")
    return ParameterGroup(
        tuple(names),
        np.asarray(values, dtype=float),
        tuple(overrides.get(n, info[n][0]) for n in names),
        tuple(info[n][1] for n in names),
    )


def _parameter_groups(model: VehicleModel, inputs: list[str], values):
    """Tunable parameters for each parameter input of the dynamics ("p", and "e" of the
    RL-circuit and nonlinear models), with the vehicle's ``values`` (p, e) as start values."""
    n = model.n_units
    p, e = values
    overrides = {}
    if e is not None:  # the coil is the harvester; C_l is a parallel mechanical damper
        overrides = {f"C_{i}": f"unit {i}: parallel mechanical damping" for i in range(1, n + 1)}
    topology = load_topology(n)
    known = {"p": (topology.PARAMETERS, p), "e": (topology.CIRCUIT_PARAMETERS, e)}
    unknown = [name for name in inputs if name not in known or known[name][1] is None]
    if unknown:
        raise FmuExportError(f"the FMU export has no parameters for dynamics inputs {unknown}")
    return tuple(_group(*known[name], n, overrides) for name in inputs)


def _state_names(model: VehicleModel) -> tuple[str, ...]:
    """FMU names of q (heave, roll, pitch, z_l) then q' (``<name>_rate``)."""
    q = [f"z_{d.removeprefix('unsprung_')}" if d.startswith("unsprung_") else d for d in model.dofs]
    return tuple(q + [f"{name}_rate" for name in q])


def _dynamics(model: VehicleModel, f: ca.Function, values, circuit: bool = False) -> Dynamics:
    if f.name_in()[:3] != ["x", "h", "h_dot"]:
        raise FmuExportError(f"{f.name()} has inputs {f.name_in()}; expected (x, h, h_dot, ...)")
    states = _state_names(model)
    if circuit:
        states += tuple(unit_signals(model.n_units, "current"))
    groups = _parameter_groups(model, f.name_in()[3:], values)
    return Dynamics(f, groups, states, circuit)


def _circuit_function(model: VehicleModel) -> ca.Function:
    """x_e' = A(p, e) x_e + B(p, e) [h; h_dot] from the generated ``circuit_state_space``."""
    ss = model.function("circuit_state_space")
    x = ca.SX.sym("x", ss.size1_out("A"))
    h, h_dot = ca.SX.sym("h", model.n_units), ca.SX.sym("h_dot", model.n_units)
    p, e = ca.SX.sym("p", ss.size1_in("p")), ca.SX.sym("e", ss.size1_in("e"))
    A, B = ss(p, e)
    return ca.Function(
        "circuit_dynamics",
        [x, h, h_dot, p, e],
        [A @ x + B @ ca.vertcat(h, h_dot)],
        ["x", "h", "h_dot", "p", "e"],
        ["x_dot"],
    )


def _linear(model: VehicleModel) -> Dynamics:
    model.vehicle.require_linear("export-fmu --model linear")
    if model.has_circuit:
        return _dynamics(model, _circuit_function(model), model.circuit_parameters, circuit=True)
    return _dynamics(model, model.function("dynamics"), (model.p, None))


def nonlinear_functions(model: VehicleModel) -> tuple[ca.Function, ca.Function]:
    """(x_dot, outputs) of the full vehicle as functions of (x, h, h_dot, p, e): the static
    equilibrium solved inside from p (K q_static = weight), so tuning p in the FMU moves it.
    outputs: dynamic tire load (contact force minus static load, N) and harvested power (W)."""
    f, energy = model.function("nonlinear_dynamics"), model.function("nonlinear_energy")
    static = model.function("static_load")
    x = ca.SX.sym("x", f.size1_in("x"))
    h, h_dot = ca.SX.sym("h", model.n_units), ca.SX.sym("h_dot", model.n_units)
    p, e = ca.SX.sym("p", f.size1_in("p")), ca.SX.sym("e", f.size1_in("e"))
    load = static(p=p)
    qs = ca.solve(load["K"], load["gravity_force"])
    # The static tire load is the linear tire's at the equilibrium on a flat road.
    zero = ca.DM.zeros(model.n_units)
    at_rest = ca.vertcat(qs, ca.DM.zeros(model.n_dofs))
    static_tire_load = model.function("outputs")(
        x=at_rest, h=zero, h_dot=zero, p=p, load_share=ca.DM.ones(model.n_units)
    )["tire_spring_load"]
    terms = energy(x=x, h=h, h_dot=h_dot, p=p, e=e, q_static=qs)
    names = ["x", "h", "h_dot", "p", "e"]
    dynamics = ca.Function(
        "nonlinear_dynamics", [x, h, h_dot, p, e], [f(x, h, h_dot, p, e, qs)], names, ["x_dot"]
    )
    harvested = sum(terms[k] for k in HARVESTED)
    outputs = ca.Function(
        "nonlinear_outputs",
        [x, h, h_dot, p, e],
        [terms["tire_force"] - static_tire_load, harvested],
        names,
        ["tire_load", "harvested_power"],
    )
    return dynamics, outputs


def _nonlinear(model: VehicleModel) -> Dynamics:
    # The FMU has no event indicators for the clutches: refuse rather than drop them.
    model.vehicle.require_linear("export-fmu --model nonlinear (no clutch event indicators)")
    # The FMU starts at rest in the static state: refuse one that is impossible (a spring or
    # tire in tension), as the static command and the nonlinear runs do.
    checked_static_state(model)
    return _dynamics(model, nonlinear_functions(model)[0], model.nonlinear_parameters)


# The model choice: each maps a vehicle model to the CasADi function
# (x, h, h_dot, p[, e]) -> x_dot the FMU integrates.
_DYNAMICS: dict[str, Callable[[VehicleModel], Dynamics]] = {
    "linear": _linear,
    "nonlinear": _nonlinear,
}


def dynamics_for(model: VehicleModel, kind: str = "linear") -> Dynamics:
    """The dynamics the FMU integrates for ``kind`` ("linear" or "nonlinear")."""
    if kind not in _DYNAMICS:
        raise InputError(f"model must be one of {MODELS}, got {kind!r}")
    return _DYNAMICS[kind](model)


def _state_info(name: str) -> tuple[str, str]:
    """(unit, description) of a state by its FMU name (see :func:`_state_names`)."""
    base = name.removesuffix("_rate")
    if base.startswith("current_"):
        return "A", f"coil current of unit {base.removeprefix('current_')}"
    if base.startswith("z_"):
        unit, what = "m", f"unsprung mass {base.removeprefix('z_')} displacement (up)"
    else:
        unit = "m" if base == "heave" else "rad"
        what = {"heave": "body heave at the mass centre (up)"}.get(base, f"body {base} angle")
    return (f"{unit}/s", f"rate of {what}") if name != base else (unit, what)


def build_dae(vehicle: Vehicle, kind: str = "linear") -> ca.DaeBuilder:
    """The symbolic FMU model of ``vehicle`` (see the module docstring for its variables)."""
    model = VehicleModel(vehicle)
    dyn = dynamics_for(model, kind)
    n = model.n_units
    dae = ca.DaeBuilder(f"regen_suspension_n{n}")

    def add(name, causality, unit, description, **opts):
        opts |= dict(unit=_fmi_unit(unit), description=description)
        if causality == "parameter":
            return dae.add(name, causality, "tunable", opts)
        return dae.add(name, causality, opts)

    def output(name, unit, description, value):
        dae.eq(add(name, "output", unit, description), value)

    # States start at rest; "exact" makes the start values the initial state.
    x = ca.vertcat(
        *(add(s, "output", *_state_info(s), start=0.0, initial="exact") for s in dyn.states)
    )
    h = ca.vertcat(
        *(
            add(f"h_{i}", "input", "m", f"road height under unit {i}", start=0.0)
            for i in range(1, n + 1)
        )
    )
    h_dot = ca.vertcat(
        *(
            add(f"h_dot_{i}", "input", "m/s", f"road height rate under unit {i}", start=0.0)
            for i in range(1, n + 1)
        )
    )
    groups = [
        ca.vertcat(
            *(
                add(name, "parameter", unit, description, start=float(value))
                for name, value, description, unit in zip(
                    g.names, g.values, g.descriptions, g.units, strict=True
                )
            )
        )
        for g in dyn.groups
    ]
    x_dot = dyn.function(x, h, h_dot, *groups)
    dae.eq(ca.vertcat(*(dae.der(dae.var(s)) for s in dyn.states)), x_dot)

    # Outputs: the generated ``outputs`` of the mechanical state x[:2(3+N)] (travel, tire
    # loads; the damper model's harvested power), evaluated on the FMU's symbols.
    p = groups[0]
    for what, unit in (("heave", "m/s2"), ("roll", "rad/s2"), ("pitch", "rad/s2")):
        acc = x_dot[dyn.states.index(f"{what}_rate")]
        output(f"{what}_acc", unit, f"body {what} acceleration", acc)

    def linear_outputs(share):
        q_rates = x[: 2 * model.n_dofs]
        return model.function("outputs")(x=q_rates, h=h, h_dot=h_dot, p=p, load_share=share)

    nonlinear = kind == "nonlinear"
    # The load share only matters for the damper model's power (added below).
    kinematics = linear_outputs(ca.DM.ones(n))
    if nonlinear:
        tire, power = nonlinear_functions(model)[1](x, h, h_dot, p, groups[1])
        what = "contact force minus static load (>= -static)"
    else:
        tire, what = kinematics["tire_spring_load"], "k (h - z)"
    for i in range(1, n + 1):
        travel = kinematics["travel"][i - 1]
        output(f"travel_{i}", "m", f"suspension extension at unit {i}, Z - z", travel)
        output(f"tire_load_{i}", "N", f"dynamic tire load of unit {i}, {what}", tire[i - 1])
    if dyn.circuit:
        power = model.function("circuit_energy")(x_e=x, p=p, e=groups[1])["harvested_power"]
    elif not nonlinear:  # (the nonlinear power came with the tire loads above)
        share = ca.vertcat(
            *(
                add(
                    f"load_share_{i}",
                    "parameter",
                    "1",
                    f"unit {i}: share of the harvester's dissipation collected in the load, "
                    "R/(R + r)",
                    start=float(s),
                )
                for i, s in enumerate(model.load_share, start=1)
            )
        )
        power = linear_outputs(share)["harvested_power"]
    for i in range(1, n + 1):
        output(f"harvested_power_{i}", "W", f"power collected in unit {i}'s load", power[i - 1])
    return dae


def _conform(xml_path: Path, dae: ca.DaeBuilder, description: str) -> None:
    """Make CasADi's modelDescription.xml valid FMI 3.0 (checked by FMPy's validation).

    CasADi 3.8 names internal helpers ``__assign__der(x)__`` (legal only under the "flat"
    naming convention), writes units without their UnitDefinitions, lists states and
    outputs with initial="exact" among the InitialUnknowns, which FMI 3.0 forbids, and prints
    start values to 6 digits (importers that apply them would run a rounded vehicle): they
    are rewritten exactly, as the binary holds them.
    """
    tree = ET.parse(xml_path)
    root = tree.getroot()
    root.set("variableNamingConvention", "flat")
    root.set("description", description)
    variables = root.find("ModelVariables")
    for v in variables:
        if v.get("start") is not None:
            (value,) = dae.start(v.get("name"))
            v.set("start", repr(float(value)))
    exact = {v.get("valueReference") for v in variables if v.get("initial") == "exact"}
    structure = root.find("ModelStructure")
    for unknown in structure.findall("InitialUnknown"):
        if unknown.get("valueReference") in exact:
            structure.remove(unknown)
    used = sorted({v.get("unit") for v in variables if v.get("unit")})
    by_name = dict(_UNITS.values())
    units = ET.Element("UnitDefinitions")
    for name in used:
        ET.SubElement(
            ET.SubElement(units, "Unit", name=name),
            "BaseUnit",
            {k: str(e) for k, e in by_name[name].items()},
        )
    after = root.find("ModelExchange")
    root.insert(list(root).index(after) + 1, units)
    ET.indent(tree, space="    ")
    tree.write(xml_path, encoding="UTF-8", xml_declaration=True)


# The compiled binary must reproduce the symbolic model to rounding (relative to the largest
# value of each output vector).
_CHECK_RTOL = 1e-10


def _check_binary(dae: ca.DaeBuilder, fmu: str) -> None:
    """Evaluate the packed FMU's binary (CasADi's FMU import) against the symbolic model.

    At a random state and road input with the start parameters, the derivatives and outputs
    of the binary must equal those of ``dae``; raises :class:`FmuExportError` otherwise.
    """
    binary = ca.DaeBuilder("check", fmu)
    rng = np.random.default_rng(0)
    point = {name: 0.01 * rng.standard_normal() for name in dae.x() + dae.u()}
    point |= dict(zip(dae.p(), dae.start(dae.p()), strict=True))

    def evaluate(builder, outputs):
        f = builder.create("f", ["x", "u", "p"], outputs)
        args = [[point[v] for v in getattr(builder, c)()] for c in ("x", "u", "p")]
        return [np.asarray(ca.DM(r).full()).ravel() for r in f(*args)]

    if binary.x() != dae.x() or binary.y() != dae.y():
        raise FmuExportError("the FMU's model description lists other states or outputs")
    for name, got, want in zip(
        ("derivatives", "outputs"),
        evaluate(binary, ["ode", "y"]),
        evaluate(dae, ["ode", "y"]),
        strict=True,
    ):
        error = np.max(np.abs(got - want)) / max(np.max(np.abs(want)), 1e-300)
        if not error <= _CHECK_RTOL:
            raise FmuExportError(
                f"the compiled FMU's {name} differ from the model by {error:.1e} (relative)"
            )


def _interrupt_watching(gcc: str, wrapper: Path, mark: Path) -> str:
    """A gcc wrapper that leaves ``mark`` when gcc is interrupted; returns its path.

    CasADi runs the compiler through system(), which ignores SIGINT in this process while gcc
    runs: Ctrl-C kills gcc and reaches Python only as "Compilation failed". The wrapper's
    mark tells the two apart, so an interrupt exits as one (130), not as a build failure.
    """
    wrapper.write_text(
        "#!/bin/sh\n"
        f"trap 'touch {shlex.quote(str(mark))}' INT\n"
        f'{shlex.quote(gcc)} "$@"\n'
        "status=$?\n"
        f"[ $status -gt 128 ] && touch {shlex.quote(str(mark))}\n"
        "exit $status\n"
    )
    wrapper.chmod(0o700)
    return str(wrapper)


def export_fmu(vehicle: Vehicle, path: str | Path, kind: str = "linear") -> Path:
    """Write ``vehicle`` as an FMI 3.0 Model Exchange FMU to ``path``.

    The binary is checked against the symbolic model before the file is put in place.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    path : str or pathlib.Path
        The ``.fmu`` file to write.
    kind : str
        "linear" or "nonlinear" (the full vehicle).

    Returns
    -------
    pathlib.Path
        The FMU written.

    Raises
    ------
    FmuExportError
        Without writing anything, when gcc is missing, the model is not available, the build
        fails or the check does.
    """
    path = Path(path).resolve()
    gcc = shutil.which("gcc")
    if gcc is None:
        raise FmuExportError(
            "no C compiler: building the FMU's binary needs gcc on PATH (e.g. apt-get install "
            "gcc); nothing was written"
        )
    if not path.parent.is_dir():
        raise FmuExportError(f"output folder {path.parent} does not exist")
    if not all(hasattr(ca.DaeBuilder, f) for f in ("export_fmu", "compile_fmu", "pack_fmu")):
        raise FmuExportError(
            f"CasADi {ca.__version__} has no DaeBuilder.compile_fmu/pack_fmu; the FMU export "
            "needs a CasADi that does (3.8 has them)"
        )
    dae = build_dae(vehicle, kind)
    description = (
        f"{vehicle.name}: {vehicle.n_units}-unit regen-suspension vehicle, {kind} model "
        f"(regen-suspension export-fmu)"
    )
    with tempfile.TemporaryDirectory(prefix="regen-fmu-") as build:
        # DaeBuilder writes and compiles in the current directory.
        interrupted = Path(build) / "interrupted"
        watched = _interrupt_watching(gcc, Path(build) / "gcc", interrupted)
        with contextlib.chdir(build):
            try:
                files = dae.export_fmu(dict(no_warning=True, with_serialization=False))
                _conform(Path(build) / "modelDescription.xml", dae, description)
                with resources.as_file(FMI_HEADERS) as headers:
                    compiler = dict(compiler=watched, linker=watched, flags=["-O2"])
                    files = dae.compile_fmu(
                        files, dict(include_dirs=[str(headers)], compiler_options=compiler)
                    )
            except RuntimeError as err:
                if interrupted.exists():  # Ctrl-C reached gcc, not us (see the wrapper)
                    raise KeyboardInterrupt from None
                raise FmuExportError(f"building the FMU failed: {err}") from None
            # pack_fmu appends ".fmu" to a path without it.
            fd, partial = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".fmu", dir=path.parent)
            os.close(fd)
            try:
                dae.pack_fmu(files, dict(path=partial))
                _check_binary(dae, partial)
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(partial, 0o666 & ~umask)
                os.replace(partial, path)
            finally:
                with contextlib.suppress(FileNotFoundError):
                    os.remove(partial)
    return path
