"""A plain NumPy right-hand side of the full vehicle, for scipy's ``solve_ivp``.

Written from the vehicle file's numbers alone, independently of the SymPy derivation and the
generated code: kinematics Z_l = z + y_l theta_X - x_l theta_Y, suspension extension
s_l = Z_l - z_l; strut spring, damper and inerter at motion ratio MR; anti-roll bars; bump
and rebound stops from the static position; a harvester behind a diode bridge and a battery;
a tire that pushes but never pulls; the weight. The road under each unit is the piecewise
cubic Hermite interpolant of the sampled heights and rates (as the project's nonlinear
integrator uses), so both solve the same problem.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


class NonlinearVehicle:
    """State x = [q; q'] from the static equilibrium; q = [z, theta_X, theta_Y, z_1..z_N]."""

    def __init__(self, vehicle, gravity: float = 9.81):
        units = vehicle.units
        n = len(units)
        self.n = n
        b = vehicle.body
        self.D = np.zeros((n, 3 + n))  # q -> s_l
        for i, u in enumerate(units):
            self.D[i, :3] = (1.0, u.y, -u.x)
            self.D[i, 3 + i] = -1.0

        def arr(f):
            return np.array([f(u) for u in units], dtype=float)

        mr = arr(lambda u: u.motion_ratio)
        h = [u.harvester for u in units]
        electrical = np.array([x is not None for x in h])
        self.K = arr(lambda u: u.spring_stiffness) * mr**2
        # Electrical units act through their circuit; damper-form ones through C.
        self.C = np.where(electrical, 0.0, arr(lambda u: u.harvester_damping)) * mr**2
        self.B = arr(lambda u: u.inertance) * mr**2
        self.bl = np.array([0.0 if x is None else x.force_constant for x in h]) * mr
        self.resistance = np.array(
            [1.0 if x is None else x.load_resistance + x.coil_resistance for x in h]
        )
        self.threshold = np.array(
            [0.0 if x is None else 2 * x.diode_drop + x.battery_voltage for x in h]
        )
        self.k = arr(lambda u: u.tire_stiffness)
        self.c = arr(lambda u: u.tire_damping)
        self.stop_k = arr(lambda u: u.stop_stiffness or 0.0)
        self.jounce = arr(lambda u: u.jounce_travel or 1.0)
        self.rebound = arr(lambda u: u.rebound_travel or 1.0)
        self.bars = np.zeros((n, n))
        for bar in vehicle.anti_roll_bars:
            i, j = bar.units[0] - 1, bar.units[1] - 1
            self.bars[i, i] += bar.stiffness
            self.bars[j, j] += bar.stiffness
            self.bars[i, j] -= bar.stiffness
            self.bars[j, i] -= bar.stiffness
        m = arr(lambda u: u.unsprung_mass)
        D = self.D
        self.mass = np.diag([b.mass, b.roll_inertia, b.pitch_inertia, *m]) + D.T @ (
            self.B[:, None] * D
        )
        wheel = np.hstack([np.zeros((n, 3)), np.eye(n)])
        stiffness = D.T @ ((np.diag(self.K) + self.bars) @ D) + wheel.T @ (self.k[:, None] * wheel)
        weight = -gravity * np.r_[b.mass, 0.0, 0.0, m]
        self.q_static = np.linalg.solve(stiffness, weight)
        self.static_load = -self.k * self.q_static[3:]
        self.s_static = D @ self.q_static
        self.gravity = gravity
        self.weight = weight
        self.wheel = wheel

    def forces(self, x, h, hd):
        """Generalised force (3+N,), tire forces and harvester currents at state x."""
        nq = 3 + self.n
        q = self.q_static + x[:nq]
        v = x[nq:]
        s, sd = self.D @ q, self.D @ v
        emf = self.bl * sd
        current = np.maximum(0.0, emf - self.threshold) - np.maximum(0.0, -emf - self.threshold)
        current = current / self.resistance
        travel = s - self.s_static
        stop = self.stop_k * (
            np.maximum(0.0, travel - self.rebound) - np.maximum(0.0, -travel - self.jounce)
        )
        F = self.K * s + self.C * sd + self.bl * current + self.bars @ s + stop  # at the wheel
        tire = np.maximum(0.0, self.k * (h - q[3:]) + self.c * (hd - v[3:]))
        generalised = -self.D.T @ F + self.wheel.T @ tire + self.weight
        return generalised, tire, current

    def rhs(self, road):
        nq = 3 + self.n
        mass = self.mass

        def f(t, x):
            h, hd = road(t)
            generalised, *_ = self.forces(x, h, hd)
            return np.concatenate([x[nq:], np.linalg.solve(mass, generalised)])

        return f

    def harvested_power(self, x, h, hd):
        """Power collected per unit (W): the damper-form C s'^2, or battery + load."""
        nq = 3 + self.n
        sd = self.D @ x[nq:]
        *_, current = self.forces(x, h, hd)
        collected = self.C * sd**2
        resistive = np.where(self.bl != 0.0, current**2, 0.0)
        return collected, resistive, np.abs(current)


def hermite_road(t: np.ndarray, h: np.ndarray, h_dot: np.ndarray):
    """road(time) -> (h, h') from samples at increasing t (uniform or not): cubic Hermite
    pieces."""

    def road(time):
        k = min(max(int(np.searchsorted(t, time, side="right")) - 1, 0), t.size - 2)
        dt = t[k + 1] - t[k]
        tau = (time - t[k]) / dt
        h0, h1, d0, d1 = h[k], h[k + 1], dt * h_dot[k], dt * h_dot[k + 1]
        a, b = h0, d0
        c = 3 * (h1 - h0) - 2 * d0 - d1
        d = 2 * (h0 - h1) + d0 + d1
        return a + tau * (b + tau * (c + tau * d)), (b + tau * (2 * c + 3 * tau * d)) / dt

    return road


def solve_ivp_nonlinear(vehicle, t, h, h_dot, rtol=1e-9, atol=1e-12, method="DOP853", x0=None):
    """(x (nt, 2(3+N)), harvested energy per unit [J]) by solve_ivp with energy quadratures,
    from the state x0 (default: at rest in the static equilibrium)."""
    ref = NonlinearVehicle(vehicle)
    road = hermite_road(t, h, h_dot)
    f = ref.rhs(road)
    nx = 2 * (3 + ref.n)
    loads = np.array(
        [0.0 if u.harvester is None else u.harvester.load_resistance for u in vehicle.units]
    )
    battery = np.array(
        [0.0 if u.harvester is None else u.harvester.battery_voltage for u in vehicle.units]
    )

    def augmented(time, y):
        x = y[:nx]
        h_t, hd_t = road(time)
        collected, i2, magnitude = ref.harvested_power(x, h_t, hd_t)
        return np.concatenate([f(time, x), collected + loads * i2 + battery * magnitude])

    y0 = np.zeros(nx + ref.n)
    if x0 is not None:
        y0[:nx] = x0
    sol = solve_ivp(augmented, (t[0], t[-1]), y0, method=method, t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[:nx].T, sol.y[nx:, -1]


class RectifiedVehicle(NonlinearVehicle):
    """The full vehicle with mechanical motion rectifiers, written from the vehicle's numbers.

    A rectifier unit (``harvester.motion_rectifier``) acts only through its clutches: engaged,
    the flywheel turns at n |MR s'| and the strut carries J n^2 MR s'' + c_e n^2 MR s'
    (c_e = k_t^2 / (R + r)); coasting, the strut carries nothing and J w' = -c_e w.
    """

    def __init__(self, vehicle, gravity: float = 9.81):
        super().__init__(vehicle, gravity)
        units = vehicle.units
        self.rectified = np.array([u.motion_rectifier for u in units])
        mr = np.array([u.motion_ratio for u in units])

        def per_unit(key, absent):
            return np.array(
                [getattr(u.harvester, key) if u.motion_rectifier else absent for u in units]
            )

        self.J = per_unit("rotor_inertia", 1.0)
        self.ratio = per_unit("transmission_ratio", 0.0)
        k_t = per_unit("torque_constant", 0.0)
        self.R = per_unit("load_resistance", 1.0)
        self.r = per_unit("coil_resistance", 0.0)
        self.k_t = k_t
        self.c_e = k_t**2 / (self.R + self.r)
        self.mr = mr
        # The rectifier's inertance and generator are not the plain harvester's.
        inertance = np.where(self.rectified, 0.0, self.B)
        self.mass = self.mass - self.D.T @ ((self.B - inertance)[:, None] * self.D)
        self.B = inertance
        self.bl = np.where(self.rectified, 0.0, self.bl)
        self.strut = mr[:, None] * self.D  # q' -> strut rate

    def accelerations(self, x, h, hd, engaged):
        """q'' and the rectifiers' strut forces in clutch phases ``engaged`` (bool per unit)."""
        nq = 3 + self.n
        generalised, *_ = self.forces(x, h, hd)
        on = engaged.astype(float)
        inertance = on * self.J * self.ratio**2
        damping = on * self.c_e * self.ratio**2
        rate = self.strut @ x[nq:]
        mass = self.mass + self.strut.T @ (inertance[:, None] * self.strut)
        rhs = generalised - self.strut.T @ (damping * rate)
        a = np.linalg.solve(mass, rhs)
        force = inertance * (self.strut @ a) + damping * rate
        return a, force, rate


def solve_ivp_rectified(vehicle, t, h, h_dot, rtol=1e-11, atol=1e-13, method="DOP853"):
    """The rectifier vehicle by solve_ivp with terminal events at every clutch switch.

    Returns (x (nt, 2(3+N)), energies dict per unit [J]: "into" (mechanical, into the
    rectifier), "load", "coil", "flywheel_end", and "engaged_time" [s], "events" count).
    The driving clutch of a unit at rest is fixed from its strut rate at the first sample.
    """
    ref = RectifiedVehicle(vehicle)
    road = hermite_road(t, h, h_dot)
    n, nq = ref.n, 3 + ref.n
    nx = 2 * nq
    units = np.flatnonzero(ref.rectified)
    engaged = ref.rectified.copy()
    direction = np.ones(n)

    def speeds(y, engaged):
        rate = ref.strut @ y[nq:nx]
        return np.where(engaged, ref.ratio * np.abs(rate), y[nx : nx + n])

    def rhs(time, y):
        h_t, hd_t = road(time)
        a, force, rate = ref.accelerations(y[:nx], h_t, hd_t, engaged)
        w = speeds(y, engaged)
        w_dot = np.where(engaged, 0.0, -ref.c_e * y[nx : nx + n] / ref.J)
        current = ref.k_t * w / (ref.R + ref.r)
        powers = [force * rate, ref.R * current**2, ref.r * current**2, engaged.astype(float)]
        return np.concatenate([y[nq:nx], a, w_dot, *powers])

    def margin(i):
        def event(time, y):
            h_t, hd_t = road(time)
            a, _, rate = ref.accelerations(y[:nx], h_t, hd_t, engaged)
            if engaged[i]:  # clutch torque over c_e, rad/s
                acc = ref.strut[i] @ a
                return direction[i] * ref.ratio[i] * (ref.J[i] * acc / ref.c_e[i] + rate[i])
            return y[nx + i] - ref.ratio[i] * abs(rate[i])

        event.terminal = True
        event.direction = -1
        return event

    events = [margin(i) for i in units]
    y = np.zeros(nx + 5 * n)
    out = np.zeros((t.size, nx))
    # The first sample without events: the driving clutches follow the first motion.
    sol = solve_ivp(rhs, (t[0], t[1]), y, method=method, rtol=rtol, atol=atol)
    y = sol.y[:, -1]
    out[1] = y[:nx]
    direction = np.sign(ref.strut @ y[nq:nx])
    t_now, k, switches = t[1], 1, 0
    while t_now < t[-1]:
        grid = t[(t > t_now) & (t <= t[-1])]
        sol = solve_ivp(
            rhs,
            (t_now, t[-1]),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            events=events,
            t_eval=grid,
        )
        if not sol.success:
            raise RuntimeError(sol.message)
        done = len(sol.t)  # an empty list when the event comes before the next sample
        if done:
            out[k + 1 : k + 1 + done] = sol.y[:nx].T
        k += done
        fired = [j for j, te in enumerate(sol.t_events) if te.size]
        if not fired:
            y = sol.y[:, -1]
            break
        j = min(fired, key=lambda j: sol.t_events[j][0])
        t_now, y = float(sol.t_events[j][0]), sol.y_events[j][0].copy()
        # Units at their switching point together (twins on an axle) switch together.
        margins = np.array([event(t_now, y) for event in events])
        for i in units[margins <= margins[j] + 1e-7]:
            rate = ref.strut[i] @ y[nq:nx]
            if engaged[i]:
                y[nx + i] = ref.ratio[i] * abs(rate)
            engaged[i] = not engaged[i]
            switches += 1
            if engaged[i]:  # the clutch whose torque J MR s'' + c_e MR s' is positive closes
                a, _, rates = ref.accelerations(y[:nx], *road(t_now), engaged)
                torque = ref.J[i] * (ref.strut[i] @ a) + ref.c_e[i] * rates[i]
                direction[i] = np.sign(torque) or np.sign(rate)
        if k == t.size - 1:
            break
    w_end = speeds(y, engaged)
    into, load, coil, on = (y[nx + (j + 1) * n : nx + (j + 2) * n] for j in range(4))
    energies = {
        "into": into,
        "load": load,
        "coil": coil,
        "flywheel_end": np.where(ref.rectified, ref.J * w_end**2 / 2, 0.0),
        "engaged_time": on,
        "events": switches,
    }
    return out, energies
