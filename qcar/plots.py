"""The book's figure and table vocabulary.

Chapters call these so that they read as prose plus results. Tables render as
HTML in the book and as fixed-precision text everywhere else, so stored
notebook outputs are reproducible to the character.

Nothing in qcar imports this module.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from qcar.equivalent import deflection_system

__all__ = [
    "Table",
    "Comparison",
    "compare",
    "format_value",
    "draw_two_mass",
    "deflection_step_responses",
]


def format_value(value, digits: int = 6) -> str:
    """Fixed-precision text for a real or complex number.

    Examples
    --------
    >>> format_value(331776.96), format_value(complex(-1.34, 6.98))
    ('331777', '-1.34 ± 6.98j')
    """
    if value is None:
        return ""
    if isinstance(value, (complex, np.complexfloating)):
        if value.imag == 0:
            return format_value(value.real, digits)
        return f"{format_value(value.real, digits)} ± {format_value(abs(value.imag), digits)}j"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    value = float(value)
    if value == 0:
        return "0"
    if 1e-3 <= abs(value) < 1e7:
        return f"{value:.{digits}g}"
    return f"{value:.{digits - 1}e}"


@dataclass(frozen=True)
class Table:
    """A small table that shows as HTML in the book and as text elsewhere.

    Parameters
    ----------
    columns : sequence of str
        Column headings.
    rows : sequence of sequence
        Cells; numbers are formatted with :func:`format_value`.
    title : str
        Shown above the table.
    digits : int
        Significant figures for numbers.
    """

    columns: Sequence[str]
    rows: Sequence[Sequence]
    title: str = ""
    digits: int = 6

    def _cells(self) -> list[list[str]]:
        return [[format_value(c, self.digits) for c in row] for row in self.rows]

    def __repr__(self) -> str:
        cells = [list(self.columns)] + self._cells()
        widths = [max(len(r[i]) for r in cells) for i in range(len(self.columns))]
        lines = ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in cells]
        lines.insert(1, "  ".join("-" * w for w in widths))
        return "\n".join(([self.title] if self.title else []) + lines)

    def _repr_html_(self) -> str:
        head = "".join(f"<th>{html.escape(c)}</th>" for c in self.columns)
        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
            for row in self._cells()
        )
        caption = f"<caption>{html.escape(self.title)}</caption>" if self.title else ""
        return f'<table class="qcar-table">{caption}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def _relative(ours, printed) -> float:
    if printed == 0:
        return math.nan
    return abs(ours - printed) / abs(printed) if isinstance(printed, complex) or isinstance(
        ours, complex) else (ours - printed) / abs(printed)


@dataclass(frozen=True)
class Comparison:
    """The paper's values beside ours, with the relative differences.

    Attributes
    ----------
    title : str
    rows : tuple
        ``(group, quantity, printed, ours)`` per row; ``printed`` may be None
        where the paper prints nothing.
    bounds : tuple or None
        Per row, how far ``ours`` may be from ``printed`` through printed
        rounding alone (same unit as the values), or None.
    """

    title: str
    rows: tuple
    bounds: tuple | None = None
    digits: int = 6
    unit: Mapping[str, str] = field(default_factory=dict)

    @property
    def relative_differences(self) -> np.ndarray:
        """``(ours - printed) / |printed|`` per row (magnitude for complex values)."""
        return np.array([
            math.nan if p is None else _relative(o, p) for _, _, p, o in self.rows
        ])

    @property
    def max_relative_difference(self) -> float:
        """The largest magnitude of :attr:`relative_differences`."""
        return float(np.nanmax(np.abs(self.relative_differences)))

    @property
    def within_rounding(self) -> np.ndarray:
        """Per row, whether the difference is no larger than the rounding bound."""
        if self.bounds is None:
            raise ValueError(f"{self.title}: no rounding bounds were given")
        return np.array([abs(o - p) <= b for (_, _, p, o), b in zip(self.rows, self.bounds)])

    def table(self) -> Table:
        columns = ["", "quantity", "paper", "qcar", "difference"]
        if self.bounds is not None:
            columns += ["rounding allows", "within rounding"]
        rows = []
        for i, ((group, quantity, printed, ours), rel) in enumerate(
                zip(self.rows, self.relative_differences)):
            name = f"{quantity} ({self.unit[quantity]})" if quantity in self.unit else quantity
            diff = "" if math.isnan(rel) else f"{100 * rel:+.4f} %"
            if printed is not None and (isinstance(printed, complex) or isinstance(ours, complex)):
                diff = f"{100 * rel:.4f} %"
            row = [group, name, printed, ours, diff]
            if self.bounds is not None:
                bound = self.bounds[i]
                row += [f"{100 * bound / abs(printed):.4f} %", bool(self.within_rounding[i])]
            rows.append(row)
        return Table(columns, rows, self.title, self.digits)

    def __repr__(self) -> str:
        return repr(self.table())

    def _repr_html_(self) -> str:
        return self.table()._repr_html_()


def compare(
    title: str,
    printed: Mapping[str, Mapping[str, float]],
    ours: Mapping[str, Mapping[str, float]],
    quantities: Sequence[str] | None = None,
    bounds: Mapping[str, Mapping[str, float]] | None = None,
    unit: Mapping[str, str] | None = None,
    digits: int = 6,
) -> Comparison:
    """Build a :class:`Comparison` from nested mappings ``group -> quantity -> value``.

    Parameters
    ----------
    title : str
    printed, ours : mapping
        ``{group: {quantity: value}}``; groups are taken from ``ours``.
    quantities : sequence of str, optional
        Which quantities, in order; default all of each group in ``ours``.
    bounds : mapping, optional
        ``{group: {quantity: bound}}``, see :attr:`Comparison.bounds`.
    unit : mapping, optional
        ``{quantity: unit}`` for the headings.
    digits : int
        Significant figures shown.

    Examples
    --------
    >>> c = compare("t", {"m": {"x": 2.0}}, {"m": {"x": 2.001}})
    >>> f"{c.max_relative_difference:.4f}"
    '0.0005'
    """
    rows, row_bounds = [], []
    for group, values in ours.items():
        for q in (quantities or list(values)):
            rows.append((group, q, printed.get(group, {}).get(q), values[q]))
            if bounds is not None:
                row_bounds.append(bounds[group][q])
    return Comparison(title, tuple(rows), tuple(row_bounds) if bounds is not None else None,
                      digits, dict(unit or {}))


# --- figures ---------------------------------------------------------------


def _zigzag(ax, x, y0, y1, width=0.12, turns=6, **style):
    lead = 0.15 * (y1 - y0)
    ys = np.linspace(y0 + lead, y1 - lead, 2 * turns + 1)
    xs = x + width * np.array([0] + [(-1) ** k for k in range(1, 2 * turns)] + [0])
    ax.plot([x, x, *xs, x, x], [y0, y0 + lead, *ys, y1 - lead, y1], **style)


def _damper(ax, x, y0, y1, width=0.12, **style):
    mid = 0.5 * (y0 + y1)
    ax.plot([x, x], [y0, mid + 0.1], **style)
    ax.plot([x - width, x - width, x + width, x + width], [mid + 0.25, mid - 0.15, mid - 0.15, mid + 0.25], **style)
    ax.plot([x - 0.8 * width, x + 0.8 * width], [mid + 0.1, mid + 0.1], **style)
    ax.plot([x, x], [mid + 0.1, y1], **style)


def _mass(ax, x0, x1, y0, y1, label):
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="0.88", edgecolor="k", lw=1.5))
    ax.text(0.5 * (x0 + x1), 0.5 * (y0 + y1), label, ha="center", va="center", fontsize=14)


def _coordinate(ax, x, y, label):
    ax.annotate("", xy=(x, y + 0.45), xytext=(x, y), arrowprops=dict(arrowstyle="->", lw=1.2))
    ax.plot([x - 0.08, x + 0.08], [y, y], "k", lw=1)
    ax.text(x + 0.08, y + 0.3, label, fontsize=12, va="center")


def draw_two_mass(ax=None):
    """Draw the two-mass quarter-car model of the paper's Figs 1 and 2b.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(4.2, 5.0))
    else:
        fig = ax.figure
    line = dict(color="k", lw=1.3)
    # road and tyre
    ax.plot([-0.9, 0.9], [0, 0], "k", lw=1.5)
    for xh in np.linspace(-0.85, 0.85, 12):
        ax.plot([xh, xh - 0.1], [0, -0.12], "k", lw=0.8)
    _coordinate(ax, 0.75, 0.05, "$w$")
    _zigzag(ax, 0.0, 0.0, 1.0, **line)
    ax.text(0.18, 0.5, "$k_t$", fontsize=13, va="center")
    # unsprung mass
    _mass(ax, -0.6, 0.6, 1.0, 1.6, "$m_u$")
    _coordinate(ax, 0.75, 1.3, "$z_u$")
    # suspension: spring, damper, actuator
    _zigzag(ax, -0.35, 1.6, 2.8, **line)
    ax.text(-0.55, 2.2, "$k_s$", fontsize=13, va="center", ha="right")
    _damper(ax, 0.0, 1.6, 2.8, **line)
    ax.text(0.17, 2.42, "$b_s$", fontsize=13, va="center")
    ax.plot([0.38, 0.38], [1.6, 2.8], color="tab:red", lw=1.3)
    ax.annotate("", xy=(0.38, 2.75), xytext=(0.38, 2.25), arrowprops=dict(arrowstyle="->", color="tab:red"))
    ax.annotate("", xy=(0.38, 1.65), xytext=(0.38, 2.15), arrowprops=dict(arrowstyle="->", color="tab:red"))
    ax.text(0.45, 2.2, "$u$", fontsize=13, va="center", color="tab:red")
    # sprung mass
    _mass(ax, -0.6, 0.6, 2.8, 3.5, "$m_s$")
    _coordinate(ax, 0.75, 3.15, "$z_s$")
    ax.set_xlim(-1.0, 1.15)
    ax.set_ylim(-0.25, 3.7)
    ax.set_aspect("equal")
    ax.axis("off")
    return fig


def deflection_step_responses(systems: Mapping, t_final: float = 3.0, amplitude: float = 1000.0,
                              styles: Mapping | None = None, ax=None):
    """Suspension deflection ``z1 - z4`` after an actuator force step.

    Parameters
    ----------
    systems : mapping
        Label to ``control.StateSpace`` with input ``u`` (N) and outputs
        ``z1``, ``z4`` (m).
    t_final : float
        Duration (s).
    amplitude : float
        Force step (N).
    styles : mapping, optional
        Label to matplotlib line style keywords.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import control
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
    else:
        fig = ax.figure
    t = np.linspace(0.0, t_final, 1501)
    for label, sys in systems.items():
        response = control.forced_response(deflection_system(sys), t, amplitude * np.ones_like(t))
        ax.plot(t, 1e3 * np.squeeze(response.outputs), label=label, **(styles or {}).get(label, {}))
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"$z_s - z_u$ (mm)")
    ax.set_title(f"Suspension deflection after a {amplitude:g} N actuator step")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig
