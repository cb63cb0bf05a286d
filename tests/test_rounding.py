"""Tests of qcar.rounding."""

import pytest

from qcar import paper, twomass
from qcar.rounding import half_unit, rounding_bound


@pytest.mark.parametrize("value, expected", [(36537.0, 0.5), (2167.8, 0.05), (9.0634e-3, 5e-8),
                                             (-3.8264e-4, 5e-9), (0.0, 0.0)])
def test_half_unit(value, expected):
    # Reference: five significant figures, the paper's printing.
    assert half_unit(value) == pytest.approx(expected, rel=1e-12)


def test_rounding_bound_of_a_ratio():
    # Reference: analytic: d(a/b) = da/b + a db/b^2 with da = 5e-5, db = 5e-5 (a=1, b=2).
    bound = rounding_bound(lambda c: {"r": c["a"] / c["b"]}, {"a": 1.0, "b": 2.0})
    assert bound["r"] == pytest.approx(5e-5 / 2 + 5e-5 / 4, rel=1e-6)


def test_table4_differences_are_within_rounding_except_model_iii_ks_bs():
    # Reference: paper Table 4 from Table 3. Every difference is explained by
    # the rounding of Table 3 plus that of Table 4 itself, except Model III's
    # ks and bs: both are a ratio over b0 and both sit 1e-4 high, as if the
    # authors' b0 were 3.7827 rather than the printed 3.7823.
    def eq17(c):
        return twomass.equivalent_parameters(**c).as_dict()

    outside = set()
    for model in ("Model I", "Model II", "Model III"):
        coeffs = {k: paper.TABLE_3[model][k] for k in ("a3", "a2", "a1", "a0", "b0")}
        ours, bound = eq17(coeffs), rounding_bound(eq17, coeffs)
        for k in paper.PARAMETER_NAMES:
            printed = paper.TABLE_4[model][k]
            if abs(ours[k] - printed) > bound[k] + half_unit(printed):
                outside.add((model, k))
                assert abs(ours[k] / printed - 1) < 1.5e-4, (model, k)
    assert outside == {("Model III", "ks"), ("Model III", "bs")}


def test_table5_arx_row_within_rounding():
    # Reference: paper Table 5 "ARX model" from eq. (18).
    def eq17(c):
        return twomass.equivalent_parameters(**c).as_dict()

    coeffs = {k: paper.EQ_18[k] for k in ("a3", "a2", "a1", "a0", "b0")}
    ours, bound = eq17(coeffs), rounding_bound(eq17, coeffs)
    for k in paper.PARAMETER_NAMES:
        printed = paper.TABLE_5["ARX model"][k]
        assert abs(ours[k] - printed) <= bound[k] + half_unit(printed), k
