"""The derived model of an N-unit vehicle: everything the code generator emits.

Linear equations M q'' + C q' + K q = K_road h + C_road h' come from the Newton-Euler residuals
(:mod:`newton`) by reading off coefficients; tests prove them equal to Lagrange's
(:mod:`lagrange`) and, in the paper's special case, to the paper's Eq. 9 (:mod:`paper_form`).
With inerters M is not diagonal, so first-order forms are kept as "M times acceleration equals
a right-hand side" (:class:`FirstOrder`); the generated code solves M numerically.
Energy terms follow MODEL.md (both splits).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from . import linear, newton
from .ramp import Ramp
from .symbols import ModelSymbols

# Outputs linear in (q, q', h, h'), in the row order of ``output_matrices`` (N rows each).
LINEAR_OUTPUTS = (
    "body_point",
    "travel",
    "travel_rate",
    "tire_deflection",
    "tire_spring_load",
    "tire_load",
)


def linear_coefficients(res: sp.Matrix, s: ModelSymbols) -> dict[str, sp.Matrix]:
    """Split residual(q, q', q'', h, h') = M q'' + C q' + K q - K_road h - C_road h'."""
    out, rest = _coefficients(res, s)
    if rest != sp.zeros(*rest.shape):
        raise ValueError("residuals have terms free of the motion and road variables")
    return out


def _coefficients(res: sp.Matrix, s: ModelSymbols) -> tuple[dict[str, sp.Matrix], sp.Matrix]:
    groups = {"M": s.qdd, "C": s.qd, "K": s.q, "K_road": s.h, "C_road": s.hd}
    variables = [v for group in groups.values() for v in group]
    A, rest = linear.linear_coefficients(res, variables)
    out, start = {}, 0
    for name, group in groups.items():
        block = A[:, start : start + len(group)]
        out[name] = -block if name.endswith("_road") else block
        start += len(group)
    return out, rest


@dataclass(frozen=True)
class FirstOrder:
    """x' = [upper; M^-1 rhs; lower]: rows above and below the solved mechanical block.

    With ``update`` = (R, e), the mass block is M + R^T diag(e)^2 R (R rows r_i, one rank-one
    term e_i^2 r_i r_i^T each): the generated code then solves M and the small capacitance
    system of the update (Woodbury), so a vehicle whose numbers are known folds M's
    factorisation away and only the update stays symbolic.
    """

    upper: sp.Matrix
    mass: sp.Matrix
    rhs: sp.Matrix
    lower: sp.Matrix | None = None
    update: tuple[sp.Matrix, sp.Matrix] | None = None


def quadratic_form(matrix: sp.Matrix, v: sp.Matrix) -> sp.Expr:
    """v^T matrix v / 2, summed over the nonzero entries (a SymPy matrix product of symbolic
    entries costs far more)."""
    terms = [
        matrix[i, j] * v[i] * v[j]
        for i in range(matrix.rows)
        for j in range(matrix.cols)
        if matrix[i, j] != 0
    ]
    return sp.Add(*terms) / 2


def apply(matrix: sp.Matrix, v: sp.Matrix) -> sp.Matrix:
    """matrix v, each row summed over the nonzero entries once (see :func:`quadratic_form`)."""
    return sp.Matrix(
        [
            sp.Add(*(matrix[i, j] * v[j] for j in range(matrix.cols) if matrix[i, j] != 0))
            for i in range(matrix.rows)
        ]
    )


def _stack(*blocks: sp.Matrix) -> sp.Matrix:
    return sp.Matrix.hstack(*blocks)


@dataclass(frozen=True)
class DerivedModel:
    """Symbolic model of ``n`` units; all matrices are SymPy matrices in ``symbols.parameters``."""

    n: int

    @cached_property
    def symbols(self) -> ModelSymbols:
        return ModelSymbols(self.n)

    @cached_property
    def matrices(self) -> dict[str, sp.Matrix]:
        """M, C, K ((3+n) x (3+n)), K_road, C_road ((3+n) x n), SI units."""
        return linear_coefficients(newton.residuals(self.symbols), self.symbols)

    @cached_property
    def gravity_force(self) -> sp.Matrix:
        """Generalised force of the weight (N, N m): K q_static = gravity_force.

        Read off the constant part of the residuals written from the unloaded state.
        """
        s = self.symbols
        # Both residuals are built term by term alike, so their difference is the weight alone
        # (like terms cancel without expansion); it must be free of the motion and road.
        weight = newton.residuals(s, gravity=True) - newton.residuals(s)
        coefficients, rest = _coefficients(weight, s)
        for name, block in coefficients.items():
            if block != sp.zeros(*block.shape):
                raise ValueError(f"the weight changed the {name} matrix")
        return -rest

    @cached_property
    def state(self) -> sp.Matrix:
        """First-order state x = [q; q'] (2 (3+n))."""
        return sp.Matrix.vstack(self.symbols.q, self.symbols.qd)

    @cached_property
    def road(self) -> sp.Matrix:
        """Road input u = [h; h'] (m, m/s)."""
        return sp.Matrix.vstack(self.symbols.h, self.symbols.hd)

    @cached_property
    def state_space(self) -> dict[str, FirstOrder]:
        """x' = A x + B u with u = [h; h']: A = [0 I; M^-1 [-K -C]], B = [0; M^-1 [K_r C_r]]."""
        m = self.matrices
        nq, n = m["M"].rows, self.n
        return {
            "A": FirstOrder(_stack(sp.zeros(nq), sp.eye(nq)), m["M"], _stack(-m["K"], -m["C"])),
            "B": FirstOrder(sp.zeros(nq, 2 * n), m["M"], _stack(m["K_road"], m["C_road"])),
        }

    @cached_property
    def dynamics(self) -> FirstOrder:
        """x' = f(x, h, h') of the damper model."""
        m, s = self.matrices, self.symbols
        rhs = sp.Matrix.hstack(m["K_road"], m["C_road"], -m["C"], -m["K"])
        return FirstOrder(s.qd, m["M"], apply(rhs, sp.Matrix.vstack(s.h, s.hd, s.qd, s.q)))

    @cached_property
    def energy(self) -> dict[str, sp.Matrix]:
        """Energies (J) and per-unit powers (W) of the damper model at state x, road h, h'.

        Paper split (Eq. 10): Pi = q^T K q / 2, input P_l = z_l' (k_l h_l + c_l h_l'), tire
        dissipation c_l z_l'^2. Physical split (MODEL.md): Pi = sum K (MR s)^2/2 + bars
        k (s_i - s_j)^2/2 + k (z - h)^2/2, road power h_l' (k_l (h_l - z_l) + c_l (h_l' - z_l')),
        tire loss c_l (z_l' - h_l')^2. The kinetic energy q'^T M q'/2 includes the inerters.
        ``load_share`` R/(R + r) splits the harvester dissipation into load and coil.
        """
        s, m = self.symbols, self.matrices
        u = s.unit
        ext, rate = s.extension(s.q), s.extension(s.qd)
        z, zd = s.unsprung(s.q), s.unsprung(s.qd)
        share = self.load_share
        harvester = [C * (mr * v) ** 2 for C, mr, v in zip(u["C"], u["MR"], rate, strict=True)]
        spring = [K * (mr * e) ** 2 / 2 for K, mr, e in zip(u["K"], u["MR"], ext, strict=True)]
        bars = [k * (ext[i] - ext[j]) ** 2 / 2 for (i, j), k in s.bars.items()]
        road = [
            hd * (k * (h - zl) + c * (hd - zdl))
            for k, c, h, hd, zl, zdl in zip(u["k"], u["c"], s.h, s.hd, z, zd, strict=True)
        ]
        return {
            "kinetic": sp.Matrix([quadratic_form(m["M"], s.qd)]),
            "potential_paper": sp.Matrix([quadratic_form(m["K"], s.q)]),
            "potential_physical": sp.Matrix(
                [
                    sum(spring)
                    + sum(bars)
                    + sum(k * (a - h) ** 2 / 2 for k, a, h in zip(u["k"], z, s.h, strict=True))
                ]
            ),
            "input_power_paper": sp.Matrix(
                [
                    v * (k * h + c * hd)
                    for v, k, c, h, hd in zip(zd, u["k"], u["c"], s.h, s.hd, strict=True)
                ]
            ),
            "tire_dissipation_paper": sp.Matrix(
                [c * v**2 for c, v in zip(u["c"], zd, strict=True)]
            ),
            "road_power_physical": sp.Matrix(road),
            "tire_loss_physical": sp.Matrix(
                [c * (v - hd) ** 2 for c, v, hd in zip(u["c"], zd, s.hd, strict=True)]
            ),
            "harvester_dissipation": sp.Matrix(harvester),
            "harvested_power": sp.Matrix([w * p for w, p in zip(share, harvester, strict=True)]),
            "coil_loss": sp.Matrix([(1 - w) * p for w, p in zip(share, harvester, strict=True)]),
        }

    # --- outputs: what every consumer reads instead of restating a formula ------------------
    @cached_property
    def outputs(self) -> dict[str, sp.Matrix]:
        """Per-unit outputs of the linear model at (x, h, h'), one N-vector each (SI).

        The :data:`LINEAR_OUTPUTS` (linear in q, q', h, h') and ``harvested_power``:
        body_point Z_l = z + y_l theta_X - x_l theta_Y (m, Eq. 3); travel s_l = Z_l - z_l,
        the suspension extension at the wheel (m); travel_rate s_l' (m/s); tire_deflection
        h_l - z_l (m, compression positive); tire_spring_load k_l (h_l - z_l) and tire_load
        k_l (h_l - z_l) + c_l (h_l' - z_l') (N, dynamic: about the static load);
        harvested_power (W) as in :attr:`energy`.
        """
        s = self.symbols
        linear = {
            "body_point": s.body_point(s.q),
            "travel": s.extension(s.q),
            "travel_rate": s.extension(s.qd),
            "tire_deflection": newton.tire_deflections(s),
            "tire_spring_load": newton.tire_spring_forces(s),
            "tire_load": newton.linear_tire_forces(s),
        }
        out = {name: sp.Matrix(rows) for name, rows in linear.items()}
        return out | {"harvested_power": self.energy["harvested_power"]}

    @cached_property
    def output_matrices(self) -> dict[str, sp.Matrix]:
        """C_out, D_out of the stacked :data:`LINEAR_OUTPUTS`: y = C_out x + D_out [h; h']."""
        stacked = sp.Matrix.vstack(*(self.outputs[name] for name in LINEAR_OUTPUTS))
        A, rest = linear.linear_coefficients(stacked, [*self.state, *self.road])
        if rest != sp.zeros(*rest.shape):
            raise ValueError("the linear outputs have terms free of the state and road")
        nx = len(self.state)
        return {"C_out": A[:, :nx], "D_out": A[:, nx:]}

    @cached_property
    def load_share(self) -> sp.Matrix:
        """Per-unit share R/(R + r) of harvester dissipation collected in the load (input)."""
        return sp.Matrix([sp.Symbol(f"share_{i}", real=True) for i in range(1, self.n + 1)])

    # --- RL-circuit model (paper Eq. 15, capacitor neglected) ----------------------------------
    @cached_property
    def circuit_state(self) -> sp.Matrix:
        """x_e = [q; q'; I] (2 (3+n) + n): coil currents appended."""
        return sp.Matrix.vstack(self.state, self.symbols.current)

    @cached_property
    def circuit_state_space(self) -> dict[str, FirstOrder]:
        """x_e' = A x_e + B u, u = [h; h']. C_l in p is any mechanical damping in parallel."""
        s = self.symbols
        nq, n = len(s.q), self.n
        nx = len(self.circuit_state)
        columns = [*self.circuit_state, *self.road]
        # M q'' = -(the residual's other terms), linear in x_e and u: one split of all.
        mech, free = linear.linear_coefficients(
            newton.residuals(s, with_circuit=True), [*s.qdd, *columns]
        )
        mass, mech_ab = mech[:, :nq], -mech[:, nq:]
        # L I' = Bl MR s' - (R + r) I: each current rate is its row divided by L (diagonal).
        elec, free_e = linear.linear_coefficients(
            newton.circuit_residuals(s), [*s.current_rate, *columns]
        )
        lead, elec_ab = elec[:, :n], -elec[:, n:]
        if free != sp.zeros(*free.shape) or free_e != sp.zeros(*free_e.shape):
            raise ValueError("circuit dynamics must be linear and homogeneous")
        if not lead.is_diagonal():
            raise ValueError("expected one current rate per circuit equation")
        elec_ab = sp.diag(*[1 / lead[i, i] for i in range(n)]) * elec_ab
        upper = _stack(sp.zeros(nq), sp.eye(nq), sp.zeros(nq, n))
        return {
            "A": FirstOrder(upper, mass, mech_ab[:, :nx], elec_ab[:, :nx]),
            "B": FirstOrder(sp.zeros(nq, 2 * n), mass, mech_ab[:, nx:], elec_ab[:, nx:]),
        }

    @cached_property
    def circuit_energy(self) -> dict[str, sp.Matrix]:
        """Magnetic energy L I^2/2 (J), Joule loss in the coil r I^2 and power in the load R I^2
        (W), and the mechanical power Bl I MR s' the harvester absorbs (W), per unit."""
        s = self.symbols
        c = s.circuit
        rate = s.extension(s.qd)
        return {
            "magnetic": sp.Matrix([L * i**2 / 2 for L, i in zip(c["L"], s.current, strict=True)]),
            "coil_loss": sp.Matrix([r * i**2 for r, i in zip(c["r"], s.current, strict=True)]),
            "harvested_power": sp.Matrix(
                [R * i**2 for R, i in zip(c["R"], s.current, strict=True)]
            ),
            "absorbed_power": sp.Matrix(
                [
                    Bl * i * mr * v
                    for Bl, i, mr, v in zip(c["Bl"], s.current, s.unit["MR"], rate, strict=True)
                ]
            ),
        }

    # --- the nonlinear vehicle (weight, contact tire, stops, rectifier) -----------------------
    def _about_static(self, expr: sp.Matrix) -> sp.Matrix:
        """``expr`` with q = q_static + q~ (the state holds q~, measured from equilibrium)."""
        s = self.symbols
        shift = {q: qs + q for q, qs in zip(s.q, s.q_static, strict=True)}
        return expr.xreplace(shift)

    @cached_property
    def nonlinear_dynamics(self) -> FirstOrder:
        """x' = f(x, h, h', p, e, q_static) of the full vehicle, x = [q~; q'] about q_static."""
        s = self.symbols
        res = newton.nonlinear_residuals(s)
        # Affine in q'' (the inerters): the split leaves the ramp terms unexpanded, and its
        # q'' coefficients must be exactly the linear model's M.
        inertia, rest = linear.affine_split(res, list(s.qdd))
        mass = self.matrices["M"]
        if (inertia - mass).applyfunc(sp.expand) != sp.zeros(*mass.shape):
            raise ValueError("the nonlinear model's mass matrix differs from the linear one")
        return FirstOrder(s.qd, mass, self._about_static(-rest))

    @cached_property
    def nonlinear_energy(self) -> dict[str, sp.Matrix]:
        """Energies (J), forces (N) and per-unit powers (W) of the full vehicle.

        Stored: kinetic (with inerters), gravity (weight times height from the unloaded state),
        spring (struts and bars, from their unloaded lengths), stop, tire (k max(0, h - z)^2/2).
        Powers: the road's work on the tire T h', the tire's loss T (h' - z') - k max(0, h - z)
        (h' - z') (its damping, and the elastic energy a tire loses when it leaves the road
        still compressed), the harvester's absorbed power and its split into the parallel
        damper, battery V_b |I|, load R I^2, diodes 2 V_d |I| and coil r I^2.
        """
        s = self.symbols
        u, c = s.unit, s.circuit
        M = self.matrices["M"]
        ext, rate = s.extension(s.q), s.extension(s.qd)
        z, zd = s.unsprung(s.q), s.unsprung(s.qd)
        ext_static = s.extension(s.q_static)
        tire = newton.contact_tire_forces(s)
        current = newton.rectified_currents(s)
        magnitude = [Ramp(i) + Ramp(-i) for i in current]
        compression = [Ramp(h - zl) for h, zl in zip(s.h, z, strict=True)]
        stop = []
        for i in range(s.n):
            travel = ext[i] - ext_static[i]
            over = Ramp(travel - u["s_r"][i]) ** 2 + Ramp(-travel - u["s_j"][i]) ** 2
            stop.append(u["k_s"][i] * over / 2)
        strut_rate = [mr * v for mr, v in zip(u["MR"], rate, strict=True)]
        damper = [C * w**2 for C, w in zip(u["C"], strut_rate, strict=True)]
        electrical = [c["Bl"][i] * current[i] * strut_rate[i] for i in range(s.n)]
        out = {
            "kinetic": sp.Matrix([quadratic_form(M, s.qd)]),
            "gravity": sp.Matrix(
                [
                    s.gravity
                    * (s.body[0] * s.q[0] + sum(m * zl for m, zl in zip(u["m"], z, strict=True)))
                ]
            ),
            "spring": sp.Matrix(
                [
                    sum(
                        K * (mr * e) ** 2 / 2 for K, mr, e in zip(u["K"], u["MR"], ext, strict=True)
                    )
                    + sum(k * (ext[i] - ext[j]) ** 2 / 2 for (i, j), k in s.bars.items())
                ]
            ),
            "stop": sp.Matrix([sum(stop)]),
            "tire": sp.Matrix(
                [sum(k * d**2 / 2 for k, d in zip(u["k"], compression, strict=True))]
            ),
            "tire_force": sp.Matrix(tire),
            "road_power": sp.Matrix([t * hd for t, hd in zip(tire, s.hd, strict=True)]),
            "tire_loss": sp.Matrix(
                [
                    (t - k * d) * (hd - v)
                    for t, k, d, hd, v in zip(tire, u["k"], compression, s.hd, zd, strict=True)
                ]
            ),
            "harvester_power": sp.Matrix([a + b for a, b in zip(damper, electrical, strict=True)]),
            "damper_loss": sp.Matrix(damper),
            "battery_power": sp.Matrix([vb * i for vb, i in zip(c["V_b"], magnitude, strict=True)]),
            "load_power": sp.Matrix([R * i**2 for R, i in zip(c["R"], current, strict=True)]),
            "diode_loss": sp.Matrix(
                [2 * vd * i for vd, i in zip(c["V_d"], magnitude, strict=True)]
            ),
            "coil_loss": sp.Matrix([r * i**2 for r, i in zip(c["r"], current, strict=True)]),
            "current": sp.Matrix(current),
            "extension": sp.Matrix([e - es for e, es in zip(ext, ext_static, strict=True)]),
        }
        return {k: self._about_static(v) for k, v in out.items()}

    # --- motion rectifiers (two one-way clutches between strut and flywheel) -----------------
    @cached_property
    def rectifier_dynamics(self) -> FirstOrder:
        """[x; w]' of the full vehicle with motion rectifiers in the clutch states ``engaged``.

        The mass matrix gains each engaged unit's inertance J n^2 at the strut; a coasting
        flywheel decays as J w' = -c_e w and exerts nothing on the strut.
        """
        s = self.symbols
        res = newton.nonlinear_residuals(s, rectifier=True)
        rest = res.xreplace(dict.fromkeys(s.qdd, 0))
        mass, free = linear.linear_coefficients(res - rest, list(s.qdd))
        if free != sp.zeros(*free.shape):
            raise ValueError("the rectifier vehicle's inertia terms are not linear in q''")
        # Each engaged unit adds J n^2 (MR e_i)(MR e_i)^T, e_i its extension row: the update's
        # scale is engaged n sqrt(J), squared engaged n^2 J since engaged is 0 or 1.
        rows, _ = linear.linear_coefficients(
            sp.Matrix([m * a for m, a in zip(s.unit["MR"], s.extension(s.qdd), strict=True)]),
            list(s.qdd),
        )
        mmr = s.rectifier
        scales = sp.Matrix(
            [
                on * n * sp.sqrt(J)
                for on, n, J in zip(s.engaged, mmr["n_mr"], mmr["J_mr"], strict=True)
            ]
        )
        base = mass.xreplace(dict.fromkeys(s.engaged, 0))
        update = (rows.T * sp.diag(*scales) ** 2 * rows).applyfunc(sp.expand)
        update = update.xreplace({on**2: on for on in s.engaged})
        if (mass - base - update).applyfunc(sp.expand) != sp.zeros(*mass.shape):
            raise ValueError("the engaged rectifiers' inertia is not a rank-one update per unit")
        rate = sp.Matrix([sp.Symbol(f"w_dot_{i}", real=True) for i in range(1, self.n + 1)])
        fly = newton.flywheel_residuals(s, rate)
        lead, fly_rest = linear.linear_coefficients(fly, list(rate))
        lower = sp.Matrix([-fly_rest[i] / lead[i, i] for i in range(self.n)])
        return FirstOrder(s.qd, base, self._about_static(-rest), lower, (rows, scales))

    @cached_property
    def rectifier_terms(self) -> dict[str, sp.Matrix]:
        """Per-unit quantities of the motion rectifiers at state x, accelerations q'', w.

        flywheel_speed (rad/s): n |MR s'| engaged (``direction`` the sign of MR s'), w coasting;
        clutch_torque (N m): J d(n |MR s'|)/dt + c_e n |MR s'|, what the engaged clutch must
        transmit (it opens when this would turn negative); speed_gap (rad/s): n |MR s'| - w,
        the input's lead over the coasting flywheel (it closes when this rises to 0);
        rectifier_force (N, strut, tension positive), rectifier_power (W) = force times strut
        rate, into the harvester; current k_t w / (R + r) (A), coil loss r I^2 and load power
        R I^2 (W); flywheel_energy J w^2 / 2 (J).
        """
        s = self.symbols
        mr = s.rectifier
        rate = [m * v for m, v in zip(s.unit["MR"], s.extension(s.qd), strict=True)]
        acc = [m * a for m, a in zip(s.unit["MR"], s.extension(s.qdd), strict=True)]
        c_e = newton.rectifier_damping(s)
        force = newton.rectifier_strut_forces(s)
        speed, torque, gap, current = [], [], [], []
        for i in range(self.n):
            n, J, on, d = mr["n_mr"][i], mr["J_mr"][i], s.engaged[i], s.direction[i]
            w_in = n * d * rate[i]
            speed.append(on * w_in + (1 - on) * s.flywheel_speed[i])
            torque.append(J * n * d * acc[i] + c_e[i] * w_in)
            gap.append(n * sp.Max(rate[i], -rate[i]) - s.flywheel_speed[i])
            current.append(mr["k_mr"][i] * speed[i] / (mr["R_mr"][i] + mr["r_mr"][i]))
        return {
            "flywheel_speed": sp.Matrix(speed),
            "clutch_torque": sp.Matrix(torque),
            "speed_gap": sp.Matrix(gap),
            "rectifier_force": sp.Matrix(force),
            "rectifier_power": sp.Matrix([f * v for f, v in zip(force, rate, strict=True)]),
            "rectifier_current": sp.Matrix(current),
            "rectifier_coil_loss": sp.Matrix(
                [r * i**2 for r, i in zip(mr["r_mr"], current, strict=True)]
            ),
            "rectifier_load_power": sp.Matrix(
                [R * i**2 for R, i in zip(mr["R_mr"], current, strict=True)]
            ),
            "flywheel_energy": sp.Matrix(
                [J * w**2 / 2 for J, w in zip(mr["J_mr"], speed, strict=True)]
            ),
        }
