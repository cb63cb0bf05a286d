"""Equivalent two-mass parameters of any linear model with the paper's signals.

A model here is a python-control ``StateSpace`` with inputs ``u`` (actuator
force along the strut, N) and ``w`` (road displacement, m), and outputs
``z1, z1dot, z4, z4dot`` (body and wheel-centre vertical displacement in m and
velocity in m/s), as in the paper's eqs (2)-(4).

:func:`deflection_transfer_function` takes the transfer function from ``u``
to the suspension deflection ``z1 - z4`` (eq. 16), and
:func:`equivalent_parameters` applies the eq. (17) algorithm of
:mod:`qcar.twomass` to it (paper Section 3).

Examples
--------
>>> import qcar
>>> from qcar import paper
>>> m = paper.MODEL_I
>>> sys = qcar.named_statespace(m.A, m.B, m.G, m.C)
>>> result = qcar.equivalent_parameters(sys)
>>> f"{result.parameters.ks:.0f} N/m"
'36536 N/m'
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from qcar import twomass

__all__ = [
    "INPUTS",
    "OUTPUTS",
    "DeflectionTransferFunction",
    "EquivalentModel",
    "named_statespace",
    "deflection_system",
    "deflection_transfer_function",
    "equivalent_parameters",
]

INPUTS = ("u", "w")
OUTPUTS = ("z1", "z1dot", "z4", "z4dot")


def named_statespace(A, B, G, C, D=None, E=None, *, name: str | None = None) -> control.StateSpace:
    """Build a ``StateSpace`` with the paper's signal names from eq. (2) matrices.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix (1/s and 1/s^2 entries).
    B : array_like, shape (n, 1)
        Input matrix of the actuator force ``u`` (N).
    G : array_like, shape (n, 1)
        Input matrix of the road displacement ``w`` (m), ``G = kt df/dft``.
    C : array_like, shape (4, n)
        Output matrix for ``y = [z1, z1dot, z4, z4dot]`` (m, m/s).
    D, E : array_like, shape (4, 1), optional
        Feed-through from ``u`` and from ``w`` (eq. 11b); zero if omitted.
    name : str, optional
        The system's name.

    Returns
    -------
    control.StateSpace
        Inputs ``u, w``; outputs ``z1, z1dot, z4, z4dot``.

    Examples
    --------
    >>> import numpy as np
    >>> from qcar import named_statespace
    >>> sys = named_statespace(-np.eye(2), np.ones((2, 1)), np.zeros((2, 1)), np.ones((4, 2)))
    >>> sys.output_labels
    ['z1', 'z1dot', 'z4', 'z4dot']
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, 1)
    G = np.asarray(G, dtype=float).reshape(n, 1)
    C = np.asarray(C, dtype=float).reshape(len(OUTPUTS), n)
    D = np.zeros((len(OUTPUTS), 1)) if D is None else np.asarray(D, dtype=float).reshape(-1, 1)
    E = np.zeros((len(OUTPUTS), 1)) if E is None else np.asarray(E, dtype=float).reshape(-1, 1)
    for label, matrix in dict(A=A, B=B, G=G, C=C, D=D, E=E).items():
        if not np.all(np.isfinite(matrix)):
            raise ValueError(f"named_statespace: {label} has a non-finite entry")
    kwargs = {} if name is None else {"name": name}
    return control.ss(A, np.hstack([B, G]), C, np.hstack([D, E]),
                      inputs=list(INPUTS), outputs=list(OUTPUTS), **kwargs)


@dataclass(frozen=True)
class DeflectionTransferFunction:
    """The transfer function from ``u`` (N) to ``z1 - z4`` (m), eq. (16).

    Attributes
    ----------
    numerator : ndarray
        Coefficients, highest power of ``s`` first, same length as
        ``denominator``.
    denominator : ndarray
        Monic characteristic polynomial, highest power first.
    """

    numerator: np.ndarray
    denominator: np.ndarray

    @property
    def order(self) -> int:
        """Degree of the denominator."""
        return len(self.denominator) - 1

    @property
    def coefficients(self) -> dict[str, float]:
        """``a3 ... a0, b2, b1, b0`` of eq. (16); needs a 4th-order model."""
        if self.order != 4:
            raise ValueError(
                f"eq. (16) needs a 4th-order model, this one is of order {self.order}; "
                "reduce it to 4 states first"
            )
        a = self.denominator
        b = self.numerator
        return {"a3": float(a[1]), "a2": float(a[2]), "a1": float(a[3]), "a0": float(a[4]),
                "b2": float(b[2]), "b1": float(b[3]), "b0": float(b[4])}

    @property
    def beyond_eq16(self) -> dict[str, float]:
        """Numerator terms that eq. (16) has no place for (``b4, b3``).

        Non-zero only with feed-through (Model III's ``D_r``) or a relative
        degree below 2; eq. (17) ignores them.
        """
        b = self.numerator
        return {f"b{self.order - i}": float(b[i]) for i in range(len(b) - 3)}

    @property
    def b2_structure_ratio(self) -> float:
        """``b2`` divided by the ``b2`` a two-mass model with the same
        ``a3, a1, b0`` would have (:attr:`qcar.twomass.Derivation.b2_identity`).

        Exactly 1 for a two-mass model; eq. (17) never looks at ``b2``, so the
        distance from 1 measures what the two-mass structure misses.
        """
        c = self.coefficients
        return float(c["b2"] / twomass.predicted_b2(c["a3"], c["a1"], c["b0"]))

    def dcgain(self) -> float:
        """Static deflection per unit actuator force (m/N): ``b0 / a0``."""
        return float(self.numerator[-1] / self.denominator[-1])


