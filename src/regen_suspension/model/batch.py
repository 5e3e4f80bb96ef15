"""Many designs at once: generated functions for a stack of parameter sets, designs held as
arrays (:class:`DesignBatch`), and frequency responses over a batch of designs. (Batched
random-road metrics: :mod:`regen_suspension.random_road.batch`; time histories:
``simulation.batch_simulate``.)

Two ways to evaluate a generated CasADi function for n parameter sets, same numbers:

- ``method="numpy"`` (default, faster): the function's SX algorithm -- CasADi's flat list of
  elementary instructions (input, constant, +, *, /, ..., output) -- replayed once with NumPy
  arrays of length n in place of scalars (:class:`VectorisedFunction`). Each instruction costs
  one NumPy operation over all sets, so Python overhead is paid per instruction, not per set.
- ``method="map"``: ``Function.map(n)`` evaluated by CasADi (:class:`MappedFunction`). A
  mapped function concatenates its outputs horizontally: an output of shape (r, c) comes back
  as (r, n c) with set k in columns k c .. (k + 1) c - 1, so it is reshaped to (r, n, c) and
  transposed to (n, r, c).

Both return, per output name, a C-contiguous-equivalent stack (n_sets, rows, cols) (dense, in
the generated function's units; see the generated module's docstring for the parameter
ordering, also ``model.parameter_vector``). Non-finite results (e.g. a zero mass) propagate as
in CasADi; nothing is raised for them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from dataclasses import fields as dataclass_fields
from functools import cache

import casadi as ca
import numpy as np
from scipy import special

from ..errors import InputError
from ..vehicle import Body, Harvester, Vehicle
from .generated_code import generated_function, load_topology
from .parameters import (
    BODY_FIELD_PARAMETER,
    UNIT_FIELD_PARAMETER,
    parameter_layout,
    parameter_vector,
)

__all__ = [
    "MATRIX_NAMES",
    "DesignBatch",
    "METHODS",
    "MappedFunction",
    "VectorisedFunction",
    "batch_frequency_response",
    "batch_matrices",
    "batch_output_matrices",
    "batch_state_space",
    "body_column",
    "call_into_numpy",
    "evaluate_generated",
    "evaluate_many",
    "harvester_fields",
    "parameter_matrix",
    "unit_column",
]

METHODS = ("numpy", "map")
MATRIX_NAMES = ("M", "C", "K", "K_road", "C_road")

_BINARY = {
    ca.OP_ADD: np.add,
    ca.OP_SUB: np.subtract,
    ca.OP_MUL: np.multiply,
    ca.OP_DIV: np.divide,
    ca.OP_POW: np.power,
    ca.OP_CONSTPOW: np.power,
    ca.OP_FMIN: np.fmin,
    ca.OP_FMAX: np.fmax,
    ca.OP_ATAN2: np.arctan2,
    ca.OP_FMOD: np.fmod,
    ca.OP_COPYSIGN: np.copysign,
    ca.OP_HYPOT: np.hypot,
    ca.OP_LT: np.less,
    ca.OP_LE: np.less_equal,
    ca.OP_EQ: np.equal,
    ca.OP_NE: np.not_equal,
    ca.OP_AND: np.logical_and,
    ca.OP_OR: np.logical_or,
}
_UNARY = {
    ca.OP_ASSIGN: np.positive,
    ca.OP_NEG: np.negative,
    ca.OP_SQ: np.square,
    ca.OP_SQRT: np.sqrt,
    ca.OP_INV: np.reciprocal,
    ca.OP_EXP: np.exp,
    ca.OP_EXPM1: np.expm1,
    ca.OP_LOG: np.log,
    ca.OP_LOG1P: np.log1p,
    ca.OP_SIN: np.sin,
    ca.OP_COS: np.cos,
    ca.OP_TAN: np.tan,
    ca.OP_ASIN: np.arcsin,
    ca.OP_ACOS: np.arccos,
    ca.OP_ATAN: np.arctan,
    ca.OP_SINH: np.sinh,
    ca.OP_COSH: np.cosh,
    ca.OP_TANH: np.tanh,
    ca.OP_ASINH: np.arcsinh,
    ca.OP_ACOSH: np.arccosh,
    ca.OP_ATANH: np.arctanh,
    ca.OP_FABS: np.abs,
    ca.OP_SIGN: np.sign,
    ca.OP_FLOOR: np.floor,
    ca.OP_CEIL: np.ceil,
    ca.OP_NOT: np.logical_not,
    ca.OP_ERF: special.erf,
}
_OP_NAMES = {getattr(ca, k): k for k in dir(ca) if k.startswith("OP_")}
# Instruction kinds of the compiled program.
_IN, _CONST, _UN, _BIN, _TWICE, _IF_ZERO, _OUT = range(7)


def _sx_function(
    function: ca.Function, outputs: Sequence[str] | None, dense: bool = False
) -> ca.Function:
    """SX version of ``function`` restricted to ``outputs`` (all by default)."""
    f = function if function.is_a("SXFunction") else function.expand()
    names = list(f.name_out()) if outputs is None else list(outputs)
    unknown = [n for n in names if n not in f.name_out()]
    if unknown or not names:
        raise InputError(f"unknown outputs {unknown} of {f.name()}; it has {f.name_out()}")
    sx_in = f.sx_in()
    values = f.call(dict(zip(f.name_in(), sx_in, strict=True)))
    return ca.Function(
        f.name(),
        sx_in,
        [ca.densify(values[n]) if dense else values[n] for n in names],
        f.name_in(),
        names,
    )


class VectorisedFunction:
    """A CasADi function evaluated for many input sets in one pass with NumPy.

    ``VectorisedFunction(f, outputs=None)(**inputs)``: each input either one value for all sets
    (shape (nnz,)) or one row per set (shape (n_sets, nnz)); returns {output: (n_sets, r, c)}.
    """

    def __init__(self, function: ca.Function, outputs: Sequence[str] | None = None) -> None:
        f = _sx_function(function, outputs)
        self.function = f
        self.name_in: tuple[str, ...] = tuple(f.name_in())
        self.name_out: tuple[str, ...] = tuple(f.name_out())
        self._shapes_out = [(f.size1_out(j), f.size2_out(j)) for j in range(f.n_out())]
        self._work_size = f.sz_w()
        # Nonzero k of sparse output j -> row-major flat index into the dense output;
        # structural zeros are never written (outputs start as zeros).
        self._flat_index = []
        for j in range(f.n_out()):
            row, col = f.sparsity_out(j).get_triplet()
            self._flat_index.append(np.asarray(row) * f.size2_out(j) + np.asarray(col))
        self._program = [self._compile(f, k) for k in range(f.n_instructions())]

    def _compile(self, f: ca.Function, k: int) -> tuple:
        op, ins, outs = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_INPUT:
            return (_IN, outs[0], ins[0], ins[1])
        if op == ca.OP_OUTPUT:
            return (_OUT, ins[0], outs[0], int(self._flat_index[outs[0]][outs[1]]))
        if op == ca.OP_CONST:
            return (_CONST, outs[0], f.instruction_constant(k))
        if op == ca.OP_TWICE:
            return (_TWICE, outs[0], ins[0])
        if op == ca.OP_IF_ELSE_ZERO:
            return (_IF_ZERO, outs[0], ins[0], ins[1])
        if op in _UNARY:
            return (_UN, outs[0], _UNARY[op], ins[0])
        if op in _BINARY:
            return (_BIN, outs[0], _BINARY[op], ins[0], ins[1])
        raise InputError(
            f"{f.name()}: CasADi operation {_OP_NAMES.get(op, op)} has no NumPy mapping; "
            f"use method='map'"
        )

    def __call__(self, **inputs) -> dict[str, np.ndarray]:
        args, n = _stack_inputs(self.function, inputs)
        work = np.empty((self._work_size, n))
        rows = list(work)  # one view per work variable, made once
        flat = [np.zeros((n, r * c)) for r, c in self._shapes_out]
        # Columns of the stacked inputs (each a contiguous row of the transposed input).
        columns = [np.ascontiguousarray(a.T) for a in args]
        with np.errstate(all="ignore"):  # as CasADi: inf/nan propagate silently
            for ins in self._program:
                kind = ins[0]
                if kind == _BIN:
                    ins[2](rows[ins[3]], rows[ins[4]], out=rows[ins[1]])
                elif kind == _UN:
                    ins[2](rows[ins[3]], out=rows[ins[1]])
                elif kind == _IN:
                    rows[ins[1]][:] = columns[ins[2]][ins[3]]
                elif kind == _OUT:
                    flat[ins[2]][:, ins[3]] = rows[ins[1]]
                elif kind == _CONST:
                    rows[ins[1]][:] = ins[2]
                elif kind == _TWICE:
                    np.multiply(rows[ins[2]], 2.0, out=rows[ins[1]])
                else:  # _IF_ZERO: c ? x : 0, exactly 0 even where x is not finite
                    rows[ins[1]][:] = np.where(rows[ins[2]] != 0.0, rows[ins[3]], 0.0)
        return {
            name: values.reshape(n, r, c)
            for name, values, (r, c) in zip(self.name_out, flat, self._shapes_out, strict=True)
        }


def _stack_inputs(f: ca.Function, inputs: Mapping[str, object]) -> tuple[list[np.ndarray], int]:
    """Inputs of ``f`` in its order as (n_sets, nnz) or (1, nnz) float arrays, and n_sets."""
    missing = [n for n in f.name_in() if n not in inputs]
    extra = [n for n in inputs if n not in f.name_in()]
    if missing or extra:
        raise InputError(
            f"{f.name()} takes inputs {f.name_in()}; missing {missing}, unexpected {extra}"
        )
    args, counts = [], set()
    for j, name in enumerate(f.name_in()):
        a = np.asarray(inputs[name], dtype=float)
        nnz = f.nnz_in(j)
        if a.ndim == 1:
            a = a[None, :]
        elif a.ndim == 2:
            counts.add(a.shape[0])
        if a.ndim != 2 or a.shape[1] != nnz:
            raise InputError(
                f"input {name!r} must have shape ({nnz},) or (n_sets, {nnz}), got "
                f"{np.shape(inputs[name])}"
            )
        args.append(a)
    if len(counts) > 1:
        raise InputError(f"stacked inputs disagree on the number of sets: {sorted(counts)}")
    n = counts.pop() if counts else 1
    if n == 0:
        raise InputError("no parameter sets given (n_sets = 0)")
    return args, n


class MappedFunction:
    """A CasADi function evaluated for many input sets by CasADi's own ``Function.map``.

    A mapped function takes and returns its arguments concatenated horizontally: input j as
    (nnz_j, n) and an (r, c) output as (r, n c), set k in columns k c .. (k + 1) c - 1. With
    dense outputs, that column-major (r, n c) block is, in memory, (n, c, r) in C order; it is
    evaluated straight into NumPy buffers (``Function.buffer``, no DM conversion) and
    transposed to (n, r, c). Building ``map(n)`` costs far more than one evaluation, so the
    mapped function of each n is kept.
    """

    def __init__(self, function: ca.Function, outputs: Sequence[str] | None = None) -> None:
        self.function = _sx_function(function, outputs, dense=True)
        self._mapped: dict[int, ca.Function] = {}

    def __call__(self, **inputs) -> dict[str, np.ndarray]:
        f = self.function
        args, n = _stack_inputs(f, inputs)
        if n not in self._mapped:
            self._mapped[n] = f.map(n)
        # (n, nnz) in C order is the column-major (nnz, n) the mapped input expects.
        columns = [np.broadcast_to(a, (n, a.shape[1])) for a in args]
        results = call_into_numpy(self._mapped[n], columns)
        if results is None:
            raise RuntimeError(f"CasADi evaluation of {f.name()} failed")
        return {
            name: np.ascontiguousarray(
                r.reshape(n, f.size2_out(j), f.size1_out(j)).transpose(0, 2, 1)
            )
            for j, (name, r) in enumerate(zip(f.name_out(), results, strict=True))
        }


def call_into_numpy(function: ca.Function, args: Sequence[np.ndarray]) -> list[np.ndarray] | None:
    """One evaluation of ``function`` from NumPy inputs straight into NumPy outputs.

    ``Function.buffer`` hands CasADi the arrays' memory: converting to and from DM costs
    about 2 us per number, milliseconds for a time history.

    Parameters
    ----------
    function : casadi.Function
        Any CasADi function with dense outputs (an integrator, a mapped function).
    args : sequence of numpy.ndarray
        args[j] holds the nonzeros of input j in CasADi's (column-major) order, any shape.

    Returns
    -------
    list of numpy.ndarray or None
        Output j as an (size2_out(j), size1_out(j)) array: the transpose, in C order, of the
        column-major output, so a time history comes back one row per output time. None when
        CasADi only sets an error code.

    Raises
    ------
    RuntimeError
        A failure CasADi reports with a message (a solver's), as the usual call does.
    ValueError
        An input of the wrong size, or an output that is not dense.
    """
    buffer, evaluate = function.buffer()
    inputs = [np.ascontiguousarray(a, dtype=float).reshape(-1) for a in args]
    for j, a in enumerate(inputs):
        if a.size != function.nnz_in(j):
            raise ValueError(f"{function.name()}: input {j} needs {function.nnz_in(j)} numbers")
        buffer.set_arg(j, memoryview(a))
    results = []
    for j in range(function.n_out()):
        if not function.sparsity_out(j).is_dense():
            raise ValueError(f"{function.name()}: output {j} is not dense")
        results.append(np.empty((function.size2_out(j), function.size1_out(j))))
        buffer.set_res(j, memoryview(results[-1].reshape(-1)))
    evaluate()
    return results if buffer.ret() == 0 else None


def evaluate_many(
    function: ca.Function,
    inputs: Mapping[str, object],
    *,
    outputs: Sequence[str] | None = None,
    method: str = "numpy",
) -> dict[str, np.ndarray]:
    """Evaluate ``function`` for many input sets: {output name: (n_sets, rows, cols)}.

    inputs: name -> (nnz,) (same for every set) or (n_sets, nnz); outputs: names to compute
    (default all); method: "numpy" (vectorised replay of the SX algorithm) or "map" (CasADi).
    """
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    kind = MappedFunction if method == "map" else VectorisedFunction
    return kind(function, outputs)(**inputs)


@cache
def _generated(n_units: int, name: str, outputs: tuple[str, ...], method: str):
    """The evaluator of a generated function (kept: compiling or mapping it costs more than
    evaluating it)."""
    kind = MappedFunction if method == "map" else VectorisedFunction
    return kind(generated_function(n_units, name), outputs)


def evaluate_generated(n_units: int, name: str, **inputs) -> dict[str, np.ndarray]:
    """Generated function ``name`` over many samples by the cached NumPy replay, shaped like
    ``VehicleModel.evaluate``: inputs (n, k) per sample or (k,) shared; outputs (n,) for
    scalars, (n, k) for vectors."""
    f = generated_function(n_units, name)
    out = _generated(n_units, name, tuple(f.name_out()), "numpy")(**inputs)
    result = {}
    for key, value in out.items():
        flat = value.reshape(value.shape[0], -1)
        result[key] = flat[:, 0] if flat.shape[1] == 1 else flat
    return result


def _parameter_sets(n_units: int, P) -> np.ndarray:
    P = np.asarray(P, dtype=float)
    n_params = len(parameter_layout(n_units).names)
    if P.ndim != 2 or P.shape[1] != n_params or P.shape[0] == 0:
        raise InputError(
            f"P must have shape (n_sets, {n_params}) for {n_units} units "
            f"(ordering of model.parameter_vector), got {P.shape}"
        )
    return P


def _generated_many(n_units, name, P, outputs, method) -> dict[str, np.ndarray]:
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    return _generated(n_units, name, tuple(outputs), method)(p=_parameter_sets(n_units, P))


def batch_matrices(
    n_units: int, P, *, names: Sequence[str] = MATRIX_NAMES, method: str = "numpy"
) -> dict[str, np.ndarray]:
    """Mass, damping and stiffness matrices of many parameter sets in one call.

    Parameters
    ----------
    n_units : int
        Number of units N of the topology.
    P : array_like, shape (n_sets, n_parameters)
        Parameter sets in the generated ordering (SI; ``model.parameter_vector``, positions by
        name from ``model.parameter_layout``).
    names : sequence of str
        The matrices to evaluate (fewer is faster): "M", "C", "K" (3+N, 3+N), "K_road",
        "C_road" (3+N, N).
    method : str
        "numpy" (vectorised replay of the SX algorithm) or "map" (CasADi's Function.map).

    Returns
    -------
    dict of str to numpy.ndarray
        Each selected matrix stacked over the sets, shape (n_sets, ...) [SI].
    """
    return _generated_many(n_units, "matrices", P, names, method)


def batch_state_space(n_units: int, P, *, method: str = "numpy") -> tuple[np.ndarray, np.ndarray]:
    """(A (n_sets, nx, nx), B (n_sets, nx, 2N)) of x' = A x + B [h; h_dot] per row of P."""
    out = _generated_many(n_units, "state_space", P, ("A", "B"), method)
    return out["A"], out["B"]


def batch_output_matrices(
    n_units: int, P, *, names: Sequence[str], method: str = "numpy"
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Generated linear outputs per parameter set (``VehicleModel.output_matrices``, batched).

    Parameters
    ----------
    n_units : int
        Number of suspension units N.
    P : array_like
        (n_sets, len(PARAMETERS)) parameter sets in the generated ordering (SI).
    names : sequence of str
        Outputs of the generated ``LINEAR_OUTPUTS`` (body_point, travel, travel_rate,
        tire_deflection [m, m/s], tire_spring_load, tire_load [N]).
    method : {"numpy", "map"}
        Evaluation method (see :func:`evaluate_many`).

    Returns
    -------
    dict
        name -> (C (n_sets, N, 2(3+N)), D (n_sets, N, 2N)): y = C [q; q'] + D [h; h_dot].

    Raises
    ------
    InputError
        An unknown output name or a P of the wrong shape.
    """
    out = _generated_many(n_units, "output_matrices", P, ("C_out", "D_out"), method)
    order = load_topology(n_units).LINEAR_OUTPUTS
    unknown = [name for name in names if name not in order]
    if unknown:
        raise InputError(f"unknown linear outputs {unknown}; the model has {order}")
    rows = {name: slice(k * n_units, (k + 1) * n_units) for k, name in enumerate(order)}
    return {name: (out["C_out"][:, rows[name]], out["D_out"][:, rows[name]]) for name in names}


HARVESTER_FIELDS = tuple(f.name for f in dataclass_fields(Harvester))
"""Harvester fields held per unit in ``DesignBatch.electrical`` (every field of the type)."""


def unit_column(n_units: int, unit: int, field: str) -> int:
    """Column of p holding vehicle-file ``field`` of unit ``unit`` (0-based)."""
    return parameter_layout(n_units).column(UNIT_FIELD_PARAMETER[field], unit)


def body_column(n_units: int, field: str) -> int:
    """Column of p holding the body's vehicle-file ``field``."""
    return parameter_layout(n_units).column(BODY_FIELD_PARAMETER[field])


def harvester_fields(vehicle: Vehicle) -> np.ndarray:
    """(N, len(HARVESTER_FIELDS)) harvester fields per unit, NaN where a unit has none."""

    def value_of(h, f):
        return np.nan if h is None or getattr(h, f) is None else getattr(h, f)

    return np.array([[value_of(u.harvester, f) for f in HARVESTER_FIELDS] for u in vehicle.units])


@dataclass(frozen=True)
class DesignBatch:
    """Designs as arrays (building a Vehicle per design costs more than analysing it).

    p (n, len(PARAMETERS)) SI, generated ordering; load_share (n, N); electrical
    (n, N, len(HARVESTER_FIELDS)) holding each unit's harvester fields in SI (NaN on damper
    units and where the unit's harvester does not give the field); speed (n,) m/s;
    road_class (n,) ISO 8608 letters. Build one from vehicles with :meth:`of_vehicles`, from
    a sweep's samples with ``design.sweep.designs.design_batch``.
    """

    base: Vehicle
    p: np.ndarray
    load_share: np.ndarray
    electrical: np.ndarray
    speed: np.ndarray
    road_class: np.ndarray

    def __len__(self) -> int:
        return self.p.shape[0]

    def vehicle(self, i: int) -> Vehicle:
        """Design i as a Vehicle (same numbers as row i of the arrays)."""
        p, N = self.p[i], self.base.n_units
        body = Body(**{k: float(p[body_column(N, k)]) for k in BODY_FIELD_PARAMETER})
        units = []
        for j, u in enumerate(self.base.units):
            fields = {
                k: float(p[unit_column(N, j, k)])
                for k in UNIT_FIELD_PARAMETER
                if getattr(u, k) is not None  # stops stay absent where the base has none
            }
            h = u.harvester
            if h is not None:
                values = {
                    f: float(v)
                    for f, v in zip(HARVESTER_FIELDS, self.electrical[i, j], strict=True)
                    if getattr(h, f) is not None
                }
                h = replace(h, **values)
            units.append(replace(u, harvester=h, **fields))
        return replace(self.base, body=body, units=tuple(units))

    @classmethod
    def of_vehicles(cls, vehicles: Sequence[Vehicle], speed: float, road_class: str) -> DesignBatch:
        """The vehicles as a batch, each on the same road class and speed [m/s].

        Parameters
        ----------
        vehicles : sequence of Vehicle
            Designs of one structure: the same number of units, the same harvester kind on
            each unit (damper, linear or rotary; with or without inductance), stops on the
            same units and the same anti-roll bars (what ``vehicle(i)`` takes from the first).
        speed : float
            Speed V [m/s] of every design.
        road_class : str
            ISO 8608 class of every design.

        Returns
        -------
        DesignBatch

        Raises
        ------
        InputError
            If the vehicles differ in structure.
        """
        vehicles = list(vehicles)
        P = parameter_matrix(vehicles)
        if len({_structure(v) for v in vehicles}) > 1:
            raise InputError(
                "vehicles in one batch need the same harvester kind on each unit (with or "
                "without inductance), stops on the same units and the same anti-roll bars"
            )
        n = len(vehicles)
        return cls(
            base=vehicles[0],
            p=P,
            load_share=np.array([[u.load_share for u in v.units] for v in vehicles]),
            electrical=np.stack([harvester_fields(v) for v in vehicles]),
            speed=np.full(n, float(speed)),
            road_class=np.full(n, road_class, dtype=object),
        )


def _structure(vehicle: Vehicle) -> tuple:
    """What a batch holds once for all designs: per-unit harvester kind and stops, the bars."""
    units = tuple(
        (
            None if u.harvester is None else u.harvester.kind.name,
            u.harvester is not None and u.harvester.inductance is not None,
            u.has_stops,
        )
        for u in vehicle.units
    )
    return units, vehicle.anti_roll_bars


def parameter_matrix(vehicles: Sequence[Vehicle]) -> np.ndarray:
    """Stack of ``parameter_vector`` rows (n_vehicles, len(PARAMETERS)); all need the same N."""
    vehicles = list(vehicles)
    if not vehicles:
        raise InputError("no vehicles given")
    counts = {v.n_units for v in vehicles}
    if len(counts) > 1:
        raise InputError(f"vehicles in one batch need the same number of units, got {counts}")
    return np.stack([parameter_vector(v) for v in vehicles])


def batch_frequency_response(systems, omega, **kwargs) -> np.ndarray:
    """Frequency responses of many designs: H (n_designs, ny, nu, nw).

    systems: a sequence of ``control.StateSpace`` with equal dimensions (e.g.
    ``statespace.vehicle_state_space`` of each design) or a stacked (A, B, C, D) tuple
    (leading design axis, e.g. from :func:`batch_state_space` with chosen outputs).
    Keyword arguments go to :func:`regen_suspension.numerics.frf.frequency_response`.
    """
    from ..numerics.frf import frequency_response

    if isinstance(systems, tuple):
        return frequency_response(systems, omega, **kwargs)
    systems = list(systems)
    if not systems:
        raise InputError("no systems given")
    shapes = {(s.nstates, s.ninputs, s.noutputs) for s in systems}
    if len(shapes) > 1:
        raise InputError(f"systems in one batch need equal dimensions, got {sorted(shapes)}")
    stacked = tuple(np.stack([getattr(s, m) for s in systems]) for m in "ABCD")
    return frequency_response(stacked, omega, **kwargs)
