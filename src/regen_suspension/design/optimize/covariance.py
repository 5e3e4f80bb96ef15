"""Random-road covariances as CasADi expressions of the parameter vector p (exact derivatives).

This is :func:`regen_suspension.random_road.output_covariance` written symbolically: the same
road model (``road_system``), the same quasi-static vehicle realisation
(:mod:`regen_suspension.model.state_space`) and the same ISO 2631-1 weighting realisations
(``comfort.weighting_realisation``), in the same series connection. Only the vehicle block
depends on p; it comes from the generated ``state_space`` and ``matrices`` functions called on
a CasADi MX p, so no model equation is restated here.

The series system is block lower-triangular: the road drives the vehicle, both drive each
weighting filter. Its covariance equation A P + P A^T + q B B^T = 0 is therefore solved block
by block (road first, a constant; then vehicle x road, vehicle, and each weighting against
the blocks before it), each block a Sylvester equation A_i X + X A_j^T + R = 0. Against a
constant block (road, filters) it is solved by Bartels-Stewart on that block's real Schur
form (a few small solves); the vehicle's own block as a Lyapunov equation in the n (n + 1)/2
unknowns of its lower triangle. Every solve is a CasADi linear solve, which CasADi
differentiates exactly (the adjoint is the transposed solve). The tests compare the result
with ``output_covariance`` output by output.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np
from scipy.linalg import schur, solve_continuous_lyapunov
from scipy.sparse import coo_matrix

from ...model import VehicleModel, generated_function, load_topology
from ...numerics.comfort import weighting_realisation
from ...random_road import RoadModel

_LINSOL = "lapackqr"  # dense QR: small blocks; far faster here than CasADi's lapacklu


def parameter_index(model: VehicleModel, symbol: str) -> int:
    """Position of the generated parameter ``symbol`` (e.g. "C_1") in p, looked up by name."""
    return load_topology(model.n_units).PARAMETERS.index(symbol)


def _sylvester(A1, A2, R):
    """X with A1 X + X A2^T + R = 0 (column-major vec, one linear solve)."""
    n1, n2 = A1.shape[0], A2.shape[0]
    M = ca.kron(ca.DM.eye(n2), A1) + ca.kron(A2, ca.DM.eye(n1))
    return ca.reshape(ca.solve(M, -ca.vec(R), _LINSOL), n1, n2)


@lru_cache(maxsize=8)
def _lyapunov_operator(n: int) -> tuple[ca.DM, list[int], list[int]]:
    """Constant pieces of A X + X A^T on symmetric X in its lower-triangle unknowns x:
    G with vec(M) = G vec(A) for the operator matrix M (x -> lower triangle of A X + X A^T),
    the positions of the lower triangle in vec(X), and x's index of every entry of vec(X)."""
    pairs = [(i, j) for j in range(n) for i in range(j, n)]
    index = {}
    for k, (i, j) in enumerate(pairs):
        index[(i, j)] = index[(j, i)] = k
    nk = len(pairs)
    rows, cols = [], []
    for k, (i, j) in enumerate(pairs):
        for m in range(n):
            # (A X)_ij = sum_m A_im X_mj, (X A^T)_ij = sum_m X_im A_jm (column-major vec)
            rows += [k + nk * index[(m, j)], k + nk * index[(i, m)]]
            cols += [i + n * m, j + n * m]
    G = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(nk * nk, n * n)).tocsc()
    sparsity = ca.Sparsity(G.shape[0], G.shape[1], G.indptr.tolist(), G.indices.tolist())
    lower = [i + n * j for i, j in pairs]
    full = [index[(i, j)] for j in range(n) for i in range(n)]
    return ca.DM(sparsity, G.data.tolist()), lower, full


def _lyapunov(A, R):
    """Symmetric X with A X + X A^T + R = 0 (R symmetric), solved in the n (n + 1) / 2
    unknowns of X's lower triangle: half the unknowns and an eighth of the LU work of the
    kron form, and the operator matrix is one constant sparse product with vec(A)."""
    n = A.shape[0]
    G, lower, full = _lyapunov_operator(n)
    nk = len(lower)
    M = ca.reshape(ca.mtimes(G, ca.vec(A)), nk, nk)
    x = ca.solve(M, -ca.vec(R)[lower], _LINSOL)
    return ca.reshape(x[full], n, n)


