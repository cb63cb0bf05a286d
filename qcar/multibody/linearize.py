"""Exact linearisation about static equilibrium.

With the constraint forces ``lambda0`` of the equilibrium, the reduced
stiffness is ``S^T d(F + J^T lambda0)/dq S``, which contains the geometric
stiffness of the closed loops; ``S`` spans the null space of the constraint
Jacobian with the identity on the independent coordinates (coordinate
partitioning), so that the states are physical coordinates as in the
paper's eq. (3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LinearMatrices", "Linearization"]


def _fd_step() -> float:
    """The central-difference step (rad or m): ``qcar.multibody._FD_STEP``,
    read at each use so that it can be varied in one place."""
    import qcar.multibody

    return qcar.multibody._FD_STEP


@dataclass(frozen=True)
class LinearMatrices:
    """Reduced matrices ``M eta'' + C eta' + K eta = b_u u + b_w w`` in the
    independent coordinates ``eta``, and the first-order form ``A, B, G,
    C_out`` of eq. (2). ``S`` maps ``eta'`` to DART velocities."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    b_u: np.ndarray
    b_w: np.ndarray
    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C_out: np.ndarray
    S: np.ndarray
    independent: tuple
    state_names: list


class Linearization:
    """The linear model of a :class:`QuarterCar` about its equilibrium."""

    def _reduced_stiffness(self, q, S, F0, central: bool = True) -> np.ndarray:
        """``-S^T d(F + J^T lambda0)/dq S`` by central differences in the
        tangent space (forward differences, half the cost and first-order
        accurate, with ``central=False``)."""
        step = _fd_step()
        self._set(q)
        J0 = self._closure_jacobian()
        lam = np.linalg.lstsq(J0.T, -F0, rcond=None)[0] if J0.size else np.zeros(0)

        extra = lam if J0.size else None  # adds J(q)^T lambda0 at each pose
        d = S.shape[1]
        if central:
            steps = [sign * step * S[:, i] for i in range(d) for sign in (1, -1)]
            G = self._static_forces(self._retractions(q, steps), extra)
            columns = -(G[0::2] - G[1::2]) / (2 * step)
        else:
            G0 = F0 + (J0.T @ lam if J0.size else 0.0)
            G = self._static_forces(self._retractions(q, [step * S[:, i] for i in range(d)]), extra)
            columns = -(G - G0) / step
        return S.T @ columns.T

    def _tangent_stiffness(self, q, S, F0) -> np.ndarray:
        """The reduced stiffness for Newton's method (:meth:`_settle`): forward
        differences, accurate enough to steer it."""
        return self._reduced_stiffness(q, S, F0, central=False)

    def linearize(self, name: str | None = None):
        """The linear model of eq. (2) about static equilibrium.

        Returns
        -------
        control.StateSpace
            Inputs ``u`` (actuator force along the strut, N, positive
            extending) and ``w`` (road displacement, m; tyre force ``kt w``);
            outputs ``z1, z1dot, z4, z4dot`` (body and wheel-centre vertical
            displacement in m and velocity in m/s); states named like eq. (3),
            each rate before its coordinate.

        Examples
        --------
        >>> import qcar
        >>> sys = qcar.QuarterCar("double_wishbone").linearize()
        >>> sys.state_labels
        ['z1dot', 'z1', 'phi2dot', 'phi2']
        """
        import control

        m = self.matrices()
        return control.ss(m.A, np.hstack([m.B, m.G]), m.C_out, np.zeros((4, 2)),
                          inputs=["u", "w"], outputs=["z1", "z1dot", "z4", "z4dot"],
                          states=m.state_names, name=name or f"{self.layout.template} ({self.variant})")

    def matrices(self) -> "LinearMatrices":
        """The reduced second-order matrices and the state-space form of
        :meth:`linearize` (computed once: they depend only on the equilibrium)."""
        if self._matrices is None:
            self._matrices = self._linear_matrices()
        return self._matrices

    def _linear_matrices(self) -> "LinearMatrices":
        eq = self.equilibrium()
        q = eq.q
        S, independent = self._null_space(q)
        F0 = self._generalized_forces(q, np.zeros(self.n))
        K = self._reduced_stiffness(q, S, F0)
        self._set(q)
        M = S.T @ np.asarray(self._skel.getMassMatrix()) @ S
        # The damping and the inputs enter linearly: their matrices are exact
        # (tests/test_multibody.py checks them against central differences).
        C = S.T @ self._damping_matrix(q) @ S
        b_u = S[self._slide].copy()  # the actuator acts along the strut's slide
        self._set(q)
        b_w = self.layout.tyre.stiffness * (np.asarray(self._skel.getLinearJacobian(
            self._tyre_node, self._contact))[2] @ S)  # the tyre force kt w at the contact
        wheel_z = np.asarray(self._skel.getLinearJacobian(self._tyre_node, self._wheel_center))[2] @ S
        chassis = S[self._chassis_dof]
        d = S.shape[1]
        Minv = np.linalg.inv(M)
        A2 = np.zeros((2 * d, 2 * d))
        # states interleaved as in eq. (3): [rate_0, coord_0, rate_1, coord_1, ...]
        rate, coord = np.arange(0, 2 * d, 2), np.arange(1, 2 * d, 2)
        A2[np.ix_(coord, rate)] = np.eye(d)
        A2[np.ix_(rate, coord)] = -Minv @ K
        A2[np.ix_(rate, rate)] = -Minv @ C
        B = np.zeros((2 * d, 1))
        G = np.zeros((2 * d, 1))
        B[rate, 0] = Minv @ b_u
        G[rate, 0] = Minv @ b_w
        Cout = np.zeros((4, 2 * d))
        Cout[0, coord] = chassis
        Cout[1, rate] = chassis
        Cout[2, coord] = wheel_z
        Cout[3, rate] = wheel_z
        symbols = [self.coordinates[i].symbol for i in independent]
        names = [n for s in symbols for n in (f"{s}dot", s)]
        return LinearMatrices(M=M, C=C, K=K, b_u=b_u, b_w=b_w, A=A2, B=B, G=G, C_out=Cout,
                              S=S, independent=tuple(independent), state_names=names)
