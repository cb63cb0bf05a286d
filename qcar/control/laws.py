"""Plants, laws and closed loops: the LQR design of the quarter-car
objective, the skyhook reference and closing a law around any plant with the
paper's signals."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace

import control
import numpy as np

__all__ = ["GRAVITY", "SIGNALS", "METRICS", "Plant", "Law", "PASSIVE", "Weights", "lqr", "skyhook", "close_loop"]

GRAVITY = 9.81  # m/s^2, as in qcar.multibody

#: Outputs of :func:`close_loop`: body acceleration (m/s^2), suspension
#: deflection ``z1 - z4`` (m), dynamic tyre load over static load
#: ``kt (w - z4) / F0`` (positive: more load), actuator force ``u`` (N).
SIGNALS = ("acceleration", "deflection", "tyre_load", "force")

#: The ride metrics (RMS values): raw and Wk-weighted acceleration (m/s^2),
#: deflection (m), relative dynamic tyre load (1) and force (N).
METRICS = ("acceleration", "weighted_acceleration", "deflection", "tyre_load", "force")

_Y = ("z1", "z1dot", "z4", "z4dot")
_ROAD_LEVEL = np.array([1.0, 0.0, 1.0, 0.0])  # y of the static equilibrium on a road raised by 1 m


@dataclass(frozen=True)
class Plant:
    """A linear quarter car with the paper's signals.

    Attributes
    ----------
    sys : control.StateSpace
        Inputs ``u`` (N), ``w`` (m); outputs ``z1, z1dot, z4, z4dot``.
    tyre_stiffness : float
        N/m: the dynamic tyre load is ``tyre_stiffness (w - z4)``.
    static_load : float
        Static tyre load (N).
    name : str
    """

    sys: control.StateSpace
    tyre_stiffness: float
    static_load: float
    name: str = ""

    def __post_init__(self):
        labels_in, labels_out = list(self.sys.input_labels), list(self.sys.output_labels)
        if labels_in != ["u", "w"] or labels_out != list(_Y):
            raise ValueError(f"Plant {self.name!r}: needs inputs ['u', 'w'] and outputs {list(_Y)}, "
                             f"got {labels_in} and {labels_out}")
        for label, value in (("tyre_stiffness", self.tyre_stiffness), ("static_load", self.static_load)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"Plant {self.name!r}: {label} must be positive and finite, got {value!r}")

    @classmethod
    def two_mass(cls, params, name: str = "two-mass") -> "Plant":
        """The two-mass model of ``params`` (ks, bs, ms, mu, kt; SI units),
        with static load ``(ms + mu) g``."""
        from qcar.twomass import two_mass_model

        sys = two_mass_model(params, name=name)  # validates the parameters
        values = params.as_dict() if hasattr(params, "as_dict") else dict(params)
        return cls(sys, float(values["kt"]), (values["ms"] + values["mu"]) * GRAVITY, name)

    @classmethod
    def quarter_car(cls, car, name: str | None = None) -> "Plant":
        """The linearised multibody quarter car ``car`` (a
        :class:`qcar.QuarterCar`), with its layout's tyre rate and its
        equilibrium tyre load."""
        sys = car.linearize()
        return cls(sys, float(car.layout.tyre.stiffness), float(car.equilibrium().tyre_preload),
                   name or f"{car.layout.template} ({car.variant}, {sys.nstates} states)")

    def matrices(self):
        """``A, Bu, Bw, C, Du, Dw`` as float arrays."""
        A, B, C, D = (np.asarray(m, dtype=float) for m in (self.sys.A, self.sys.B, self.sys.C, self.sys.D))
        return A, B[:, [0]], B[:, [1]], C, D[:, [0]], D[:, [1]]


@dataclass(frozen=True)
class Law:
    """A linear law ``u = -K (y - (w, 0, w, 0))`` on ``y = (z1, z1dot, z4, z4dot)``.

    Attributes
    ----------
    K : ndarray, shape (4,)
        Gains in N/m, N s/m, N/m, N s/m.
    name : str
    weights : Weights or None
        The LQR weights it was designed with, if any.
    """

    K: np.ndarray
    name: str = ""
    weights: "Weights | None" = None

    def __post_init__(self):
        K = np.asarray(self.K, dtype=float).reshape(-1)
        if K.shape != (4,) or not np.all(np.isfinite(K)):
            raise ValueError(f"Law {self.name!r}: K must be four finite gains, got {self.K!r}")
        object.__setattr__(self, "K", K)

    def force(self, y, w: float = 0.0) -> float:
        """The actuator force (N) ``-K (y - (w, 0, w, 0))`` for measured
        ``y = (z1, z1dot, z4, z4dot)`` (m, m/s) on a road at height ``w`` (m).

        Examples
        --------
        >>> from qcar.control import skyhook
        >>> skyhook(1000.0).force([0.0, 0.1, 0.0, 0.0])  # N: 1000 N s/m on 0.1 m/s
        -100.0
        """
        return -float(self.K @ (np.asarray(y, dtype=float) - w * _ROAD_LEVEL))

    def scaled(self, factor: float) -> "Law":
        """The same law with every gain multiplied by ``factor``."""
        return replace(self, K=factor * self.K, name=f"{factor:g} x {self.name}")


#: No control: the passive suspension.
PASSIVE = Law(np.zeros(4), "passive")


@dataclass(frozen=True)
class Weights:
    """LQR weights as Bryson scales: the objective is
    ``(a / acceleration)^2 + (d / deflection)^2 + (tyre / tyre_load)^2 + (u / force)^2``.

    Attributes
    ----------
    acceleration : float
        m/s^2.
    deflection : float
        m.
    tyre_load : float
        Dynamic over static tyre load (1).
    force : float
        N.
    """

    acceleration: float = 1.0
    deflection: float = 0.02
    tyre_load: float = 0.2
    force: float = 1000.0

    def __post_init__(self):
        for name in ("acceleration", "deflection", "tyre_load", "force"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and value > 0):
                raise ValueError(f"Weights: {name} must be a positive finite scale, got {value!r}")

    def as_dict(self) -> dict:
        return {"acceleration": self.acceleration, "deflection": self.deflection,
                "tyre_load": self.tyre_load, "force": self.force}


def _objective(plant: Plant, weights: Weights):
    """``Cz, Dz, W`` of the regulator objective ``z^T W z`` (road at rest)."""
    A, Bu, _, C, Du, _ = plant.matrices()
    if np.any(Du):
        raise ValueError(f"lqr: plant {plant.name!r} has feed-through from u; design on a strictly proper model")
    c = dict(zip(_Y, C))
    Cz = np.vstack([c["z1dot"] @ A, c["z1"] - c["z4"], plant.tyre_stiffness / plant.static_load * c["z4"],
                    np.zeros(A.shape[0])])
    Dz = np.vstack([c["z1dot"] @ Bu, [[0.0]], [[0.0]], [[1.0]]])
    scales = np.array([weights.acceleration, weights.deflection, weights.tyre_load, weights.force])
    return Cz, Dz, np.diag(1.0 / scales**2)


def lqr(plant: Plant, weights: Weights = Weights(), name: str = "LQR") -> Law:
    """LQR state feedback for the quarter-car objective.

    Minimises ``integral of z^T W z dt`` with ``z = (a, d, tyre, u)`` (body
    acceleration, deflection, tyre load over static load, force) and ``W``
    from the Bryson scales ``weights``. With ``z = Cz x + Dz u`` this is an
    LQR with ``Q = Cz^T W Cz``, ``R = Dz^T W Dz`` and cross weight
    ``N = Cz^T W Dz``, solved by ``control.lqr(A, B, Q, R, N)``.

    Parameters
    ----------
    plant : Plant
        Four states, its output matrix ``C`` invertible (the two-mass model:
        ``C = I``), no feed-through from ``u``.
    weights : Weights
    name : str

    Returns
    -------
    Law
        With ``K = K_x C^-1``, the state gain expressed on ``y``.

    Examples
    --------
    >>> from qcar import control as qc
    >>> plant = qc.Plant.two_mass(dict(ks=37278, bs=3000, ms=404, mu=45.24, kt=186390))
    >>> law = qc.lqr(plant, qc.Weights(force=1e-3))  # 1 mN: force prohibitively dear
    >>> bool(abs(law.K).max() < 1e-3)
    True
    """
    A, Bu, _, C, _, _ = plant.matrices()
    if A.shape != (4, 4) or np.linalg.cond(C) > 1e10:
        raise ValueError(f"lqr: plant {plant.name!r} must have 4 states that its outputs z1, z1dot, z4, z4dot "
                         f"determine (an invertible C); it has {A.shape[0]} states")
    Cz, Dz, W = _objective(plant, weights)
    Q = Cz.T @ W @ Cz
    Kx, _, _ = control.lqr(A, Bu, 0.5 * (Q + Q.T), Dz.T @ W @ Dz, Cz.T @ W @ Dz)
    return Law(np.asarray(Kx) @ np.linalg.inv(C), name, weights)


def skyhook(damping: float, name: str = "skyhook") -> Law:
    """The ideal skyhook damper ``u = -damping z1dot`` (damping in N s/m):
    a damper to an inertial reference, needing no model.

    Examples
    --------
    >>> from qcar.control import skyhook
    >>> skyhook(3000.0).K.tolist()
    [0.0, 3000.0, 0.0, 0.0]
    """
    return Law(np.array([0.0, float(damping), 0.0, 0.0]), name)


def close_loop(plant: Plant, law: Law) -> control.StateSpace:
    """The plant under ``u = -K (y - (w, 0, w, 0))``, from ``w`` to :data:`SIGNALS`.

    Parameters
    ----------
    plant : Plant
    law : Law

    Returns
    -------
    control.StateSpace
        Input ``w`` (m); outputs ``acceleration, deflection, tyre_load,
        force`` then ``z1, z1dot, z4, z4dot``; the plant's states.

    Examples
    --------
    >>> from qcar import control as qc
    >>> plant = qc.Plant.two_mass(dict(ks=37278, bs=3000, ms=404, mu=45.24, kt=186390))
    >>> qc.close_loop(plant, qc.skyhook(2000.0)).output_labels[:4]
    ['acceleration', 'deflection', 'tyre_load', 'force']
    """
    A, Bu, Bw, C, Du, Dw = plant.matrices()
    K = law.K[None, :]
    gain = 1.0 + (K @ Du).item()
    if abs(gain) < 1e-9:
        raise ValueError(f"close_loop: the law {law.name!r} makes an algebraic loop with no solution")
    # u = Fx x + Fw w, from u = -K (C x + Du u + Dw w - road level w)
    Fx = -(K @ C) / gain
    Fw = -(K @ (Dw - _ROAD_LEVEL[:, None])) / gain
    Acl, Bcl = A + Bu @ Fx, Bw + Bu @ Fw
    Cy, Dy = C + Du @ Fx, Dw + Du @ Fw
    y = dict(zip(_Y, range(4)))
    if abs(Du[y["z1dot"], 0]) > 0 or abs(Dw[y["z1dot"], 0]) > 0:
        raise ValueError(f"close_loop: plant {plant.name!r} has feed-through to z1dot; its acceleration is not defined")
    k = plant.tyre_stiffness / plant.static_load
    rows_C = [Cy[y["z1dot"]] @ Acl, Cy[y["z1"]] - Cy[y["z4"]], -k * Cy[y["z4"]], Fx[0]]
    rows_D = [Cy[y["z1dot"]] @ Bcl, Dy[y["z1"]] - Dy[y["z4"]], k * (1.0 - Dy[y["z4"]]), Fw[0]]
    Ccl = np.vstack([*rows_C, Cy])
    Dcl = np.vstack([np.reshape(rows_D, (4, 1)), Dy])
    return control.ss(Acl, Bcl, Ccl, Dcl, inputs=["w"], outputs=[*SIGNALS, *_Y],
                      states=list(plant.sys.state_labels), name=f"{plant.name} + {law.name}".replace(".", ","))  # python-control refuses dots
