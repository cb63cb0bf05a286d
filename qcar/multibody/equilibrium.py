"""Static equilibrium of a quarter car under gravity at design ride height."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Equilibrium", "Statics"]

_EQUILIBRIUM_TOLERANCE = 1e-9  # N or N m: the reduced force at which Newton stops
_EQUILIBRIUM_ITERATIONS = 30
_POSITION_ACCEPT = 1e-9  # m or rad: a Newton correction this small is converged
_REFRESH_RATIO = 0.5  # the stiffness is recomputed when a step cuts the force by less


@dataclass(frozen=True)
class Equilibrium:
    """Static equilibrium: DART positions ``q``, the strut spring's preload
    (N, compressive positive), the tyre load (N), the largest generalised
    force residual (N or N m) and the largest loop-closure residual (m)."""

    q: np.ndarray
    spring_preload: float
    tyre_preload: float
    force_residual: float
    closure_residual: float




class Statics:
    """Static equilibrium of a :class:`QuarterCar`."""

    def equilibrium(self) -> "Equilibrium":
        """Static equilibrium under gravity at the design ride height.

        In the kinematic variant the design pose is the equilibrium, and the
        spring preload (N, compressive) and the tyre load (N) are solved for.
        The compliance variant takes those preloads and lets the bushings
        settle (Newton on the constraint manifold). Cached.

        Returns
        -------
        Equilibrium
        """
        if self._equilibrium is None:
            self._equilibrium = self._solve_equilibrium()
        return self._equilibrium

    @property
    def kinematic(self):
        """The kinematic variant of the same layout (the model itself if it is
        kinematic), built once: it gives the compliance variant its preloads
        and a study its motion ratio.

        Examples
        --------
        >>> import qcar
        >>> car = qcar.QuarterCar("double_wishbone", "compliance")
        >>> car.kinematic.variant, car.kinematic is car.kinematic
        ('kinematic', True)
        """
        if self.variant == "kinematic":
            return self
        if getattr(self, "_kinematic", None) is None:
            self._kinematic = type(self)(self.layout, "kinematic")
        return self._kinematic

    def _solve_equilibrium(self) -> "Equilibrium":
        if self.variant == "kinematic":
            fs0, ft0 = self._design_preloads(self)
            q = self.q_design
        else:
            fs0, ft0 = self._design_preloads(self.kinematic)
            self._equilibrium = Equilibrium(self.q_design, fs0, ft0, math.nan, 0.0)
            try:
                q = self._settle(self.q_design.copy())
            except RuntimeError:
                self._equilibrium = None  # no provisional equilibrium left cached
                raise
        self._equilibrium = Equilibrium(q, fs0, ft0, math.nan, 0.0)
        S, _ = self._null_space(q)
        F = self._generalized_forces(q, np.zeros(self.n))
        self._set(q)
        closure = self._closure_residual()
        self._equilibrium = Equilibrium(
            q=q, spring_preload=fs0, tyre_preload=ft0,
            force_residual=float(np.max(np.abs(S.T @ F))),
            closure_residual=float(np.max(np.abs(closure))) if closure.size else 0.0,
        )
        return self._equilibrium

    def _settle(self, q) -> np.ndarray:
        """Quasi-Newton with a backtracking line search on the constraint
        manifold: the reduced force ``S^T F`` to below
        ``_EQUILIBRIUM_TOLERANCE``, the loops closed to rounding at every
        iterate.

        The reduced stiffness (forward differences, :meth:`_tangent_stiffness`)
        is factored once and kept while the force falls at least twofold per
        step, corrected by Broyden's rank-one update from each step's change
        of force; it is recomputed when the force falls more slowly, and at
        once when a step from a kept stiffness raises the force or is too
        long for the loops to close (a step from a fresh one is halved
        instead). Only the equilibrium depends on this
        choice, not the linear model (:meth:`matrices` differentiates afresh).

        If the force stops falling before the tolerance, the iterate is
        accepted only if its force is below 1e-15 m times the stiffest spring
        (the resolution of positions turned into force) or the last
        correction from a fresh stiffness was below ``_POSITION_ACCEPT``
        (converged in positions); otherwise RuntimeError. The force left is
        reported in ``Equilibrium.force_residual``. With bushings 10 to 100
        times stiffer this used to stall at 1e-2 to 1e-5 N, accepted only by
        the last rule: DART's retraction moved small rotation vectors by
        ``|r|^3 / 6`` even at a zero step, which :meth:`_retract` now
        removes; they converge to the resolution of positions."""
        zeros = np.zeros(self.n)
        _, independent = self._null_space(q)
        dependent = np.array([i for i in range(self.n) if i not in set(independent)], dtype=int)
        # Positions resolve to ~1e-15 m, which the stiffest spring turns into a force.
        stiffest = max([float(np.max(b["kt"])) for b in self._bushings] + [self.layout.tyre.stiffness])
        floor = max(_EQUILIBRIUM_TOLERANCE, 1e-15 * stiffest)

        closing = {}  # the loop closure's factorised Jacobian, kept from step to step

        def close(qq):
            return self._close_loops_in_positions(qq, dependent, closing) if dependent.size else qq

        def reduced_force(qq):
            S, _ = self._null_space(qq)
            F = self._generalized_forces(qq, zeros)
            return S, F, S.T @ F

        S, F, residual = reduced_force(q)
        error = float(np.max(np.abs(residual)))
        correction = math.inf
        K = None
        for _ in range(_EQUILIBRIUM_ITERATIONS):
            if error < _EQUILIBRIUM_TOLERANCE:
                return q
            fresh = K is None
            if fresh:
                K = self._tangent_stiffness(q, S, F)
            x = np.linalg.solve(K, residual)  # the step in the independent coordinates
            for _ in range(12):  # halve a fresh stiffness's step until the force falls
                try:
                    trial = close(self._retract(q, S @ x))
                    S_t, F_t, residual_t = reduced_force(trial)
                    error_t = float(np.max(np.abs(residual_t)))
                except (RuntimeError, np.linalg.LinAlgError):  # a step too long for the loops to close
                    closing.clear()
                    error_t = math.inf
                if error_t < error or not fresh or error < floor:
                    break
                x = 0.5 * x
            if fresh:
                correction = float(np.max(np.abs(S @ x)))
            if error_t >= error:
                if fresh or error < floor:
                    break  # the force stopped falling: accepted or raised below
                K = None  # a kept stiffness went astray: recompute it here
                continue
            K = None if error_t > _REFRESH_RATIO * error else K + np.outer(residual - residual_t - K @ x, x) / (x @ x)
            q, S, F, residual, error = trial, S_t, F_t, residual_t, error_t
        if error < floor:
            return q
        if correction < _POSITION_ACCEPT:
            # a step from a fresh stiffness this small: converged in positions, what
            # is left of the force being the noise floor of stiff springs
            return q
        raise RuntimeError(
            f"{self.layout.path}: the {self.variant} equilibrium did not converge: reduced force residual "
            f"{error:.2e} N after {_EQUILIBRIUM_ITERATIONS} Newton iterations (target {_EQUILIBRIUM_TOLERANCE:.0e} N, "
            f"or {floor:.1e} N where the force stops falling)")

    @staticmethod
    def _design_preloads(car) -> tuple[float, float]:
        """Spring preload and tyre load that hold the kinematic car at its design pose."""
        q = car.q_design
        S, _ = car._null_space(q)
        zeros = np.zeros(car.n)
        base = car._generalized_forces(q, zeros, spring_preload=0.0, tyre_preload=0.0)
        per_spring = car._generalized_forces(q, zeros, spring_preload=1.0, tyre_preload=0.0) - base
        per_tyre = car._generalized_forces(q, zeros, spring_preload=0.0, tyre_preload=1.0) - base
        A = S.T @ np.column_stack([per_spring, per_tyre])
        fs0, ft0 = np.linalg.lstsq(A, -S.T @ base, rcond=None)[0]
        return float(fs0), float(ft0)
