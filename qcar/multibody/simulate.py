"""Constrained forward dynamics and nonlinear simulation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["Simulation", "Dynamics"]


@dataclass(frozen=True)
class Simulation:
    """A nonlinear response: times ``t`` (s); body and wheel-centre vertical
    displacement ``z1``, ``z4`` (m) and velocity ``z1dot``, ``z4dot`` (m/s)
    from equilibrium; DART positions ``q`` at each time; the largest
    loop-closure residual met (m); the number of dynamics evaluations; the
    DART velocities ``v``, the actuator force ``u`` (N, with any feedback)
    and the body's vertical acceleration ``z1ddot`` (m/s²) at each time."""

    t: np.ndarray
    z1: np.ndarray
    z1dot: np.ndarray
    z4: np.ndarray
    z4dot: np.ndarray
    q: np.ndarray
    closure_residual: float
    evaluations: int
    v: np.ndarray | None = None  # DART velocities at each time
    u: np.ndarray | None = None  # actuator force at each time (N)
    z1ddot: np.ndarray | None = None  # body vertical acceleration at each time (m/s^2)




def _signal(value, t: np.ndarray, name: str):
    """A function of time from a constant, a callable or samples at ``t``."""
    if callable(value):
        return value
    if np.isscalar(value):
        if not math.isfinite(float(value)):
            raise ValueError(f"{name} must be finite")
        constant = float(value)
        return lambda _t: constant
    samples = np.asarray(value, dtype=float)
    if samples.shape != t.shape:
        raise ValueError(f"{name} must be a number, a function of time or {t.size} samples, got shape {samples.shape}")
    if not np.all(np.isfinite(samples)):
        raise ValueError(f"{name} has non-finite samples")
    return lambda tt: float(np.interp(tt, t, samples))




