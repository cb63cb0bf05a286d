"""How much of a difference the paper's printed rounding can explain.

The paper prints its matrices and coefficients to five significant figures.
A value recomputed from printed inputs can differ from the printed result by
as much as the inputs' rounding moves it, plus the rounding of the printed
result itself. :func:`rounding_bound` estimates the first part to first
order; :func:`half_unit` gives the second.

Examples
--------
>>> from qcar.rounding import half_unit
>>> half_unit(2167.8)
0.05
"""

from __future__ import annotations

import math
from typing import Callable, Mapping

import numpy as np

__all__ = ["PRINTED_SIGNIFICANT_FIGURES", "half_unit", "rounding_bound", "rounding_spread"]

#: The paper prints matrices, Table 3 and eq. (18) as d.dddd x 10^k.
PRINTED_SIGNIFICANT_FIGURES = 5


def half_unit(value: float, significant: int = PRINTED_SIGNIFICANT_FIGURES) -> float:
    """Half a unit in the last place of ``value`` printed to ``significant`` figures.

    Parameters
    ----------
    value : float
        A printed value, in any unit; zero is taken as exact.
    significant : int
        Significant figures printed.

    Returns
    -------
    float
        In the unit of ``value``.

    Examples
    --------
    >>> half_unit(1.3819e5)
    5.0
    """
    if value == 0:
        return 0.0
    exponent = math.floor(math.log10(abs(value)))
    return 0.5 * 10.0 ** (exponent - significant + 1)


def rounding_bound(
    func: Callable[[Mapping[str, float]], Mapping[str, float]],
    inputs: Mapping[str, float],
    significant: int = PRINTED_SIGNIFICANT_FIGURES,
) -> dict[str, float]:
    """First-order worst-case change of ``func``'s outputs under input rounding.

    Each input is moved by half a unit in its last printed place, one at a
    time; the absolute changes of each output are summed.

    Parameters
    ----------
    func : callable
        Maps a mapping of inputs to a mapping of outputs.
    inputs : mapping
        The printed inputs.
    significant : int
        Significant figures the inputs were printed to.

    Returns
    -------
    dict
        For each output, the bound on its change, in the output's unit.

    Examples
    --------
    >>> from qcar.rounding import rounding_bound
    >>> bound = rounding_bound(lambda c: {"ratio": c["a"] / c["b"]}, {"a": 1.0, "b": 2.0})
    >>> f"{bound['ratio']:.2e}"
    '3.75e-05'
    """
    base = func(inputs)
    bound = {k: 0.0 for k in base}
    for name, value in inputs.items():
        step = half_unit(value, significant)
        if step == 0:
            continue
        up = func({**inputs, name: value + step})
        down = func({**inputs, name: value - step})
        for k in bound:
            bound[k] += abs(up[k] - down[k]) / 2.0
    return bound


def rounding_spread(
    func: Callable[..., Mapping[str, float]],
    arrays: Mapping[str, np.ndarray],
    samples: int = 200,
    seed: int = 2000,
    significant: int = PRINTED_SIGNIFICANT_FIGURES,
) -> dict[str, float]:
    """Largest change of ``func``'s outputs when printed arrays are re-rounded.

    Every entry of every array moves by an independent uniform amount within
    half a unit in its last printed place (zeros stay exact), ``samples``
    times; the largest absolute change of each output is returned. Suited
    to matrices, where :func:`rounding_bound`'s one-at-a-time sum is loose.

    Parameters
    ----------
    func : callable
        Called as ``func(**arrays)``; returns a mapping of outputs.
    arrays : mapping
        Printed arrays (or scalars) by keyword.
    samples : int
        Number of perturbed copies.
    seed : int
        Seed of the random generator, for reproducible results.
    significant : int
        Significant figures the arrays were printed to.

    Returns
    -------
    dict
        For each output, the largest absolute change seen, in its unit.

    Examples
    --------
    >>> import numpy as np
    >>> from qcar.rounding import rounding_spread
    >>> spread = rounding_spread(lambda a: {"sum": float(np.sum(a))}, {"a": np.array([1.0, 2.0])})
    >>> spread["sum"] < 5e-5 + 5e-5
    True
    """
    rng = np.random.default_rng(seed)
    units = {k: np.vectorize(lambda v: half_unit(float(v), significant))(np.asarray(a, dtype=float))
             for k, a in arrays.items()}
    base = func(**arrays)
    spread = {k: 0.0 for k in base}
    for _ in range(samples):
        moved = {k: np.asarray(a, dtype=float) + units[k] * rng.uniform(-1, 1, np.shape(a))
                 for k, a in arrays.items()}
        out = func(**moved)
        for k in spread:
            spread[k] = max(spread[k], abs(out[k] - base[k]))
    return spread
