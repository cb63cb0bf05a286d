"""Tests of qcar.plots: the figures draw what they say."""

import matplotlib
import pytest

matplotlib.use("Agg")

from qcar import paper, plots, twomass  # noqa: E402


def test_figures_draw():
    fig = plots.draw_two_mass()
    assert len(fig.axes) == 1
    sys = twomass.two_mass_model(paper.COMPONENT_DATA_DOUBLE_WISHBONE)
    fig = plots.deflection_step_responses({"nominal": sys}, t_final=1.0)
    line = fig.axes[0].lines[0]
    # Reference: static deflection u / ks, approached after 1 s of a damped response.
    assert line.get_ydata()[-1] == pytest.approx(1e3 * 1000.0 / 37278.0, rel=0.05)
