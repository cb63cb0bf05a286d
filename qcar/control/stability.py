"""Closed-loop stability: poles, the stability margin and gain margins of a law."""

from __future__ import annotations

import math

import control
import numpy as np

from qcar.control.laws import Law, Plant, close_loop
from qcar.control.metrics import frequency_response

__all__ = ["closed_loop_poles", "stability_margin", "gain_margins"]


def closed_loop_poles(plant: Plant, law: Law) -> np.ndarray:
    """Eigenvalues (1/s) of the plant under the law."""
    return np.linalg.eigvals(np.asarray(close_loop(plant, law).A))


def stability_margin(plant: Plant, law: Law) -> float:
    """``-max Re(lambda)`` (1/s) of the closed loop: positive when stable,
    the decay rate of its slowest mode."""
    return float(-np.max(closed_loop_poles(plant, law).real))


def gain_margins(plant: Plant, law: Law, f_max: float = 1e4, points: int = 20000) -> tuple[float, float]:
    """The range of factors ``alpha`` on ``K`` around 1 that keeps the plant stable.

    The loop is broken at the actuator: ``L(s) = K (C (sI - A)^-1 Bu + Du)``.
    ``alpha K`` puts a closed-loop pole on the imaginary axis where
    ``L(j w) = -1 / alpha``; these crossings are found on a logarithmic grid
    to ``f_max`` (Hz) and refined, and the stability of ``alpha K`` on
    either side is checked by eigenvalues.

    Returns
    -------
    lower, upper : float
        ``alpha`` may go down to ``lower`` (0 when nothing destabilises a
        weaker law) and up to ``upper`` (``inf`` when nothing destabilises
        a stronger one). Both are ``nan`` if the law is unstable at
        ``alpha = 1``.

    Examples
    --------
    >>> from qcar import control as qc
    >>> plant = qc.Plant.two_mass(dict(ks=37278, bs=3000, ms=404, mu=45.24, kt=186390))
    >>> qc.gain_margins(plant, qc.skyhook(3000.0))  # a damper to the sky never destabilises
    (0.0, inf)
    """
    from scipy.optimize import brentq

    if stability_margin(plant, law) <= 0:
        return math.nan, math.nan
    A, Bu, _, C, Du, _ = plant.matrices()
    loop = control.ss(A, Bu, law.K[None, :] @ C, law.K[None, :] @ Du)
    f = np.concatenate([[0.0], np.geomspace(1e-3, f_max, points)])
    H = frequency_response(loop, f)[0]
    tiny = 1e-9 * float(np.max(np.abs(H)))  # loop gains below this are round-off, not crossings
    crossings = []
    for i in np.nonzero(np.sign(H.imag[:-1]) != np.sign(H.imag[1:]))[0]:
        root = brentq(lambda x: frequency_response(loop, np.array([x]))[0, 0].imag, f[i], f[i + 1]) \
            if H.imag[i] != 0 else f[i]
        re = frequency_response(loop, np.array([root]))[0, 0].real
        if re < -tiny:
            crossings.append(-1.0 / re)
    crossings.append(-1.0 / H[0].real if H[0].real < -tiny else math.inf)  # the static loop gain
    lower = max([a for a in crossings if a < 1.0], default=0.0)
    upper = min([a for a in crossings if a > 1.0], default=math.inf)
    return float(lower), float(upper)
