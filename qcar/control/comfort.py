"""ISO 2631-1 Annex A frequency weighting Wk (vertical, seated)."""

from __future__ import annotations

import control
import numpy as np

from qcar import standards

__all__ = ["wk_weighting", "wk_statespace"]


def _wk_polynomials():
    p = standards.ISO2631_WK_PARAMETERS
    w = {k: 2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
    high = ([1.0, 0.0, 0.0], [1.0, np.sqrt(2) * w["f1"], w["f1"] ** 2])
    low = ([w["f2"] ** 2], [1.0, np.sqrt(2) * w["f2"], w["f2"] ** 2])
    transition = ([w["f4"] ** 2 / w["f3"], w["f4"] ** 2], [1.0, w["f4"] / p["Q4"], w["f4"] ** 2])
    step = ([1.0, w["f5"] / p["Q5"], w["f5"] ** 2],
            [1.0, w["f6"] / p["Q6"], w["f6"] ** 2])
    num, den = np.array([1.0]), np.array([1.0])
    for n, d in (high, low, transition, step):
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def wk_weighting(frequency) -> np.ndarray:
    """ISO 2631-1 Annex A frequency weighting Wk (vertical, seated): the
    complex gain at ``frequency`` (Hz); ``abs`` of it is Table 3's factor.

    Band limiting (0.4 to 100 Hz, second-order Butterworth), the
    acceleration-velocity transition and the upward step, with the
    parameters of :data:`qcar.standards.ISO2631_WK_PARAMETERS`.

    Examples
    --------
    >>> from qcar.control import wk_weighting
    >>> f"{abs(wk_weighting(1.0)):.3f}"
    '0.482'
    """
    num, den = _wk_polynomials()
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


def wk_statespace() -> control.StateSpace:
    """The Wk filter as a ``StateSpace`` (acceleration in, weighted acceleration out).

    Examples
    --------
    >>> from qcar.control import wk_statespace
    >>> wk_statespace().nstates  # band limits 2 + 2, transition 2, step 2
    8
    """
    num, den = _wk_polynomials()
    return control.ss(control.tf(num, den))
