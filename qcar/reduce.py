"""Model reduction, the paper's Section 2.3: Models I, II and III.

- :func:`modal_truncation` (Model I, Section 2.3.1): modal form, fastest
  modes (largest ``|lambda|``) dropped, complex pairs kept together, in real
  block-diagonal form like the paper's printed ``A_r``.
- :func:`balanced_truncation` (Model II, Section 2.3.2): Moore's balanced
  realisation, truncated; python-control/slycot with ``method="truncate"``.
- :func:`singular_perturbation` (Model III, Section 2.3.3): balanced, then
  residualised (``method="matchdc"``), so the static gain is kept; its
  feed-through holds the paper's ``D_r`` and ``E_r``.

Every function keeps the signal names of its input (``u, w`` and
``z1, z1dot, z4, z4dot``) and refuses models it cannot reduce correctly:
not asymptotically stable, or an order that would split a complex pair.

Examples
--------
>>> import qcar
>>> from qcar import reduce
>>> full = qcar.QuarterCar("double_wishbone", "compliance").linearize()
>>> model_i = reduce.modal_truncation(full, 4)
>>> model_i.sys.nstates, model_i.sys.input_labels
(4, ['u', 'w'])
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

__all__ = [
    "ReducedModel",
    "modal_truncation",
    "balanced_truncation",
    "singular_perturbation",
    "hankel_singular_values",
    "REDUCTIONS",
    "relative_error",
    "step_error",
]


@dataclass(frozen=True)
class ReducedModel:
    """A reduced-order model.

    Attributes
    ----------
    sys : control.StateSpace
        The reduced model, with the original's signal names.
    method : str
        How it was obtained.
    hankel_singular_values : ndarray or None
        Of the original model (balanced methods).
    """

    sys: control.StateSpace
    method: str
    hankel_singular_values: np.ndarray | None = None

    @property
    def feedthrough(self) -> tuple[np.ndarray, np.ndarray]:
        """``D_r`` and ``E_r`` of eq. (11b): the direct terms from ``u`` and ``w``."""
        D = np.asarray(self.sys.D)
        return D[:, [0]], D[:, [1]]


def _check_stable(sys, caller: str) -> np.ndarray:
    poles = np.linalg.eigvals(np.asarray(sys.A))
    scale = max(1.0, float(np.max(np.abs(poles))))
    if np.max(poles.real) >= -1e-9 * scale:
        worst = poles[np.argmax(poles.real)]
        raise ValueError(
            f"{caller}: the model is not asymptotically stable (a pole at {worst:.4g}); "
            "ground or drive every rigid-body degree of freedom before reducing")
    return poles


def _named(sys, template, method: str, prefix: str) -> control.StateSpace:
    return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=list(template.input_labels),
                      outputs=list(template.output_labels),
                      states=[f"{prefix}{i + 1}" for i in range(sys.nstates)], name=method)


def _check_order(n: int, nstates: int, caller: str) -> None:
    if not isinstance(n, (int, np.integer)) or not 0 < n < nstates:
        raise ValueError(f"{caller}: order must be an integer from 1 to {nstates - 1}, got {n!r}")


def modal_truncation(sys: control.StateSpace, n: int) -> ReducedModel:
    """Model I: keep the ``n`` slowest modes (the dominant-mode technique).

    Parameters
    ----------
    sys : control.StateSpace
        Asymptotically stable, continuous time.
    n : int
        Number of states kept.

    Returns
    -------
    ReducedModel
        ``A_r`` is real block diagonal: a 2x2 block ``[[s, w], [-w, s]]`` for
        each pair ``s +- jw``, then the real modes, slowest first.

    Raises
    ------
    ValueError
        If the model is not asymptotically stable, or ``n`` would keep one
        member of a complex pair without the other.
    """
    _check_order(n, sys.nstates, "modal_truncation")
    _check_stable(sys, "modal_truncation")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    lam, V = np.linalg.eig(A)
    order = np.lexsort((lam.imag < 0, np.round(np.abs(lam), 9)))  # slowest first, +j before -j
    lam, V = lam[order], V[:, order]
    columns, blocks, kept, i = [], [], 0, 0
    while kept < sys.nstates:
        if abs(lam[i].imag) > 1e-9 * max(1.0, abs(lam[i])):
            if kept + 2 > n and kept < n:
                raise ValueError(f"modal_truncation: order {n} splits the complex pair {lam[i]:.4g}, "
                                 f"{np.conj(lam[i]):.4g}; use {kept} or {kept + 2}")
            v = V[:, i] / V[np.argmax(np.abs(V[:, i])), i]  # real-dominant scaling
            columns += [v.real, v.imag]
            blocks.append(np.array([[lam[i].real, lam[i].imag], [-lam[i].imag, lam[i].real]]))
            kept += 2
            i += 2
        else:
            columns.append(V[:, i].real)
            blocks.append(np.array([[lam[i].real]]))
            kept += 1
            i += 1
    T = np.column_stack(columns)
    Tinv = np.linalg.inv(T)
    Am = np.zeros((sys.nstates, sys.nstates))
    at = 0
    for block in blocks:
        k = block.shape[0]
        Am[at:at + k, at:at + k] = block
        at += k
    reduced = control.ss(Am[:n, :n], (Tinv @ B)[:n], (C @ T)[:, :n], D)
    return ReducedModel(_named(reduced, sys, "Model I (modal truncation)", "zm"), "modal truncation")


def hankel_singular_values(sys: control.StateSpace) -> np.ndarray:
    """Hankel singular values of a stable model, largest first (the paper's Fig. 6)."""
    _check_stable(sys, "hankel_singular_values")
    return np.sort(np.real(control.hankel_singular_values(sys)))[::-1]


def _balanced(sys, n: int, method: str, caller: str, label: str) -> ReducedModel:
    _check_order(n, sys.nstates, caller)
    hsv = hankel_singular_values(sys)
    if abs(hsv[n - 1] - hsv[n]) <= 1e-9 * hsv[0]:
        raise ValueError(f"{caller}: Hankel singular values {n} and {n + 1} are equal ({hsv[n]:.6g}); "
                         "the truncation is not unique at this order")
    reduced = control.balanced_reduction(sys, n, method=method)
    return ReducedModel(_named(reduced, sys, label, "zb"), caller.replace("_", " "), hsv)


def balanced_truncation(sys: control.StateSpace, n: int) -> ReducedModel:
    """Model II: balanced realisation truncated to ``n`` states (Moore 1981).

    Uses ``control.balanced_reduction(..., method="truncate")`` (slycot).
    The error obeys ``||G - G_r||_inf <= 2 (sigma_{n+1} + ... + sigma_N)``.
    """
    return _balanced(sys, n, "truncate", "balanced_truncation", "Model II (balanced truncation)")


def singular_perturbation(sys: control.StateSpace, n: int) -> ReducedModel:
    """Model III: balanced, then the fast states residualised (eq. 10-11).

    Uses ``control.balanced_reduction(..., method="matchdc")`` (slycot), so the
    static gain equals the original's; :attr:`ReducedModel.feedthrough` holds
    the resulting ``D_r`` and ``E_r``.
    """
    return _balanced(sys, n, "matchdc", "singular_perturbation", "Model III (balanced singular perturbation)")


#: The paper's three reductions, by model name.
REDUCTIONS = {"Model I": modal_truncation, "Model II": balanced_truncation, "Model III": singular_perturbation}


def relative_error(full: control.StateSpace, reduced: control.StateSpace, frequencies=None) -> float:
    """Largest relative error over frequency of the full matrix transfer
    function, ``max_w sigma_max(G - G_r) / max_w sigma_max(G)``, on a grid
    of 2000 logarithmic frequencies from 0.01 to 1000 Hz by default."""
    w = 2 * np.pi * (np.logspace(-2, 3, 2000) if frequencies is None else np.asarray(frequencies))
    G = np.asarray(full(1j * w)).reshape(full.noutputs, full.ninputs, w.size)
    Gr = np.asarray(reduced(1j * w)).reshape(reduced.noutputs, reduced.ninputs, w.size)
    err = max(np.linalg.norm(G[:, :, k] - Gr[:, :, k], 2) for k in range(w.size))
    ref = max(np.linalg.norm(G[:, :, k], 2) for k in range(w.size))
    return float(err / ref)


def step_error(full: control.StateSpace, reduced: control.StateSpace, t_final: float = 3.0) -> float:
    """Largest relative step-response error of the channels the paper plots:
    ``u -> z1 - z4`` (Fig. 7) and ``w -> z1``, ``w -> z4`` (Fig. 8), each
    relative to the original's peak, over ``t_final`` seconds."""
    from qcar.equivalent import deflection_system

    t = np.linspace(0.0, t_final, 1501)
    errors = []
    for channel in (lambda s: deflection_system(s), lambda s: s[[0], [1]], lambda s: s[[2], [1]]):
        a = np.squeeze(control.step_response(channel(full), t).outputs)
        b = np.squeeze(control.step_response(channel(reduced), t).outputs)
        errors.append(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    return float(max(errors))
