"""Summaries of multibody models: state counts, modes, equilibrium.

Shared by the book's chapters and (later) the ``qcar report`` command.

Examples
--------
>>> import qcar
>>> from qcar.report import oscillatory_modes
>>> modes = oscillatory_modes(qcar.QuarterCar("coaxial").linearize())
>>> [f"{m['fn']:.2f} Hz" for m in modes]
['1.45 Hz', '10.77 Hz']
"""

from __future__ import annotations

import numpy as np

from qcar import paper
from qcar.multibody import QuarterCar
from qcar.tables import Table

__all__ = ["oscillatory_modes", "state_counts", "modes_table"]


def oscillatory_modes(sys, count: int = 2) -> list[dict]:
    """The ``count`` slowest oscillatory modes of a linear model.

    Parameters
    ----------
    sys : control.StateSpace
    count : int

    Returns
    -------
    list of dict
        ``lambda`` (1/s, upper half plane), ``fn`` (undamped natural
        frequency ``|lambda|/2 pi``, Hz) and ``zeta`` (damping ratio).
    """
    lam = np.linalg.eigvals(np.asarray(sys.A))
    lam = sorted((x for x in lam if x.imag > 1e-9), key=abs)[:count]
    return [{"lambda": complex(x), "fn": float(abs(x) / (2 * np.pi)), "zeta": float(-x.real / abs(x))} for x in lam]


def state_counts(cars: dict[str, QuarterCar]) -> Table:
    """Coordinates, loop constraints, degrees of freedom and states of each
    model, beside the paper's ADAMS double wishbone (Section 2.2)."""
    rows = [(name, car.n, 3 * len(car._closures), car.mobility, car.state_count)
            for name, car in cars.items()]
    rows.append(("paper: ADAMS double wishbone", "", "", paper.DEGREES_OF_FREEDOM, paper.STATE_COUNT))
    return Table(["model", "tree coordinates", "loop constraints", "degrees of freedom", "states"], rows,
                 title="Model size")


def modes_table(systems: dict, count: int = 2) -> Table:
    """Natural frequency (Hz) and damping ratio of the slowest modes of each system."""
    rows = []
    for name, sys in systems.items():
        modes = oscillatory_modes(sys, count)
        rows.append((name, *[v for m in modes for v in (m["fn"], m["zeta"])]))
    columns = ["model"] + [c for i in range(count) for c in (f"f{i + 1} (Hz)", f"zeta{i + 1}")]
    return Table(columns, rows, title="Slowest modes", digits=4)
