"""The experimental route of the paper's Section 4: identify eq. (16) from two
measured signals, actuator force ``u`` (N) and suspension deflection
``y = z_s - z_u`` (m).

- :func:`arx`: a discrete ARX model by linear least squares (as MATLAB's
  ``arx``), converted to continuous time by inverting the zero-order hold
  (the matrix logarithm of the discretised state-space model), which is
  exact for inputs held between samples.
- :func:`output_error`: a continuous-time output-error fit of the same
  eq. (16) structure, by nonlinear least squares on the simulated response,
  started from the ARX estimate.
- :func:`experiment`: "measured" signals from a DART quarter car: an actuator
  step (the paper's Fig. 11), a PRBS or a chirp, sampled at a chosen rate,
  with sensor noise at a stated signal-to-noise ratio.

Examples
--------
>>> import numpy as np, qcar
>>> from qcar import identify
>>> data = identify.experiment(qcar.QuarterCar("coaxial"), "step", duration=3.0, rate=200.0)
>>> fit = identify.arx(data.t, data.u, data.y)
>>> f"{fit.coefficients['a0'] / fit.coefficients['b0']:.0f} N/m"
'37278 N/m'
"""

from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.optimize

__all__ = ["Measurement", "Fit", "arx", "output_error", "experiment", "continuous_from_zoh", "held_response",
           "parameter_errors", "noise_study"]

_COEFFICIENTS = ("a3", "a2", "a1", "a0", "b2", "b1", "b0")


@dataclass(frozen=True)
class Measurement:
    """Sampled signals: times ``t`` (s), actuator force ``u`` (N) and measured
    deflection ``y`` (m), with the noise-free deflection ``y_clean`` and the
    noise standard deviation ``noise`` (m)."""

    t: np.ndarray
    u: np.ndarray
    y: np.ndarray
    y_clean: np.ndarray
    noise: float


@dataclass(frozen=True)
class Fit:
    """An identified eq. (16) model.

    Attributes
    ----------
    coefficients : dict
        ``a3 ... a0, b2, b1, b0`` of the continuous-time eq. (16).
    beyond_eq16 : dict
        Continuous numerator terms eq. (16) has no place for (``b3``).
    fit_percent : float
        Normalised fit of the simulated to the measured output,
        ``100 (1 - |y - y_hat| / |y - mean y|)``.
    residual_rms : float
        RMS of ``y - y_hat`` (m).
    method : str
    discrete : control.TransferFunction or None
        The ARX model itself (sample time ``dt``).
    """

    coefficients: dict
    beyond_eq16: dict
    fit_percent: float
    residual_rms: float
    method: str
    discrete: object = None

    def transfer_function(self) -> control.TransferFunction:
        """The continuous eq. (16) transfer function (m/N)."""
        c = self.coefficients
        return control.tf([self.beyond_eq16.get("b3", 0.0), c["b2"], c["b1"], c["b0"]],
                          [1.0, c["a3"], c["a2"], c["a1"], c["a0"]])


def _check(t, u, y, order: int):
    t, u, y = (np.asarray(v, dtype=float) for v in (t, u, y))
    if not (t.ndim == u.ndim == y.ndim == 1):
        raise ValueError("t, u and y must be one-dimensional")
    if not (t.size == u.size == y.size):
        raise ValueError(f"t, u and y must have the same length, got {t.size}, {u.size}, {y.size}")
    if t.size < 3 * order:
        raise ValueError(f"too few samples ({t.size}) for a model with {order} parameters; need at least {3 * order}")
    for name, v in (("t", t), ("u", u), ("y", y)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} has non-finite samples")
    dt = np.diff(t)
    if np.any(dt <= 0) or np.max(np.abs(dt - dt.mean())) > 1e-6 * dt.mean():
        raise ValueError("the sampling is not uniform: t must be equally spaced and increasing")
    if np.ptp(u) == 0:
        raise ValueError("the input is constant: it excites nothing, so nothing can be identified")
    return t, u, y, float(dt.mean())


