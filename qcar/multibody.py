"""Multibody quarter cars in DART: build, equilibrium, exact linearisation.

:class:`QuarterCar` builds a DART skeleton from a validated
:class:`qcar.layout.Layout`. DART supplies the tree's kinematics, mass
matrix, bias forces and point Jacobians; qcar supplies everything DART
would get wrong or not do at all:

- **Force elements** (strut spring, damper and actuator, tyre, bushings) are
  computed in Python and applied as generalised forces. DART's own joint
  springs are integrated implicitly with the skeleton's time step and give
  wrong accelerations, so none are used.
- **Loop closures** (spherical joints that close a kinematic loop) are
  handled here: DART's loop constraints act only inside ``World.step()``.
  Positions are projected onto the constraint manifold by Gauss-Newton, and
  velocities live in the null space of the constraint Jacobian.
- **Tangent spaces**: ball and free joints have ``qdot != v``; every
  perturbation goes through ``integratePositions``.

The linearisation about static equilibrium is exact to first order: with the
constraint forces ``lambda0`` of the equilibrium, the reduced stiffness is
``S^T d(F + J^T lambda0)/dq S``, which contains the geometric stiffness of
the closed loops; ``S`` spans the null space of the constraint Jacobian with
the identity on a chosen set of independent coordinates (coordinate
partitioning), so that the states are physical coordinates as in the
paper's eq. (3).

Examples
--------
>>> import qcar
>>> car = qcar.QuarterCar("coaxial")
>>> sys = car.linearize()
>>> sys.nstates, sys.input_labels
(4, ['u', 'w'])
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from qcar.layout import Layout, LayoutError, load_layout

__all__ = ["QuarterCar", "VARIANTS", "TABLE_1_BODY_NUMBERS", "GRAVITY", "Coordinate"]

VARIANTS = ("kinematic", "compliance")
GRAVITY = 9.81  # m/s^2

#: Body numbers of the paper's Table 1 (6, the road excitor, is the input w).
TABLE_1_BODY_NUMBERS = {
    "chassis": 1, "upper_arm": 2, "lower_arm": 3, "knuckle": 4, "tie_rod": 5,
    "strut_upper": 7, "strut_lower": 8,
}
_TABLE_1_NAMES = {
    1: "Car body (sprung mass)", 2: "Upper control arm", 3: "Lower control arm", 4: "Knuckle and wheel",
    5: "Tie rod", 6: "Road excitor", 7: "Strut upper part", 8: "Strut lower part",
}

_FD_STEP = 1e-6  # rad or m: central differences are exact to ~1e-10 here
_CLOSURE_TOLERANCE = 1e-13  # m: the Gauss-Newton target
_CLOSURE_ACCEPT = 1e-10  # m: accepted once Gauss-Newton stops improving


@dataclass(frozen=True)
class Coordinate:
    """One generalised coordinate of the DART tree.

    ``symbol`` follows the paper's Table 1: ``z`` vertical, ``phi`` roll,
    ``theta`` pitch, ``psi`` yaw (and ``x``, ``y`` for translations), with the
    body's Table 1 number, e.g. ``"phi3"``. ``joint`` and ``index`` name the
    DART joint and its degree of freedom.
    """

    symbol: str
    body: str
    joint: str
    index: int
    kind: str  # "translation" or "rotation"


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _perpendicular(d: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to ``d``, chosen deterministically."""
    trial = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return _unit(np.cross(d, trial))


def _bushing_frame(axis: np.ndarray) -> np.ndarray:
    """Rotation whose z column is ``axis``."""
    z = _unit(axis)
    x = _perpendicular(z)
    return np.column_stack([x, np.cross(z, x), z])


def _log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix."""
    cos = max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))
    angle = math.acos(cos)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return 0.5 * w
    return angle / (2.0 * math.sin(angle)) * w


class QuarterCar:
    """A multibody quarter car built in DART from a layout.

    Parameters
    ----------
    layout : Layout, str or path-like
        A validated layout or a layout file (see :func:`qcar.load_layout`).
    variant : {"kinematic", "compliance"}
        ``"kinematic"``: every joint rigid, loops closed exactly.
        ``"compliance"``: joints with a ``bushing`` are replaced by their
        bushings (the child body becomes free relative to its parent).
    bushing_scale : float
        Multiplies every bushing stiffness and damping (compliance variant).

    Raises
    ------
    LayoutError
        If the linkage cannot move as a suspension at the design pose (the
        loop closures are singular, or the mobility is not 2 in the
        kinematic variant).

    Examples
    --------
    >>> import qcar
    >>> car = qcar.QuarterCar("double_wishbone")
    >>> car.mobility, len(car.coordinates)
    (2, 11)
    """

    def __init__(self, layout, variant: str = "kinematic", bushing_scale: float = 1.0):
        if not isinstance(layout, Layout):
            layout = load_layout(layout)
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
        if not (isinstance(bushing_scale, (int, float)) and math.isfinite(bushing_scale) and bushing_scale > 0):
            raise ValueError(f"bushing_scale must be a positive finite number, got {bushing_scale!r}")
        self.layout = layout
        self.variant = variant
        self.bushing_scale = float(bushing_scale)
        self._build()
        self._equilibrium = None
        self._matrices = None

    # --- building ------------------------------------------------------------

    def _build(self) -> None:
        import dartpy as dart

        layout = self.layout
        skel = dart.dynamics.Skeleton(f"{layout.template}-{self.variant}")
        skel.setGravity(np.array([0.0, 0.0, -GRAVITY]))
        self._skel = skel
        self._nodes: dict = {}
        self.coordinates: list[Coordinate] = []
        self._closures: list[tuple[str, str, np.ndarray, str]] = []  # (body_a, body_b, point, joint)
        self._bushings: list[dict] = []
        self._joint_types: dict[str, str] = {}

        def add_body(name, joint_type, parent, at, axis=None, jname=None):
            body = layout.bodies[name]
            parent_node = None if parent is None else self._nodes[parent]
            create = {
                "prismatic": skel.createPrismaticJointAndBodyNodePair,
                "revolute": skel.createRevoluteJointAndBodyNodePair,
                "universal": skel.createUniversalJointAndBodyNodePair,
                "spherical": skel.createBallJointAndBodyNodePair,
                "weld": skel.createWeldJointAndBodyNodePair,
                "free": skel.createFreeJointAndBodyNodePair,
            }[joint_type]
            joint, node = create(parent_node)
            # Every body frame coincides with the layout frame at the design pose,
            # so hardpoints, COMs and inertias are used in body frames as given.
            T = dart.math.Isometry3()
            T.set_translation(np.asarray(at, dtype=float))
            joint.setTransformFromParentBodyNode(T)
            joint.setTransformFromChildBodyNode(T)
            joint.setName(jname or f"{name}_joint")
            node.setName(name)
            if joint_type in ("prismatic", "revolute"):
                joint.setAxis(axis)
            elif joint_type == "universal":
                a1 = _perpendicular(axis)
                joint.setAxis1(a1)
                joint.setAxis2(np.cross(axis, a1))
            node.setInertia(dart.dynamics.Inertia(body.mass, np.asarray(body.com, dtype=float),
                                                  body.inertia_matrix))
            self._nodes[name] = node
            self._joint_types[joint.getName()] = joint_type
            self._add_coordinates(name, joint_type, joint, axis)

        # The chassis slides vertically on the ground: the paper's body 1.
        add_body("chassis", "prismatic", None, (0.0, 0.0, 0.0), np.array([0.0, 0.0, 1.0]), "chassis_vertical")

        replaced = {n for n, j in layout.joints.items() if self.variant == "compliance" and j.bushing}
        pending = dict(layout.joints)
        progress = True
        while pending and progress:
            progress = False
            for name, joint in list(pending.items()):
                if joint.parent not in self._nodes:
                    continue
                point = layout.point(joint.at)
                axis = None if joint.axis is None else _unit(layout.point(joint.axis[1]) - layout.point(joint.axis[0]))
                if joint.child not in self._nodes:
                    if name in replaced:
                        add_body(joint.child, "free", joint.parent, point, jname=name)
                        self._add_bushings(name, joint)
                    else:
                        add_body(joint.child, joint.type, joint.parent, point, axis, name)
                elif joint.type == "spherical":
                    self._closures.append((joint.parent, joint.child, point, name))
                else:
                    raise LayoutError(layout.path, f"joints.{name}",
                                      f"closes a kinematic loop, which only a spherical joint may do "
                                      f"(this one is {joint.type}); reorder the joints so that it attaches a body")
                del pending[name]
                progress = True
        if pending:
            name = next(iter(pending))
            raise LayoutError(layout.path, f"joints.{name}",
                              f"never reaches the chassis: its parent {pending[name].parent!r} is not attached")
        unattached = sorted(set(layout.bodies) - set(self._nodes))
        if unattached:
            raise LayoutError(layout.path, f"bodies.{unattached[0]}", "is not connected by any joint")

        strut = layout.strut
        self._slide = self._dof_index(strut.joint, 0)
        self._chassis_dof = self._dof_index("chassis_vertical", 0)
        self._contact = layout.point(layout.tyre.wheel_center) - np.array([0.0, 0.0, layout.tyre.radius])
        self._wheel_center = layout.point(layout.tyre.wheel_center)
        self._tyre_node = self._nodes[layout.tyre.body]
        self.n = skel.getNumDofs()
        self.q_design = np.zeros(self.n)
        self._check_mobility()

    def _dof_index(self, joint_name: str, i: int) -> int:
        return self._skel.getJoint(joint_name).getIndexInSkeleton(i)

    def _add_coordinates(self, body: str, joint_type: str, joint, axis) -> None:
        number = TABLE_1_BODY_NUMBERS.get(body, 0)
        rot = {0: "phi", 1: "theta", 2: "psi"}
        tra = {0: "x", 1: "y", 2: "z"}
        if joint_type in ("prismatic", "revolute"):
            names = [(tra if joint_type == "prismatic" else rot)[int(np.argmax(np.abs(axis)))]]
            kinds = ["translation" if joint_type == "prismatic" else "rotation"]
            if joint_type == "prismatic" and body == "strut_lower":
                names = ["s"]  # the strut's own extension
        elif joint_type == "universal":
            a1 = _perpendicular(axis)
            names = [rot[int(np.argmax(np.abs(a1)))], rot[int(np.argmax(np.abs(np.cross(axis, a1))))]]
            kinds = ["rotation"] * 2
        elif joint_type == "spherical":
            names, kinds = ["phi", "theta", "psi"], ["rotation"] * 3
        elif joint_type == "free":
            names = ["phi", "theta", "psi", "x", "y", "z"]
            kinds = ["rotation"] * 3 + ["translation"] * 3
        else:
            names, kinds = [], []
        taken = {c.symbol for c in self.coordinates}
        for i, (n, k) in enumerate(zip(names, kinds)):
            symbol = f"{n}{number}"
            while symbol in taken:
                symbol += "'"
            taken.add(symbol)
            self.coordinates.append(Coordinate(symbol, body, joint.getName(), i, k))

    def _add_bushings(self, joint_name: str, joint) -> None:
        layout = self.layout
        b = layout.bushings[joint.bushing]
        R = _bushing_frame(layout.point(b.axis[1]) - layout.point(b.axis[0]))
        s = self.bushing_scale
        for p in b.at:
            self._bushings.append(dict(
                name=f"{joint.bushing}@{p}", parent=joint.parent, child=joint.child, point=layout.point(p), R=R,
                kt=s * np.array(b.translational_stiffness), kr=s * np.array(b.rotational_stiffness),
                ct=s * np.array(b.translational_damping), cr=s * np.array(b.rotational_damping),
            ))

    # --- state and kinematics ---------------------------------------------------

    def _set(self, q, v=None) -> None:
        self._skel.setPositions(q)
        self._skel.setVelocities(np.zeros(self.n) if v is None else v)

    def _retract(self, q, dq) -> np.ndarray:
        """``q`` moved along the tangent vector ``dq`` (DART's integratePositions)."""
        self._skel.setPositions(q)
        self._skel.setVelocities(dq)
        self._skel.integratePositions(1.0)
        return np.array(self._skel.getPositions())

    def _world_point(self, body: str, local) -> np.ndarray:
        T = self._nodes[body].getWorldTransform()
        return T.rotation() @ local + T.translation()

    def _closure_residual(self) -> np.ndarray:
        return np.concatenate([self._world_point(a, p) - self._world_point(b, p) for a, b, p, _ in self._closures]) \
            if self._closures else np.zeros(0)

    def _closure_jacobian(self) -> np.ndarray:
        skel = self._skel
        if not self._closures:
            return np.zeros((0, self.n))
        return np.vstack([skel.getLinearJacobian(self._nodes[a], p) - skel.getLinearJacobian(self._nodes[b], p)
                          for a, b, p, _ in self._closures])

    def world_point(self, body: str, point, q=None) -> np.ndarray:
        """World position (m) of a point given in layout coordinates at the
        design pose and carried by ``body``, at positions ``q`` (default: the
        equilibrium)."""
        self._set(self.equilibrium().q if q is None else q)
        return self._world_point(body, np.asarray(point, dtype=float))

    def _wheel_z(self, q) -> float:
        """Height of the wheel centre (m) at positions ``q``."""
        self._set(q)
        return float(self._world_point(self.layout.tyre.body, self._wheel_center)[2])

    def _wheel_axis(self, q) -> np.ndarray:
        """The wheel's spin axis in world axes (lateral, +y, at the design pose)."""
        self._set(q)
        return np.asarray(self._tyre_node.getWorldTransform().rotation())[:, 1]

    @property
    def skeleton(self):
        """The DART skeleton (for inspection; qcar owns its state)."""
        return self._skel

    def closure_residual(self, q=None) -> float:
        """Largest loop-closure error (m) at ``q`` (default: the equilibrium)."""
        self._set(self.equilibrium().q if q is None else q)
        r = self._closure_residual()
        return float(np.max(np.abs(r))) if r.size else 0.0

    def project(self, q, fixed=None) -> np.ndarray:
        """Project ``q`` onto the constraint manifold by Gauss-Newton.

        Parameters
        ----------
        q : array_like
            DART positions.
        fixed : sequence of int, optional
            Coordinates to hold (only the others are corrected).

        Returns
        -------
        ndarray
            Positions whose loop-closure residual is below 1e-10 m (in
            practice 1e-11 m or better).
        """
        q = np.array(q, dtype=float)
        free = np.ones(self.n, dtype=bool)
        if fixed is not None:
            free[list(fixed)] = False
        previous = math.inf
        for _ in range(50):
            self._set(q)
            r = self._closure_residual()
            error = float(np.max(np.abs(r))) if r.size else 0.0
            # DART stores ball and free joints as rotation vectors; their round trip
            # through rotation matrices limits the attainable residual to ~1e-11 m.
            if error < _CLOSURE_TOLERANCE or (error < _CLOSURE_ACCEPT and error >= previous):
                return q
            previous = error
            J = self._closure_jacobian()[:, free]
            step = np.zeros(self.n)
            step[free] = -np.linalg.lstsq(J, r, rcond=None)[0]
            q = self._retract(q, step)
        raise RuntimeError(f"loop closure did not converge (residual {error:.3e} m)")

    def _check_mobility(self) -> None:
        self._set(self.q_design)
        J = self._closure_jacobian()
        rank = np.linalg.matrix_rank(J, tol=1e-9) if J.size else 0
        mobility = self.n - J.shape[0]
        if rank < J.shape[0]:
            names = ", ".join(c[3] for c in self._closures)
            raise LayoutError(self.layout.path, "joints",
                              f"the loop closures ({names}) are singular at the design pose (rank {rank} of "
                              f"{J.shape[0]}): the links cannot assemble into a working mechanism there")
        if self.variant == "kinematic" and mobility != 2:
            raise LayoutError(self.layout.path, "joints",
                              f"the kinematic linkage has {mobility} degrees of freedom; a quarter car needs 2 "
                              "(body bounce and wheel travel)")
        self.mobility = mobility

    # --- forces ----------------------------------------------------------------

    def _generalized_forces(self, q, v, u=0.0, w=0.0, spring_preload=None, tyre_preload=None) -> np.ndarray:
        """Applied minus bias forces, ``tau(q, v, u, w) - c(q, v) - g(q)`` (N, N m)."""
        skel = self._skel
        self._set(q, v)
        eq = self._equilibrium
        fs0 = eq.spring_preload if spring_preload is None else spring_preload
        ft0 = eq.tyre_preload if tyre_preload is None else tyre_preload
        layout = self.layout
        tau = -np.asarray(skel.getCoriolisAndGravityForces())
        # strut: spring, damper and actuator along the slide; positive extends
        tau[self._slide] += fs0 - layout.strut.spring_stiffness * q[self._slide] \
            - layout.strut.damping * v[self._slide] + u
        # tyre: vertical, at the contact point under the wheel centre
        Jc = skel.getLinearJacobian(self._tyre_node, self._contact)
        z_contact = self._world_point(layout.tyre.body, self._contact)[2]
        tau += Jc[2] * (ft0 + layout.tyre.stiffness * (w - (z_contact - self._contact[2])))
        for b in self._bushings:
            tau += self._bushing_force(b, v)
        return tau

    def _bushing_force(self, b, v) -> np.ndarray:
        skel = self._skel
        na, nb = self._nodes[b["parent"]], self._nodes[b["child"]]
        Ta, Tb = na.getWorldTransform(), nb.getWorldTransform()
        Rw = Ta.rotation() @ b["R"]  # bushing frame, carried by the parent
        xa = Ta.rotation() @ b["point"] + Ta.translation()
        xb = Tb.rotation() @ b["point"] + Tb.translation()
        delta = Rw.T @ (xb - xa)
        theta = _log_so3(Rw.T @ Tb.rotation() @ b["R"])
        Ja, Jb = skel.getWorldJacobian(na, b["point"]), skel.getWorldJacobian(nb, b["point"])
        rel = (Jb - Ja) @ v
        omega, vel = Rw.T @ rel[:3], Rw.T @ rel[3:]
        force = Rw @ (-b["kt"] * delta - b["ct"] * vel)
        torque = Rw @ (-b["kr"] * theta - b["cr"] * omega)
        wrench = np.concatenate([torque, force])
        return (Jb - Ja).T @ wrench

    # --- equilibrium -------------------------------------------------------------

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

    def _solve_equilibrium(self) -> "Equilibrium":
        if self.variant == "kinematic":
            fs0, ft0 = self._design_preloads(self)
            q = self.q_design
        else:
            fs0, ft0 = self._design_preloads(QuarterCar(self.layout, "kinematic"))
            self._equilibrium = Equilibrium(self.q_design, fs0, ft0, math.nan, 0.0)
            q = self.q_design.copy()
            for _ in range(30):
                S, _ = self._null_space(q)
                F = self._generalized_forces(q, np.zeros(self.n))
                residual = S.T @ F
                if np.max(np.abs(residual)) < 1e-9:
                    break
                K = self._reduced_stiffness(q, S, F)
                q = self.project(self._retract(q, S @ np.linalg.solve(K, residual)))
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

    @staticmethod
    def _design_preloads(car: "QuarterCar") -> tuple[float, float]:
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

    # --- linearisation -------------------------------------------------------------

    def _null_space(self, q) -> tuple[np.ndarray, list[int]]:
        """Velocity basis ``S`` (n x d) of the constraint null space, with the
        identity on the independent coordinates, and their indices."""
        self._set(q)
        J = self._closure_jacobian()
        N = scipy.linalg.null_space(J) if J.size else np.eye(self.n)
        independent = self._independent(N)
        S = N @ np.linalg.inv(N[independent])
        S[np.abs(S) < 1e-14] = 0.0
        return S, independent

    def _independent(self, N: np.ndarray) -> list[int]:
        # Greedy in coordinate order, chassis first, so the states read like eq. (3).
        if getattr(self, "_independent_cache", None) is not None:
            return self._independent_cache
        order = [self._chassis_dof] + [i for i in range(self.n) if i != self._chassis_dof]
        chosen: list[int] = []
        for i in order:
            trial = chosen + [i]
            if np.linalg.svd(N[trial], compute_uv=False)[-1] > 1e-3:
                chosen = trial
            if len(chosen) == N.shape[1]:
                break
        self._independent_cache = chosen
        return chosen

    def _reduced_stiffness(self, q, S, F0) -> np.ndarray:
        """``-S^T d(F + J^T lambda0)/dq S`` by central differences in the tangent space."""
        self._set(q)
        J0 = self._closure_jacobian()
        lam = np.linalg.lstsq(J0.T, -F0, rcond=None)[0] if J0.size else np.zeros(0)
        zeros = np.zeros(self.n)

        def G(qq):
            F = self._generalized_forces(qq, zeros)
            return F + (self._closure_jacobian().T @ lam if J0.size else 0.0)

        columns = []
        for i in range(S.shape[1]):
            dq = _FD_STEP * S[:, i]
            columns.append(-(G(self._retract(q, dq)) - G(self._retract(q, -dq))) / (2 * _FD_STEP))
        return S.T @ np.column_stack(columns)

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
        zeros = np.zeros(self.n)
        F0 = self._generalized_forces(q, zeros)
        K = self._reduced_stiffness(q, S, F0)
        self._set(q)
        M = S.T @ np.asarray(self._skel.getMassMatrix()) @ S
        C_cols = []
        for i in range(S.shape[1]):
            dv = _FD_STEP * S[:, i]
            C_cols.append(-(self._generalized_forces(q, dv) - self._generalized_forces(q, -dv)) / (2 * _FD_STEP))
        C = S.T @ np.column_stack(C_cols)
        b_u = S.T @ (self._generalized_forces(q, zeros, u=1.0) - F0)
        b_w = S.T @ (self._generalized_forces(q, zeros, w=1.0) - F0)
        self._set(q)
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

    # --- dynamics and simulation ---------------------------------------------------

    def _closure_bias(self) -> np.ndarray:
        """``Jdot v``: the closure points' relative acceleration at zero ``vdot``."""
        if not self._closures:
            return np.zeros(0)
        self._skel.setAccelerations(np.zeros(self.n))
        return np.concatenate([np.asarray(self._nodes[a].getLinearAcceleration(p))
                               - np.asarray(self._nodes[b].getLinearAcceleration(p))
                               for a, b, p, _ in self._closures])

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

    def _partitioned_rhs(self, independent, u_of, w_of):
        I = np.array(independent)
        D = np.array([i for i in range(self.n) if i not in set(independent)])
        d = len(I)
        state = {"q": self.equilibrium().q.copy()}

        def pose(qI):
            q = state["q"]
            q[I] = qI
            q = self.project(q, fixed=I) if self._closures else q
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
            q = pose(y[:d])
            self._set(q)
            S, J = basis()
            v = S @ y[d:]
            F = self._generalized_forces(q, v, u_of(t), w_of(t))
            M = np.asarray(self._skel.getMassMatrix())
            sigma = np.zeros(self.n)
            if D.size:
                sigma[D] = -np.linalg.solve(J[:, D], self._closure_bias())
            a = np.linalg.solve(S.T @ M @ S, S.T @ (F - M @ sigma))
            return np.concatenate([y[d:], a])

        return rhs, pose, basis

    def simulate(self, t, u=0.0, w=0.0, rtol: float = 1e-8, atol: float = 1e-11, breaks=()) -> "Simulation":
        """Nonlinear response from static equilibrium.

        The equations of motion are integrated in the independent
        coordinates (coordinate partitioning): the dependent coordinates are
        solved from the loop closures at every evaluation, so the loops stay
        closed to the projection tolerance. The kinematic models are not stiff
        (their fastest mode is the wheel hop), so the integrator is scipy's
        DOP853 (explicit, eighth order); at the default tolerances a 0.025 m
        road step agrees with a run at 100 times tighter tolerances to 1e-12 m
        (tests/test_multibody.py).

        Parameters
        ----------
        t : array_like
            Output times (s), increasing, starting at 0.
        u, w : float, callable or array_like
            Actuator force (N) and road displacement (m): a constant, a
            function of time, or values at the times ``t`` (linearly
            interpolated).
        rtol, atol : float
            Integrator tolerances (atol in m and m/s).
        breaks : sequence of float
            Times (s) where ``u`` or ``w`` jump; the integration restarts
            there instead of stepping across the discontinuity.

        Returns
        -------
        Simulation

        Raises
        ------
        NotImplementedError
            For models whose independent coordinates include ball or free
            joints (the compliance variants), for which partitioning in
            positions does not apply.

        Examples
        --------
        >>> import numpy as np, qcar
        >>> car = qcar.QuarterCar("coaxial")
        >>> sim = car.simulate(np.linspace(0, 3, 301), w=0.001)
        >>> round(float(sim.z1[-1]) * 1000, 3)  # mm: the whole car rises with the road
        1.0
        """
        from scipy.integrate import solve_ivp

        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or t.size < 2 or t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ValueError("t must be increasing output times starting at 0")
        u_of, w_of = _signal(u, t, "u"), _signal(w, t, "w")
        eq = self.equilibrium()
        _, independent = self._null_space(eq.q)
        for i in independent:
            joint_type = self._joint_types[self.coordinates[i].joint]
            if joint_type in ("spherical", "free"):
                raise NotImplementedError(
                    f"simulate: coordinate {self.coordinates[i].symbol} belongs to a {joint_type} joint; "
                    "the compliance variants are simulated through their linearisation for now")
        rhs, pose, basis = self._partitioned_rhs(independent, u_of, w_of)
        d = len(independent)
        y0 = np.concatenate([eq.q[list(independent)], np.zeros(d)])
        edges = np.unique(np.concatenate([[t[0]], [b for b in breaks if t[0] < b < t[-1]], [t[-1]]]))
        states, evaluations = [], 0
        for k, (start, stop) in enumerate(zip(edges[:-1], edges[1:])):
            last = k == len(edges) - 2
            inside = t[(t >= start) & ((t <= stop) if last else (t < stop))]
            sol = solve_ivp(rhs, (start, stop), y0, method="DOP853", t_eval=inside, rtol=rtol, atol=atol,
                            dense_output=True)
            if not sol.success:
                raise RuntimeError(f"simulate: the integrator failed: {sol.message}")
            states.append(sol.y)
            evaluations += int(sol.nfev)
            y0 = sol.sol(stop)
        sol_y = np.hstack(states)
        z1, z4, z1dot, z4dot, residual = [], [], [], [], 0.0
        self._set(eq.q)
        wheel0 = self._world_point(self.layout.tyre.body, self._wheel_center)[2]
        chassis0 = eq.q[self._chassis_dof]
        positions = []
        for y in sol_y.T:
            q = pose(y[:d])
            self._set(q)
            S, _ = basis()
            v = S @ y[d:]
            r = self._closure_residual()
            residual = max(residual, float(np.max(np.abs(r))) if r.size else 0.0)
            Jw = np.asarray(self._skel.getLinearJacobian(self._tyre_node, self._wheel_center))[2]
            z1.append(q[self._chassis_dof] - chassis0)
            z1dot.append(v[self._chassis_dof])
            z4.append(self._world_point(self.layout.tyre.body, self._wheel_center)[2] - wheel0)
            z4dot.append(Jw @ v)
            positions.append(q.copy())
        return Simulation(t=t, z1=np.array(z1), z1dot=np.array(z1dot), z4=np.array(z4), z4dot=np.array(z4dot),
                          q=np.array(positions), closure_residual=residual, evaluations=evaluations)

    # --- descriptions ---------------------------------------------------------------

    @property
    def state_count(self) -> int:
        """Number of states of the linear model: twice the mobility."""
        return 2 * self.mobility

    def table_1(self) -> list[tuple]:
        """Rows of the paper's Table 1 for this model: ``(number, body, coordinates)``."""
        rows = []
        for number, title in sorted(_TABLE_1_NAMES.items()):
            body = next((b for b, n in TABLE_1_BODY_NUMBERS.items() if n == number), None)
            if number == 6:
                rows.append((6, title, "input w (prescribed, no state)"))
            elif body in self._nodes:
                symbols = [c.symbol for c in self.coordinates if c.body == body]
                rows.append((number, title, ", ".join(symbols) if symbols else "(welded)"))
        return rows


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


@dataclass(frozen=True)
class Simulation:
    """A nonlinear response: times ``t`` (s); body and wheel-centre vertical
    displacement ``z1``, ``z4`` (m) and velocity ``z1dot``, ``z4dot`` (m/s)
    from equilibrium; DART positions ``q`` at each time; the largest
    loop-closure residual met (m); and the number of dynamics evaluations."""

    t: np.ndarray
    z1: np.ndarray
    z1dot: np.ndarray
    z4: np.ndarray
    z4dot: np.ndarray
    q: np.ndarray
    closure_residual: float
    evaluations: int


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
