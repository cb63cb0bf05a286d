"""The book's figure vocabulary.

Chapters call these so that they read as prose plus results; tables are in
:mod:`qcar.tables`. Nothing in qcar imports this module.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from qcar.equivalent import deflection_system

__all__ = ["draw_two_mass", "deflection_step_responses"]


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