def continuous_from_zoh(sysd: control.StateSpace) -> control.StateSpace:
    """Invert zero-order-hold discretisation: ``[[A, B], [0, 0]] = logm([[Ad, Bd], [0, I]]) / dt``."""
    n, m = sysd.nstates, sysd.ninputs
    dt = sysd.dt
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:], block[n:, n:] = sysd.A, sysd.B, np.eye(m)
    logarithm = scipy.linalg.logm(block) / dt
    if np.max(np.abs(logarithm.imag)) > 1e-8 * np.max(np.abs(logarithm)):
        raise ValueError("the discrete model has no real continuous-time equivalent (a pole on the negative real axis)")
    logarithm = logarithm.real
    return control.ss(logarithm[:n, :n], logarithm[:n, n:], sysd.C, sysd.D)


def _eq16(tfc: control.TransferFunction) -> tuple[dict, dict]:
    num = np.atleast_1d(np.squeeze(tfc.num[0][0]))
    den = np.atleast_1d(np.squeeze(tfc.den[0][0]))
    num, den = num / den[0], den / den[0]
    if den.size != 5:
        raise ValueError(f"expected a 4th-order model, got order {den.size - 1}")
    num = np.concatenate([np.zeros(4 - num.size + 1), num])  # pad to degree 4
    coefficients = dict(zip(_COEFFICIENTS, [den[1], den[2], den[3], den[4], num[2], num[3], num[4]]))
    return ({k: float(v) for k, v in coefficients.items()}, {"b4": float(num[0]), "b3": float(num[1])})


