"""How close the modal frequency response can come to its write floor on this core.

    python -m benchmarks.frf_bound [--rounds 41]

The `frf` benchmark (14 states as outputs, 8 road inputs, 10 000 frequencies) is judged against
the time to write a fresh complex result of its size (the write floor). This script times the
parts no implementation of the modal sum can avoid, each against that floor, on one BLAS
thread: the real product of the residue rows with the kernels (112 x 15 by 15 x 20 000 on the
paper car, into a preallocated array), the same at the core's own GEMM rate (a 1000 x 1000
product), and the exact-structure shortcut (a quarter of the rows, the other three quarters
written from it by a real scale, cheaper than the exact j w fills). Random entries of the
right shapes: the time does not depend on the values. Standalone script (not part of
``python -m benchmarks``).
"""

from __future__ import annotations

import argparse
import os

import numpy as np
from threadpoolctl import threadpool_limits

from .harness import median_seconds
from .tasks import FRF_FREQUENCIES, paper_model, write_floor


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=41, help="timed calls per measurement")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds must be at least 1, got {args.rounds}")
    with threadpool_limits(limits=1):
        _report(args.rounds)
    return 0


def _report(rounds: int) -> None:
    rng = np.random.default_rng(0)
    nw = FRF_FREQUENCIES[0]
    _, B = paper_model().state_space
    n, n_inputs = B.shape
    # The modal sum's real product (numerics.frf._modal): a row per output/input pair (the n
    # states are the outputs), a term per eigenvalue and one for D.
    rows, terms = n * n_inputs, n + 1
    square = rng.random((2, 1000, 1000))
    square_out = np.empty((1000, 1000))
    peak = 2e9 / median_seconds(lambda: np.matmul(*square, out=square_out), 9)  # flop/s
    floor = write_floor((n, n_inputs, nw), rounds)
    coefficients, kernels = rng.random((rows, terms)), rng.random((terms, 2 * nw))
    out = np.empty((rows, 2 * nw))
    product = median_seconds(lambda: np.matmul(coefficients, kernels, out=out), rounds)
    quarter = out[: rows // 4]
    quarter_product = median_seconds(
        lambda: np.matmul(coefficients[: rows // 4], kernels, out=quarter), rounds
    )
    rest = np.empty((3,) + quarter.shape)
    fills = median_seconds(lambda: np.multiply(quarter, 1.5, out=rest), rounds)
    flops = 2 * rows * terms * 2 * nw
    print(f"1-minute load average {os.getloadavg()[0]:.2f}")
    print(f"write floor {floor * 1e3:.3f} ms; 1000 x 1000 GEMM {peak / 1e9:.1f} GFlop/s")
    print(
        f"full product {product * 1e3:.3f} ms = {product / floor:.2f} floors "
        f"({flops / product / 1e9:.1f} GFlop/s; at the GEMM rate {flops / peak / floor:.2f} floors)"
    )
    print(
        f"quarter product + fills {(quarter_product + fills) * 1e3:.3f} ms = "
        f"{(quarter_product + fills) / floor:.2f} floors "
        f"({quarter_product / floor:.2f} + {fills / floor:.2f})"
    )


if __name__ == "__main__":
    raise SystemExit(main())