class _ConstantSchur:
    """Real Schur form A2 = U T U^T of a constant matrix, for Sylvester equations
    A1 X + X A2^T + R = 0 against it (Bartels-Stewart): with Y = X U, A1 Y + Y T^T + R U = 0,
    solved column block by column block (1 or 2 columns, T quasi-triangular) from the last,
    so a few small solves replace one of size n1 n2."""

    def __init__(self, A2: np.ndarray) -> None:
        T, U = schur(np.asarray(A2, dtype=float), output="real")
        self.T, self.U = T, U
        n = T.shape[0]
        blocks, k = [], 0
        while k < n:
            size = 2 if k + 1 < n and T[k + 1, k] != 0.0 else 1
            blocks.append((k, size))
            k += size
        self.blocks = blocks[::-1]

    def solve(self, A1, R):
        T, n = self.T, self.T.shape[0]
        n1 = A1.shape[0]
        RU = ca.mtimes(R, ca.DM(self.U))
        later: list[ca.MX] = []  # solved columns k + size .. n - 1, in order
        for k, size in self.blocks:
            rhs = RU[:, k : k + size]
            coupling = T[k : k + size, k + size :]
            if np.any(coupling != 0.0):
                rhs = rhs + ca.mtimes(ca.horzcat(*later), ca.DM(coupling.T))
            # A1 Y_k + Y_k T_kk^T + rhs = 0
            Y = _sylvester(A1, ca.DM(T[k : k + size, k : k + size]), rhs)
            later = [Y[:, j] for j in range(size)] + later
        Y = ca.horzcat(*later) if n else ca.MX(n1, 0)
        return ca.mtimes(Y, ca.DM(self.U.T))


