"""Tests of qcar.plots: tables print deterministically, figures draw."""

import math

import matplotlib
import pytest

matplotlib.use("Agg")

from qcar import paper, plots, twomass  # noqa: E402


def test_format_value_fixed_precision():
    assert plots.format_value(331776.9664) == "331777"
    assert plots.format_value(9.0634e-3) == "0.0090634"
    assert plots.format_value(1.2e-9) == "1.20000e-09"
    assert plots.format_value(complex(-8.4582, 51.584)) == "-8.4582 ± 51.584j"


def test_comparison_relative_difference_and_text():
    # Reference: hand computation: (36536.9 - 36537) / 36537.
    c = plots.compare("Table 4", {"Model I": {"ks": 36537.0}}, {"Model I": {"ks": 36536.9}},
                      unit={"ks": "N/m"})
    assert c.relative_differences[0] == pytest.approx(-0.1 / 36537, rel=1e-9)
    text = repr(c)
    assert "ks (N/m)" in text and "-0.0003 %" in text
    assert "<table" in c._repr_html_()


def test_comparison_within_rounding_needs_bounds():
    c = plots.compare("t", {"g": {"x": 1.0}}, {"g": {"x": 1.1}})
    with pytest.raises(ValueError, match="no rounding bounds"):
        c.within_rounding
    c = plots.compare("t", {"g": {"x": 1.0}}, {"g": {"x": 1.1}}, bounds={"g": {"x": 0.05}})
    assert not c.within_rounding[0]


def test_missing_printed_value_gives_nan():
    c = plots.compare("t", {}, {"g": {"x": 1.0}})
    assert math.isnan(c.relative_differences[0])


def test_figures_draw():
    fig = plots.draw_two_mass()
    assert len(fig.axes) == 1
    sys = twomass.two_mass_model(paper.COMPONENT_DATA_DOUBLE_WISHBONE)
    fig = plots.deflection_step_responses({"nominal": sys}, t_final=1.0)
    line = fig.axes[0].lines[0]
    # Reference: static deflection u / ks, approached after 1 s of a damped response.
    assert line.get_ydata()[-1] == pytest.approx(1e3 * 1000.0 / 37278.0, rel=0.05)