@dataclass(frozen=True)
class EquivalentModel:
    """Equivalent two-mass parameters and the coefficients they came from."""

    parameters: twomass.EquivalentParameters
    transfer_function: DeflectionTransferFunction

    @property
    def coefficients(self) -> dict[str, float]:
        """The eq. (16) coefficients used."""
        return self.transfer_function.coefficients


def _index(labels: list[str], name: str, kind: str) -> int:
    if name not in labels:
        raise ValueError(f"the model has no {kind} named {name!r}; its {kind}s are {labels}")
    return labels.index(name)


def deflection_system(sys: control.StateSpace) -> control.StateSpace:
    """The single-input single-output system from ``u`` (N) to ``z1 - z4`` (m).

    Parameters
    ----------
    sys : control.StateSpace
        With an input ``u`` and outputs ``z1``, ``z4``.

    Returns
    -------
    control.StateSpace
        Same states; input ``u``, output ``deflection``.

    Examples
    --------
    >>> from qcar import paper, named_statespace
    >>> from qcar.equivalent import deflection_system
    >>> m = paper.MODEL_I
    >>> deflection_system(named_statespace(m.A, m.B, m.G, m.C)).output_labels
    ['deflection']
    """
    iu = _index(list(sys.input_labels), "u", "input")
    i1 = _index(list(sys.output_labels), "z1", "output")
    i4 = _index(list(sys.output_labels), "z4", "output")
    C, D = np.asarray(sys.C, dtype=float), np.asarray(sys.D, dtype=float)
    return control.ss(sys.A, np.asarray(sys.B)[:, [iu]], C[[i1]] - C[[i4]],
                      D[[i1], [iu]] - D[[i4], [iu]], inputs=["u"], outputs=["deflection"])


def deflection_transfer_function(
    sys: control.StateSpace, *, include_feedthrough: bool = True
) -> DeflectionTransferFunction:
    """Transfer function from ``u`` to the suspension deflection ``z1 - z4``.

    Uses ``c (sI - A)^-1 b = [det(sI - A + b c) - det(sI - A)] / det(sI - A)``
    with ``c = C[z1] - C[z4]`` and ``b = B[:, u]``, plus the feed-through
    ``D[z1, u] - D[z4, u]``.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time, with an input ``u`` (N) and outputs ``z1``, ``z4`` (m).
    include_feedthrough : bool
        Add the feed-through ``D`` (Model III's ``D_r``). The paper's Table 3
        is reproduced without it.

    Returns
    -------
    DeflectionTransferFunction

    Examples
    --------
    >>> from qcar import paper, named_statespace, deflection_transfer_function
    >>> m = paper.MODEL_II
    >>> tf = deflection_transfer_function(named_statespace(m.A, m.B, m.G, m.C))
    >>> f"{tf.coefficients['a0']:.4e}"
    '1.3769e+05'
    """
    if not isinstance(sys, control.StateSpace):
        raise TypeError(f"expected a control.StateSpace, got {type(sys).__name__}")
    if not sys.isctime():
        raise ValueError("deflection_transfer_function needs a continuous-time model")
    iu = _index(list(sys.input_labels), "u", "input")
    i1 = _index(list(sys.output_labels), "z1", "output")
    i4 = _index(list(sys.output_labels), "z4", "output")
    A = np.asarray(sys.A, dtype=float)
    b = np.asarray(sys.B, dtype=float)[:, [iu]]
    c = np.asarray(sys.C, dtype=float)[[i1]] - np.asarray(sys.C, dtype=float)[[i4]]
    d = float(sys.D[i1, iu] - sys.D[i4, iu]) if include_feedthrough else 0.0
    denominator = np.real(np.poly(A))
    numerator = np.real(np.poly(A - b @ c)) - denominator + d * denominator
    return DeflectionTransferFunction(numerator=numerator, denominator=denominator)


def equivalent_parameters(
    sys: control.StateSpace, *, include_feedthrough: bool = True
) -> EquivalentModel:
    """Equivalent two-mass parameters of a 4-state model (paper Section 3).

    Takes the transfer function ``u -> z1 - z4`` (eq. 16) and applies the
    eq. (17) algorithm (:func:`qcar.twomass.equivalent_parameters`).

    Parameters
    ----------
    sys : control.StateSpace
        A 4-state continuous-time model with input ``u`` (N) and outputs
        ``z1``, ``z4`` (m).
    include_feedthrough : bool
        Passed to :func:`deflection_transfer_function`.

    Returns
    -------
    EquivalentModel
        ``parameters`` (ks in N/m, bs in N s/m, ms and mu in kg, kt in N/m)
        and the ``transfer_function`` they came from.

    Raises
    ------
    ValueError
        If the model is not of order 4, or its coefficients give a
        non-physical parameter.

    Examples
    --------
    >>> from qcar import paper, named_statespace, equivalent_parameters
    >>> m = paper.MODEL_I
    >>> p = equivalent_parameters(named_statespace(m.A, m.B, m.G, m.C)).parameters
    >>> f"{p.mu:.2f} kg"
    '132.82 kg'
    """
    tf = deflection_transfer_function(sys, include_feedthrough=include_feedthrough)
    c = tf.coefficients
    params = twomass.equivalent_parameters(c["a3"], c["a2"], c["a1"], c["a0"], c["b0"])
    return EquivalentModel(parameters=params, transfer_function=tf)
