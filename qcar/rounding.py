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

__all__ = ["PRINTED_SIGNIFICANT_FIGURES", "half_unit", "rounding_bound"]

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
