"""Evaluating one chunk of a sweep: design ids -> parameter values -> outputs, as columns.

A chunk is evaluated in one batched pass (:mod:`.designs`,
:mod:`regen_suspension.random_road.batch`, natural frequencies from the batched generated
matrices). BLAS/LAPACK run single-threaded inside, so the numbers are the same whether the
chunk runs in this process or on a Dask worker, and every operation acts on each design
separately, so a design's numbers do not depend on the chunk it is in."""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from ...errors import IllConditionedError
from ...linear.modes import MODES_RTOL, undamped_eigen
from ...model.batch import batch_matrices
from ...random_road.batch import FIELDS, RoadOptions, random_road_metrics
from .designs import DesignBatch, design_batch
from .lqr_batch import lqr_metrics
from .metrics import BODY_ACCELERATION_COLUMNS, OUTPUTS
from .sampling import design_columns
from .spec import SweepSpec


def natural_frequencies_hz(batch: DesignBatch) -> np.ndarray:
    """Undamped natural frequencies [Hz], ascending, (n, 3 + N): (K - Omega^2 M) phi = 0."""
    mats = batch_matrices(batch.base.n_units, batch.p, names=("M", "K"))
    # The solver and self-check of `modes`, frequencies only.
    solution = undamped_eigen(mats["M"], mats["K"], with_shapes=False)
    bad = np.flatnonzero(solution.failed)
    if bad.size:
        raise IllConditionedError(
            f"{bad.size} design(s) of the chunk (first: row {bad[0]}) have natural modes that "
            "are not resolvable: a stiffness matrix that is not positive definite (the body is "
            "unsupported, e.g. all units on one line) or masses and stiffnesses too different "
            f"in scale (eigen-residual bound above {MODES_RTOL:g}); change the parameter ranges"
        )
    return np.sqrt(solution.omega2) / (2.0 * np.pi)


def road_options(spec: SweepSpec) -> RoadOptions:
    return spec.road.road_options


def evaluate_designs(spec: SweepSpec, batch: DesignBatch) -> dict[str, np.ndarray]:
    """Output column -> values (n,) for the metrics the spec asks for."""
    N = batch.base.n_units
    out: dict[str, np.ndarray] = {}
    wanted = set(spec.metrics)
    if "natural_frequencies_hz" in wanted:
        f = natural_frequencies_hz(batch)
        out |= dict(zip(OUTPUTS["natural_frequencies_hz"].columns(N), f.T, strict=True))
    if "lqr_comparison" in wanted:
        out |= lqr_metrics(batch, road_options(spec), spec.lqr_weights)
    if wanted & set(FIELDS):
        road = random_road_metrics(batch, road_options(spec))
        for name in sorted(wanted & set(FIELDS)):
            values = road[name]
            if name == "rms_body_acceleration_m_s2":
                out |= dict(zip(BODY_ACCELERATION_COLUMNS, values.T, strict=True))
            elif values.ndim == 2:
                columns = OUTPUTS[name].columns(N)
                out |= dict(zip(columns[:-1], values.T, strict=True))
                out[columns[-1]] = values.max(axis=1)
            else:
                out[name] = values
    return {c: np.ascontiguousarray(out[c]) for c in spec.output_columns}


def evaluate_chunk(spec: SweepSpec, chunk: int) -> dict[str, np.ndarray]:
    """Every result column of chunk ``chunk``: design_id, the parameters, the outputs."""
    ids = spec.chunk_range(chunk)
    with threadpool_limits(limits=1):
        columns = design_columns(spec, ids)
        outputs = evaluate_designs(spec, design_batch(spec, columns))
    return {"design_id": np.arange(ids.start, ids.stop, dtype=np.int64), **columns, **outputs}


def result_schema(spec: SweepSpec):
    """pyarrow schema of the results: design_id, parameters (string for road_class), outputs."""
    import pyarrow as pa

    fields = [pa.field("design_id", pa.int64(), nullable=False)]
    for p in spec.parameters:
        kind = pa.string() if p.target == "road_class" else pa.float64()
        fields.append(pa.field(p.name, kind, nullable=False))
    fields += [pa.field(c, pa.float64(), nullable=False) for c in spec.output_columns]
    return pa.schema(fields)