@contextmanager
def _quiet_filter_warnings():
    """Silence scipy's warning about numerator terms that are round-off (~1e-20)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Badly conditioned filter coefficients")
        yield


def held_response(tfc, t, u) -> np.ndarray:
    """Response of a continuous transfer function at the sample times ``t``
    (equally spaced) to the input ``u`` held between samples: exact, by
    zero-order-hold discretisation."""
    with _quiet_filter_warnings():
        sysd = control.c2d(control.ss(tfc), float(t[1] - t[0]), method="zoh")
    Ad, Bd, Cd, Dd = (np.asarray(m) for m in (sysd.A, sysd.B, sysd.C, sysd.D))
    x = np.zeros(Ad.shape[0])
    y = np.empty(t.size)
    with np.errstate(over="ignore", invalid="ignore"):  # unstable trial models give inf, handled by callers
        for k, uk in enumerate(u):
            y[k] = Cd[0] @ x + Dd[0, 0] * uk
            x = Ad @ x + Bd[:, 0] * uk
    return y


def _fit_metrics(t, u, y, tfc) -> tuple[float, float]:
    error = y - held_response(tfc, t, u)
    fit = 100.0 * (1.0 - np.linalg.norm(error) / np.linalg.norm(y - y.mean()))
    return float(fit), float(np.sqrt(np.mean(error**2)))


def arx(t, u, y, na: int = 4, nb: int = 4, nk: int = 1) -> Fit:
    """Fit ``A(q) y = B(q) u + e`` by least squares and convert it to eq. (16).

    Parameters
    ----------
    t : array_like
        Equally spaced sample times (s).
    u : array_like
        Actuator force (N), held constant over each sample interval.
    y : array_like
        Suspension deflection (m).
    na, nb, nk : int
        Orders of ``A`` and ``B`` and the input delay in samples (MATLAB's
        convention); ``na = 4`` for eq. (16).

    Returns
    -------
    Fit

    Raises
    ------
    ValueError
        On mismatched lengths, non-uniform sampling, too few samples,
        non-finite data or a constant input.
    """
    t, u, y, dt = _check(t, u, y, na + nb)
    start = max(na, nb + nk - 1)
    rows = np.arange(start, t.size)
    Phi = np.column_stack([-y[rows - i] for i in range(1, na + 1)] + [u[rows - nk - j] for j in range(nb)])
    norms = np.linalg.norm(Phi, axis=0)  # equilibrate: forces in N, deflections in m
    theta = np.linalg.lstsq(Phi / norms, y[rows], rcond=None)[0] / norms
    a = np.concatenate([[1.0], theta[:na]])
    b = np.concatenate([np.zeros(nk), theta[na:]])
    b = np.concatenate([b, np.zeros(max(0, a.size - b.size))])
    with _quiet_filter_warnings():
        sysd = control.tf(b, a, dt)
        tfc = control.ss2tf(continuous_from_zoh(control.tf2ss(sysd)))
    coefficients, extra = _eq16(tfc)
    fit, rms = _fit_metrics(t, u, y, tfc)
    return Fit(coefficients, extra, fit, rms, f"ARX({na},{nb},{nk})", sysd)


def output_error(t, u, y, start=None) -> Fit:
    """Continuous-time output-error fit of eq. (16) (numerator ``b2 s^2 + b1 s + b0``).

    Minimises the simulated-output error over the seven coefficients with
    scipy's trust-region least squares.

    Parameters
    ----------
    t, u, y : array_like
        As for :func:`arx`.
    start : Fit or mapping, optional
        Initial coefficients ``a3 ... b0``: a previous fit, or for example the
        eq. (16) coefficients of the nominal two-mass model
        (:func:`qcar.twomass.coefficients` of the component data). Default:
        the ARX fit of the same data.

    Raises
    ------
    ValueError
        On bad data (see :func:`arx`), or if the default ARX start has no
        continuous-time equivalent (noisy data); then pass ``start``.
    """
    t, u, y, _ = _check(t, u, y, 7)
    if start is None:
        try:
            start = arx(t, u, y)
        except ValueError as error:
            raise ValueError(f"output_error: the ARX start failed ({error}); pass start=, for example the "
                             "coefficients of the nominal two-mass model") from None
    coefficients = start.coefficients if isinstance(start, Fit) else start
    c0 = np.array([coefficients[k] for k in _COEFFICIENTS])
    scale = np.where(np.abs(c0) > 0, np.abs(c0), 1.0)
    scale[5] = max(scale[5], 1e-3 * scale[6])  # b1 may start near zero

    def simulate(x):
        c = dict(zip(_COEFFICIENTS, x * scale))
        return held_response(control.tf([c["b2"], c["b1"], c["b0"]], [1.0, c["a3"], c["a2"], c["a1"], c["a0"]]), t, u)

    big = 1e3 * np.max(np.abs(y))

    def residual(x):  # unstable trial models: large but finite residuals
        r = simulate(x) - y
        return np.clip(np.where(np.isfinite(r), r, big), -big, big)

    result = scipy.optimize.least_squares(residual, c0 / scale, method="trf", x_scale="jac")
    c = {k: float(v) for k, v in zip(_COEFFICIENTS, result.x * scale)}
    tfc = control.tf([c["b2"], c["b1"], c["b0"]], [1.0, c["a3"], c["a2"], c["a1"], c["a0"]])
    fit, rms = _fit_metrics(t, u, y, tfc)
    return Fit(c, {"b4": 0.0, "b3": 0.0}, fit, rms, "output error (continuous)")


def _prbs(n: int, rng) -> np.ndarray:
    """A pseudo-random binary sequence of +-1 held for random runs (maximum-length is not needed here)."""
    levels = np.where(rng.random(n // 5 + 1) < 0.5, -1.0, 1.0)
    return np.repeat(levels, 5)[:n]


def experiment(car, kind: str = "step", duration: float = 3.0, rate: float = 200.0, amplitude: float = 1000.0,
               snr_db: float | None = None, seed: int = 0, linear: bool = False) -> Measurement:
    """A simulated actuator experiment on a quarter car.

    Parameters
    ----------
    car : QuarterCar
    kind : {"step", "prbs", "chirp"}
        Actuator force: a step of ``amplitude`` at 5 % of the record (the
        paper's Fig. 11, with a pre-trigger record), a
        PRBS between ``+-amplitude`` switching on multiples of five samples,
        or a linear chirp from 0.2 to 20 Hz.
    duration : float
        Seconds.
    rate : float
        Sample rate (Hz); the force is held between samples.
    amplitude : float
        N.
    snr_db : float, optional
        Sensor noise on the deflection, as a signal-to-noise ratio of RMS
        values in dB; None for none.
    seed : int
        Seed of the noise and of the PRBS.
    linear : bool
        Use the linearised model instead of the nonlinear simulation (needed
        for the compliance variants, which simulate only linearly).

    Returns
    -------
    Measurement
    """
    if kind not in ("step", "prbs", "chirp"):
        raise ValueError(f"kind must be 'step', 'prbs' or 'chirp', got {kind!r}")
    rng = np.random.default_rng(seed)
    n = int(round(duration * rate)) + 1
    t = np.arange(n) / rate
    if kind == "step":
        u = amplitude * (t >= 0.05 * duration)  # a pre-trigger record, as a data logger keeps
    elif kind == "prbs":
        u = amplitude * _prbs(n, rng)
    else:
        u = amplitude * np.sin(2 * np.pi * (0.2 * t + (20.0 - 0.2) / (2 * duration) * t**2))

    def held(time):
        return u[min(int(time * rate + 1e-9), n - 1)]

    if linear:
        from qcar.equivalent import deflection_system

        y_clean = held_response(control.ss2tf(deflection_system(car.linearize())), t, u)
    else:
        switches = t[1:][np.diff(u) != 0]
        sim = car.simulate(t, u=held, breaks=switches)
        y_clean = sim.z1 - sim.z4
    noise = 0.0 if snr_db is None else float(np.sqrt(np.mean(y_clean**2)) / 10 ** (snr_db / 20))
    y = y_clean + noise * rng.standard_normal(n)
    return Measurement(t=t, u=u, y=y, y_clean=y_clean, noise=noise)


def parameter_errors(fit: Fit, reference) -> float:
    """Largest relative error of the eq. (17) parameters of ``fit`` against
    ``reference`` (a mapping ks, bs, ms, mu, kt); ``inf`` when the fit gives
    no physical two-mass model."""
    from qcar.twomass import equivalent_parameters

    try:
        p = equivalent_parameters(**{k: fit.coefficients[k] for k in ("a3", "a2", "a1", "a0", "b0")}).as_dict()
    except ValueError:
        return float("inf")
    return float(max(abs(p[k] / reference[k] - 1) for k in p))


def noise_study(car, reference, snrs=(None, 60.0, 40.0, 30.0, 20.0), kinds=("step", "prbs", "chirp"),
                rate: float = 200.0, duration: float = 4.0, amplitude: float = 100.0, seed: int = 2000) -> dict:
    """Equivalent-parameter error against sensor noise, experiment and method.

    The experiments are simulated on the linearised model (the noise, not the
    nonlinearity, is under study), with seeds ``seed + i`` for the i-th SNR.
    Output error starts from the nominal two-mass model (the layout's
    component data), as an engineer would.

    Returns
    -------
    dict
        ``{(method, kind): [largest relative parameter error per SNR]}``.
    """
    from qcar.twomass import coefficients as two_mass_coefficients

    nominal = two_mass_coefficients(**car.layout.component_data)
    results = {}
    for kind in kinds:
        for i, snr in enumerate(snrs):
            data = experiment(car, kind, duration=duration, rate=rate, amplitude=amplitude, snr_db=snr,
                              seed=seed + i, linear=True)
            try:
                arx_error = parameter_errors(arx(data.t, data.u, data.y), reference)
            except ValueError:
                arx_error = float("inf")
            oe_error = parameter_errors(output_error(data.t, data.u, data.y, start=nominal), reference)
            results.setdefault(("ARX", kind), []).append(arx_error)
            results.setdefault(("output error", kind), []).append(oe_error)
    return results