class SymbolicCovariance:
    """Second moments of the random-road outputs of ``model`` as functions of an MX p.

    ``p`` is an MX column (the generated parameter layout); the vehicle's geometry (unit
    positions) is taken from ``model`` and must not depend on p. ``road`` is the road model
    (``random_road.road_system``), ``weightings`` the (output, weighting) pairs to put in
    series, as in ``output_covariance``. Only bounded outputs are meaningful: the white
    feedthrough and random-walk parts are not represented (the caller checks boundedness with
    the numeric reference).
    """

    def __init__(self, model: VehicleModel, road: RoadModel, p: ca.MX, weightings) -> None:
        self.model = model
        self.p = p
        N, n = model.n_units, model.n_dofs
        self.N, self.n = N, n
        ss = generated_function(N, "state_space")(p=p)
        mats = generated_function(N, "matrices")(p=p)
        A, B = ss["A"], ss["B"]
        E = ca.vertcat(ca.solve(mats["K"], mats["K_road"], _LINSOL), ca.MX(n, N))  # static response
        self.k_tire = [mats["K_road"][3 + i, i] for i in range(N)]
        self.c_tire = [mats["C_road"][3 + i, i] for i in range(N)]
        self._A, self._B, self._E = A, B, E

        sys = road.system
        At, Bt, Ct, Dt = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        self._Ctv, self._Cth, self._Dtv = Ct[:N], Ct[N:], Dt[:N]
        self.q = road.intensity
        B_qs = B[:, N : 2 * N] - E  # quasi-static: hdot enters through B_hdot - E
        # Blocks in solution order: road, vehicle, weightings.
        self._blocks = [ca.DM(At), A]
        self._inputs = [ca.DM(Bt), ca.mtimes(B_qs, ca.DM(self._Dtv))]
        self._coupling = {(1, 0): ca.mtimes(B_qs, ca.DM(self._Ctv))}
        self._weighted: dict[str, int] = {}
        self._out_rows: dict[str, tuple] = {}
        for output, weighting in weightings:
            Aw, Bw, Cw, Dw = (ca.DM(np.asarray(m)) for m in weighting_realisation(weighting))
            c_v, c_r, d = self._vehicle_row(output)
            i = len(self._blocks)
            self._blocks.append(Aw)
            self._inputs.append(ca.mtimes(Bw, d))
            self._coupling[(i, 1)] = ca.mtimes(Bw, c_v)
            self._coupling[(i, 0)] = ca.mtimes(Bw, c_r)
            self._weighted[f"{output}_{weighting}"] = i
            self._out_rows[f"{output}_{weighting}"] = (Dw, c_v, c_r, Cw, i)
        self._P = self._solve()

    # --- the vehicle's outputs (statespace._output_matrices, in quasi-static coordinates) ---

    def _absolute_row(self, name: str):
        """(c, d_h, d_hdot) of a vehicle output in absolute coordinates (statespace docs)."""
        model, N, n = self.model, self.N, self.n
        A, B = self._A, self._B
        nx = A.shape[0]
        eye = ca.DM.eye(nx)
        zero = ca.DM(1, N)
        dofs = list(model.dofs)
        base, _, tail = name.rpartition("_")
        if name in dofs:
            return eye[dofs.index(name), :], zero, zero
        if name.endswith("_rate") and name[: -len("_rate")] in dofs:
            return eye[n + dofs.index(name[: -len("_rate")]), :], zero, zero
        if name in ("heave_acc", "roll_acc", "pitch_acc"):
            r = n + ("heave_acc", "roll_acc", "pitch_acc").index(name)
            return A[r, :], B[r, :N], B[r, N:]
        u = int(tail) - 1
        e_l = ca.DM(1, N)
        e_l[u] = 1.0
        if base == "body_acc":
            T = ca.DM(model.body_point_matrix[u : u + 1])
            return (
                ca.mtimes(T, A[n : 2 * n, :]),
                ca.mtimes(T, B[n : 2 * n, :N]),
                ca.mtimes(T, B[n : 2 * n, N:]),
            )
        if base == "unsprung_acc":
            return A[n + 3 + u, :], B[n + 3 + u, :N], B[n + 3 + u, N:]
        Dm = ca.DM(model.deflection_matrix[u : u + 1])
        if base == "travel":
            return ca.horzcat(Dm, ca.DM(1, n)), zero, zero
        if base == "travel_rate":
            return ca.horzcat(ca.DM(1, n), Dm), zero, zero
        deflection = -eye[3 + u, :]
        if base == "tire_deflection":
            return deflection, e_l, zero
        k, c = self.k_tire[u], self.c_tire[u]
        if base == "tire_load":
            return k * deflection, k * e_l, zero
        if base == "tire_load_total":
            return k * deflection - c * eye[n + 3 + u, :], k * e_l, c * e_l
        raise KeyError(f"no output {name!r}")

    def _vehicle_row(self, name: str):
        """(vehicle part, road part, white part) of the series system's output row."""
        c, d_h, d_hd = self._absolute_row(name)
        d_h = d_h + ca.mtimes(c, self._E)  # quasi-static: y = C x~ + (C E + D_h) h + ...
        c_r = ca.mtimes(d_hd, ca.DM(self._Ctv)) + ca.mtimes(d_h, ca.DM(self._Cth))
        return c, c_r, ca.mtimes(d_hd, ca.DM(self._Dtv))

    # --- covariance, block by block ---

    def _solve(self) -> dict:
        blocks, inputs, coupling, q = self._blocks, self._inputs, self._coupling, self.q
        P: dict[tuple[int, int], ca.MX] = {}

        def get(i, j):
            return P[(i, j)] if i >= j else P[(j, i)].T

        At, Bt = np.asarray(blocks[0]), np.asarray(inputs[0])
        P[(0, 0)] = ca.DM(solve_continuous_lyapunov(At, -q * Bt @ Bt.T))  # constant road
        # Every block but the vehicle's is constant: solve against its Schur form.
        schurs = {i: _ConstantSchur(b) for i, b in enumerate(blocks) if isinstance(b, ca.DM)}
        for i in range(1, len(blocks)):
            for j in range(i + 1):
                R = q * ca.mtimes(inputs[i], inputs[j].T)
                for k in range(i):
                    if (i, k) in coupling:
                        R = R + ca.mtimes(coupling[(i, k)], get(k, j))
                for k in range(j):
                    if (j, k) in coupling:
                        R = R + ca.mtimes(get(i, k), coupling[(j, k)].T)
                if j in schurs:
                    X = schurs[j].solve(blocks[i], R)
                elif i in schurs:  # transposed: A_j X^T + X^T A_i^T + R^T = 0
                    X = schurs[i].solve(blocks[j], R.T).T
                elif i == j:
                    X = _lyapunov(blocks[i], R)
                else:
                    X = _sylvester(blocks[i], blocks[j], R)
                P[(i, j)] = 0.5 * (X + X.T) if i == j else X
        return P

    def _row(self, name: str) -> dict[int, ca.MX]:
        """The output row of ``name`` split by block: {block index: row}."""
        if name in self._out_rows:
            Dw, c_v, c_r, Cw, i = self._out_rows[name]
            return {0: ca.mtimes(Dw, c_r), 1: ca.mtimes(Dw, c_v), i: Cw}
        if name.startswith("hdot_"):
            u = int(name.rpartition("_")[2]) - 1
            return {0: ca.DM(self._Ctv[u : u + 1])}
        c_v, c_r, _ = self._vehicle_row(name)
        return {0: c_r, 1: c_v}

    def covariance(self, a, b) -> ca.MX:
        """E[y_a y_b] for output names (or {name: coefficient} combinations)."""
        ra, rb = self._combo(a), self._combo(b)
        total = ca.MX(0)
        for i, x in ra.items():
            for j, y in rb.items():
                P = self._P[(i, j)] if i >= j else self._P[(j, i)].T
                total = total + ca.mtimes(ca.mtimes(x, P), y.T)
        return total

    def variance(self, a) -> ca.MX:
        return self.covariance(a, a)

    def _combo(self, combo) -> dict[int, ca.MX]:
        items = {combo: 1.0}.items() if isinstance(combo, str) else dict(combo).items()
        rows: dict[int, ca.MX] = {}
        for name, coef in items:
            for i, r in self._row(name).items():
                rows[i] = rows[i] + coef * r if i in rows else coef * r
        return rows
