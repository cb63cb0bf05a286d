"""Closed-loop responses and ride metrics: time simulation, response
spectra, and RMS values from the PSD and from the time domain."""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg
from scipy.signal import lfilter

from qcar.control.comfort import wk_statespace, wk_weighting
from qcar.control.roads import Road

__all__ = ["simulate", "frequency_response", "metrics_psd", "metrics_time", "response_psd"]


def _weighted(closed: control.StateSpace) -> control.StateSpace:
    """``closed`` with a last output: the acceleration through Wk."""
    wk = wk_statespace()
    A, B, C, D = (np.asarray(m, dtype=float) for m in (closed.A, closed.B, closed.C, closed.D))
    Aw, Bw, Cw, Dw = (np.asarray(m, dtype=float) for m in (wk.A, wk.B, wk.C, wk.D))
    n, m = A.shape[0], Aw.shape[0]
    Aa = np.block([[A, np.zeros((n, m))], [Bw @ C[[0]], Aw]])
    Ba = np.vstack([B, Bw @ D[[0]]])
    Ca = np.block([[C, np.zeros((C.shape[0], m))], [Dw @ C[[0]], Cw]])
    Da = np.vstack([D, Dw @ D[[0]]])
    return control.ss(Aa, Ba, Ca, Da)


def simulate(closed: control.StateSpace, road: Road, x0=None) -> np.ndarray:
    """Response of ``closed`` (one input) to ``road.w``, linearly interpolated
    between samples (exact first-order-hold discretisation), from ``x0``
    (default rest; for a periodic road, the periodic steady state).

    Returns
    -------
    ndarray, shape (outputs, samples)

    Examples
    --------
    >>> from qcar import control as qc
    >>> plant = qc.Plant.two_mass(dict(ks=37278, bs=3000, ms=404, mu=45.24, kt=186390))
    >>> y = qc.simulate(qc.close_loop(plant, qc.PASSIVE), qc.cosine_bump())
    >>> f"{1e3 * y[4].max():.1f} mm"  # z1: the body over a 50 mm bump
    '11.0 mm'
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (closed.A, closed.B, closed.C, closed.D))
    n = A.shape[0]
    dt = float(road.t[1] - road.t[0])
    block = np.zeros((n + 2, n + 2))
    block[:n, :n], block[:n, [n]], block[n, n + 1] = A * dt, B * dt, 1.0
    M = scipy.linalg.expm(block)
    Phi, G0, G1 = M[:n, :n], M[:n, n], M[:n, n + 1]
    w = np.asarray(road.w, dtype=float)
    w_next = np.roll(w, -1) if road.periodic else np.append(w[1:], w[-1])
    lam, V = np.linalg.eig(Phi)
    if np.linalg.cond(V) > 1e8:
        raise ValueError("simulate: the closed loop is (nearly) defective; its modes cannot be separated")
    # modal form of x[k+1] = Phi x[k] + G0 w[k] + G1 (w[k+1] - w[k])
    g = np.outer(np.linalg.solve(V, G0), w) + np.outer(np.linalg.solve(V, G1), w_next - w)
    xi = np.empty_like(g)  # modal states at every sample, from the recursion xi[k+1] = lam xi[k] + g[k]

    start = np.zeros(n, dtype=complex) if x0 is None else np.linalg.solve(V, np.asarray(x0, dtype=complex))
    if road.periodic and x0 is None:
        end = np.array([lfilter([1.0], [1.0, -lam[i]], g[i])[-1] for i in range(n)])  # after N steps from 0
        start = end / (1.0 - lam ** w.size)  # periodic: xi[N] = xi[0]
    for i in range(n):
        xi[i], _ = lfilter([0.0, 1.0], [1.0, -lam[i]], g[i], zi=[start[i]])
    return np.real((C @ V) @ xi) + D @ w[None, :]


def frequency_response(closed: control.StateSpace, f: np.ndarray) -> np.ndarray:
    """``H(j 2 pi f)``, shape (outputs, frequencies), by the modal form."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (closed.A, closed.B, closed.C, closed.D))
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e8:
        left, right = C @ V, np.linalg.solve(V, B[:, 0])
        return left @ (right[:, None] / (2j * np.pi * f[None, :] - lam[:, None])) + D[:, [0]]
    eye = np.eye(A.shape[0])
    return np.stack([C @ np.linalg.solve(2j * np.pi * fk * eye - A, B[:, 0]) + D[:, 0] for fk in f], axis=1)