class Dynamics:
    """Forward dynamics and simulation of a :class:`QuarterCar`."""

    def accelerations(self, q, v, u: float = 0.0, w: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Constrained forward dynamics at any state.

        Solves ``M vdot + c + g = tau + J^T lambda`` with ``J vdot + Jdot v = 0``,
        where ``tau`` holds qcar's force elements.

        Parameters
        ----------
        q, v : array_like
            DART positions and velocities (rad, m, rad/s, m/s).
        u : float
            Actuator force (N).
        w : float
            Road displacement (m).

        Returns
        -------
        vdot : ndarray
            Generalised accelerations.
        lam : ndarray
            Loop-closure forces (N), three per spherical closure.
        """
        self.equilibrium()
        F = self._generalized_forces(np.asarray(q, float), np.asarray(v, float), u, w)
        M = np.asarray(self._skel.getMassMatrix())
        J = self._closure_jacobian()
        bias = self._closure_bias()
        m = J.shape[0]
        kkt = np.block([[M, -J.T], [J, np.zeros((m, m))]])
        solution = np.linalg.solve(kkt, np.concatenate([F, -bias]))
        return solution[:self.n], solution[self.n:]

    def _partitioned_rhs(self, independent, u_of, w_of, in_positions=False, feedback=None):
        """The ODE in the independent coordinates: ``y = (q[I], v[I])``.

        ``in_positions=False`` (revolute and prismatic independent
        coordinates): ``d q[I]/dt = v[I]`` and the loops are closed by
        Gauss-Newton in the tangent space. ``in_positions=True`` (ball or
        free joints among the independent coordinates, whose positions are
        rotation vectors): ``d q[I]/dt = (B v)[I]`` with DART's position
        rates ``B(q)``, and the loops are closed by Newton on the dependent
        positions only, so that ``q[I]`` is held exactly.
        """
        I = np.array(independent)
        D = np.array([i for i in range(self.n) if i not in set(independent)], dtype=int)
        d = len(I)
        state = {"q": self.equilibrium().q.copy()}
        cache: dict = {}

        def pose(qI):
            if not np.all(np.isfinite(qI)):
                raise RuntimeError("non-finite independent positions")
            q = state["q"].copy()
            if "lu" in cache:  # first-order predictor of the dependent positions
                q[D] -= scipy.linalg.lu_solve(cache["lu"], cache["Jq"][:, I] @ (qI - q[I]))
            q[I] = qI
            if self._closures:
                q = self._close_loops_in_positions(q, D, cache) if in_positions else self.project(q, fixed=I)
            state["q"] = q
            return q

        def basis():
            J = self._closure_jacobian()
            S = np.zeros((self.n, d))
            S[I] = np.eye(d)
            if D.size:
                S[D] = -np.linalg.solve(J[:, D], J[:, I])
            return S, J

        def rhs(t, y):
            if in_positions:
                # A trial step far off the manifold (an explicit method probing a
                # step too large) gets NaN, which the integrator rejects.
                try:
                    q = pose(y[:d])
                except (RuntimeError, np.linalg.LinAlgError):
                    cache.clear()
                    return np.full(2 * d, np.nan)
            else:
                q = pose(y[:d])
            self._set(q)
            S, J = basis()
            v = S @ y[d:]
            force = u_of(t)
            if feedback is not None:
                force = force + float(feedback(t, self._outputs(q, v)))
            F = self._generalized_forces(q, v, force, w_of(t))
            M = np.asarray(self._skel.getMassMatrix())
            sigma = np.zeros(self.n)
            if D.size:
                sigma[D] = -np.linalg.solve(J[:, D], self._closure_bias())
            a = np.linalg.solve(S.T @ M @ S, S.T @ (F - M @ sigma))
            rates = (self._position_rates(q) @ v)[I] if in_positions else y[d:]
            return np.concatenate([rates, a])

        return rhs, pose, basis

    def _outputs(self, q, v) -> np.ndarray:
        """``(z1, z1dot, z4, z4dot)`` (m, m/s) from equilibrium at DART
        positions ``q`` and velocities ``v``, with the skeleton already at
        ``q``: the body's vertical coordinate and the wheel centre's height."""
        eq = self.equilibrium()
        if getattr(self, "_output_datum", None) is None or self._output_datum[0] is not eq:
            self._set(eq.q)
            wheel0 = float(self._world_point(self.layout.tyre.body, self._wheel_center)[2])
            self._output_datum = (eq, float(eq.q[self._chassis_dof]), wheel0)
            self._set(q)
        _, chassis0, wheel0 = self._output_datum
        Jw = np.asarray(self._skel.getLinearJacobian(self._tyre_node, self._wheel_center))[2]
        return np.array([q[self._chassis_dof] - chassis0, v[self._chassis_dof],
                         self._world_point(self.layout.tyre.body, self._wheel_center)[2] - wheel0, Jw @ v])

    def _feedback_jacobian(self, independent, feedback) -> np.ndarray:
        """The closed-loop term of the ``in_positions`` ODE's Jacobian at
        equilibrium: ``d(vdot[I])/d(q[I], v[I])`` through ``u = feedback(0, y)``,
        with ``df/dy`` by central differences of the law (exact for a linear
        law) and ``dy/dx`` from the linearisation's outputs."""
        m = self.matrices()
        q = self.equilibrium().q
        d = len(independent)
        P = (self._position_rates(q) @ m.S)[list(independent)]
        rate, coord = np.arange(0, 2 * d, 2), np.arange(1, 2 * d, 2)
        c1, c4 = m.C_out[0, coord], m.C_out[2, coord]  # z1 and z4 per unit of the independent coordinates
        step = 1e-6
        dfdy = np.array([(float(feedback(0.0, step * e)) - float(feedback(0.0, -step * e))) / (2 * step)
                         for e in np.eye(4)])
        du_dq = (dfdy[0] * c1 + dfdy[2] * c4) @ np.linalg.inv(P)
        du_dv = dfdy[1] * c1 + dfdy[3] * c4
        da_du = np.linalg.solve(m.M, m.b_u)
        jac = np.zeros((2 * d, 2 * d))
        jac[d:, :d] = np.outer(da_du, du_dq)
        jac[d:, d:] = np.outer(da_du, du_dv)
        return jac

    def wheel_kick(self, speed: float) -> np.ndarray:
        """DART velocities at equilibrium after a vertical impulse at the
        wheel centre that sets it moving at ``speed`` (m/s): the velocity
        field of least kinetic energy with that wheel speed, for
        ``simulate(..., v0=...)``."""
        m = self.matrices()
        wheel = self.wheel_height_jacobian(self.equilibrium().q) @ m.S
        eta = np.linalg.solve(m.M, wheel)
        return m.S @ (speed * eta / (wheel @ eta))

    def _stiff_jacobian(self, independent) -> np.ndarray:
        """The Jacobian of the ``in_positions`` ODE at equilibrium, from the
        exact linearisation: ``[[0, P], [-M^-1 K P^-1, -M^-1 C]]`` with
        ``P = (B S)[I]`` the position rates of the independent coordinates."""
        m = self.matrices()
        q = self.equilibrium().q
        P = (self._position_rates(q) @ m.S)[list(independent)]
        d = len(independent)
        Minv = np.linalg.inv(m.M)
        jac = np.zeros((2 * d, 2 * d))
        jac[:d, d:] = P
        jac[d:, :d] = -Minv @ m.K @ np.linalg.inv(P)
        jac[d:, d:] = -Minv @ m.C
        return jac

    def simulate(self, t, u=0.0, w=0.0, rtol: float | None = None, atol: float | None = None, breaks=(), *,
                 method: str | None = None, v0=None, feedback=None, max_step: float = math.inf) -> "Simulation":
        """Nonlinear response from static equilibrium.

        The equations of motion are integrated in the independent
        coordinates (coordinate partitioning): the dependent coordinates are
        solved from the loop closures at every evaluation, so the loops stay
        closed to the projection tolerance.

        - The kinematic models are not stiff (their fastest mode is the wheel
          hop), so the integrator is scipy's DOP853 (explicit, eighth order);
          at the default tolerances a 0.025 m road step agrees with a run at
          100 times tighter tolerances to 1e-12 m.
        - The compliance models have independent coordinates in free joints
          (rotation vectors and translations) and bushing modes up to about
          2 kHz. The state is ``(q[I], v[I])`` with ``d q[I]/dt = (B v)[I]``
          (DART's position rates ``B``) and the loops closed by Newton on
          the dependent positions, to rounding; the integrator is scipy's
          Radau (implicit, fifth order, L-stable) with the Jacobian of the
          exact linearisation at equilibrium. Velocity tolerances are
          ``atol`` times the fastest mode's rate (1/s). Checked in
          tests/test_multibody.py against the linearisation, the kinematic
          limit, an explicit DOP853 reference, rest and energy balance.

        Parameters
        ----------
        t : array_like
            Output times (s), increasing, starting at 0.
        u, w : float, callable or array_like
            Actuator force (N) and road displacement (m): a constant, a
            function of time, or values at the times ``t`` (linearly
            interpolated).
        rtol, atol : float, optional
            Integrator tolerances (atol in m and m/s). Defaults: 1e-8 and
            1e-11 m (kinematic), 1e-6 and 1e-9 m (compliance: a 25 mm road
            step within 1e-8 m of DOP853 at rtol 1e-11 over 0.3 s, measured
            by benchmarks/multibody.py --reference).
        breaks : sequence of float
            Times (s) where ``u`` or ``w`` jump; the integration restarts
            there instead of stepping across the discontinuity.
        method : str, optional
            A :func:`scipy.integrate.solve_ivp` method instead of the
            default (DOP853 for kinematic, Radau for compliance models).
        v0 : array_like, optional
            Initial DART velocities (default zero); they must satisfy the
            loop closures, ``closure_jacobian(q) @ v0 = 0``.
        feedback : callable, optional
            A control law ``feedback(t, y)`` (N), added to ``u``, of the
            measured ``y = (z1, z1dot, z4, z4dot)`` (m, m/s from
            equilibrium, the outputs of :meth:`linearize`) at every
            evaluation: the closed loop of the nonlinear car. For Radau its
            linearisation at rest is added to the integrator's Jacobian.
        max_step : float
            Largest integration step (s): an input with features shorter
            than the steps the response allows (a short bump given as a
            function) needs it, or the integrator may step over them.

        Returns
        -------
        Simulation

        Examples
        --------
        >>> import numpy as np, qcar
        >>> car = qcar.QuarterCar("coaxial")
        >>> sim = car.simulate(np.linspace(0, 3, 301), w=0.001)
        >>> round(float(sim.z1[-1]) * 1000, 3)  # mm: the whole car rises with the road
        1.0

        A closed loop: a skyhook damper of 2000 N s/m on the body's velocity
        brings the body to rest sooner after a 10 mm road step.

        >>> t = np.linspace(0, 1.5, 151)
        >>> open_, closed = (car.simulate(t, w=0.01, feedback=law)
        ...                  for law in (None, lambda t, y: -2000.0 * y[1]))
        >>> bool(np.max(np.abs(closed.z1dot[-50:])) < np.max(np.abs(open_.z1dot[-50:])))
        True
        """
        from scipy.integrate import solve_ivp

        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or t.size < 2 or t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ValueError("t must be increasing output times starting at 0")
        u_of, w_of = _signal(u, t, "u"), _signal(w, t, "w")
        if feedback is not None and not callable(feedback):
            raise ValueError("feedback must be a function feedback(t, y) of the time (s) and the outputs "
                             "y = (z1, z1dot, z4, z4dot)")
        eq = self.equilibrium()
        _, independent = self._null_space(eq.q)
        in_positions = any(self._joint_types[self.coordinates[i].joint] in ("spherical", "free")
                           for i in independent)
        method = method or ("Radau" if in_positions else "DOP853")
        rtol = (1e-6 if in_positions else 1e-8) if rtol is None else rtol
        atol = (1e-9 if in_positions else 1e-11) if atol is None else atol
        d = len(independent)
        if not max_step > 0:
            raise ValueError(f"max_step must be positive, got {max_step!r}")
        options = {"max_step": max_step}
        if in_positions:
            # Velocity errors are weighed against position errors through the
            # fastest mode: rounding in the closed loops (~1e-16 m) already moves
            # the accelerations by ~1e-9, so velocities cannot be resolved to atol.
            fastest = float(np.max(np.abs(np.linalg.eigvals(self.matrices().A))))
            atol = np.concatenate([np.full(d, atol), np.full(d, atol * fastest)])
            if method in ("Radau", "BDF"):
                options["jac"] = self._stiff_jacobian(independent)
                if feedback is not None:
                    options["jac"] = options["jac"] + self._feedback_jacobian(independent, feedback)
        rhs, pose, basis = self._partitioned_rhs(independent, u_of, w_of, in_positions, feedback)
        y0 = np.concatenate([eq.q[list(independent)], np.zeros(d)])
        if v0 is not None:
            v0 = np.asarray(v0, dtype=float)
            J = self.closure_jacobian(eq.q)
            if v0.shape != (self.n,) or not np.all(np.isfinite(v0)):
                raise ValueError(f"v0 must be {self.n} finite DART velocities")
            if J.size and np.max(np.abs(J @ v0)) > 1e-9 * max(1.0, np.max(np.abs(v0))):
                raise ValueError("v0 violates the loop closures: it must lie in the null space of "
                                 "closure_jacobian(q)")
            y0[d:] = v0[list(independent)]
        edges = np.unique(np.concatenate([[t[0]], [b for b in breaks if t[0] < b < t[-1]], [t[-1]]]))
        states, evaluations = [], 0
        for k, (start, stop) in enumerate(zip(edges[:-1], edges[1:])):
            last = k == len(edges) - 2
            inside = t[(t >= start) & ((t <= stop) if last else (t < stop))]
            sol = solve_ivp(rhs, (start, stop), y0, method=method, t_eval=inside, rtol=rtol, atol=atol,
                            dense_output=True, **options)
            if not sol.success:
                raise RuntimeError(f"simulate: the integrator failed: {sol.message}")
            states.append(sol.y)
            evaluations += int(sol.nfev)
            y0 = sol.sol(stop)
        sol_y = np.hstack(states)
        outputs, positions, velocities, forces, accelerations, residual = [], [], [], [], [], 0.0
        chassis = list(independent).index(self._chassis_dof)  # chosen first by _independent
        for time, y in zip(t, sol_y.T):
            accelerations.append(rhs(time, y)[d + chassis])
            q = pose(y[:d])
            self._set(q)
            S, _ = basis()
            v = S @ y[d:]
            r = self._closure_residual()
            residual = max(residual, float(np.max(np.abs(r))) if r.size else 0.0)
            outputs.append(self._outputs(q, v))
            force = u_of(time)
            if feedback is not None:
                force = force + float(feedback(time, outputs[-1]))
            forces.append(force)
            positions.append(q.copy())
            velocities.append(v)
        z1, z1dot, z4, z4dot = np.array(outputs).T
        return Simulation(t=t, z1=z1, z1dot=z1dot, z4=z4, z4dot=z4dot, q=np.array(positions),
                          closure_residual=residual, evaluations=evaluations, v=np.array(velocities),
                          u=np.array(forces, dtype=float), z1ddot=np.array(accelerations))