def _check_stable(closed, caller):
    worst = float(np.max(np.linalg.eigvals(np.asarray(closed.A)).real))
    if worst >= 0:
        raise ValueError(f"{caller}: {closed.name}: the closed loop is unstable (a pole at real part "
                         f"{worst:.4g} 1/s); it has no steady-state ride metrics")


def metrics_psd(closed: control.StateSpace, road: Road, points: int = 4000) -> dict:
    """Ride metrics (:data:`METRICS`) from the response spectra.

    The mean square of each signal is ``integral |H(j 2 pi f)|^2 G(f) df``
    over the road's band (trapezoids on ``points`` logarithmic
    frequencies), times ``|Wk|^2`` for the weighted acceleration.

    Raises
    ------
    ValueError
        If the closed loop is unstable, or the road has no spectrum.

    Examples
    --------
    >>> from qcar import control as qc
    >>> plant = qc.Plant.two_mass(dict(ks=37278, bs=3000, ms=404, mu=45.24, kt=186390))
    >>> m = qc.metrics_psd(qc.close_loop(plant, qc.PASSIVE), qc.random_road("C", 20.0))
    >>> f"{1e3 * m['deflection']:.2f} mm RMS"
    '8.70 mm RMS'
    """
    if not road.periodic:
        raise ValueError(f"metrics_psd: {road.description} has no spectrum")
    _check_stable(closed, "metrics_psd")
    f = np.geomspace(road.band[0], road.band[1], points)
    H = frequency_response(closed, f)
    G = road.psd(f)
    power = np.abs(H[:4]) ** 2 * G
    weighted = np.abs(H[0] * wk_weighting(f)) ** 2 * G
    rms = np.sqrt(np.trapezoid(np.vstack([power, weighted]), f, axis=1))
    return dict(zip(("acceleration", "deflection", "tyre_load", "force", "weighted_acceleration"),
                    (float(v) for v in rms)))


def metrics_time(closed: control.StateSpace, road: Road) -> dict:
    """Ride metrics (:data:`METRICS`) from a time simulation of ``road``
    (its periodic steady state for a random road; from rest for a bump),
    the weighted acceleration through the Wk filter in series.

    Examples
    --------
    >>> from qcar import control as qc
    >>> plant = qc.Plant.two_mass(dict(ks=37278, bs=3000, ms=404, mu=45.24, kt=186390))
    >>> closed, road = qc.close_loop(plant, qc.skyhook(2000.0)), qc.random_road("B", 25.0)
    >>> in_time, from_psd = qc.metrics_time(closed, road), qc.metrics_psd(closed, road)
    >>> all(abs(in_time[k] / from_psd[k] - 1) < 0.02 for k in qc.METRICS)
    True
    """
    _check_stable(closed, "metrics_time")
    y = simulate(_weighted(closed), road)
    rms = np.sqrt(np.mean(y**2, axis=1))
    return {"acceleration": float(rms[0]), "weighted_acceleration": float(rms[-1]), "deflection": float(rms[1]),
            "tyre_load": float(rms[2]), "force": float(rms[3])}


def response_psd(closed: control.StateSpace, road: Road, f, signal: str = "acceleration") -> np.ndarray:
    """One-sided PSD of a closed-loop ``signal`` on ``road`` at ``f`` (Hz)."""
    i = list(closed.output_labels).index(signal)
    f = np.asarray(f, dtype=float)
    return np.abs(frequency_response(closed, f)[i]) ** 2 * road.psd(f)
