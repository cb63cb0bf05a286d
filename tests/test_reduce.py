"""Tests of qcar.reduce on systems with known answers."""

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

import qcar
from qcar import reduce


def known_system(seed=7, pairs=((-1.0, 6.0), (-8.0, 50.0), (-30.0, 150.0), (-80.0, 400.0)), real=(-900.0,)):
    """A random 9-state system with prescribed poles and the paper's signal names."""
    rng = np.random.default_rng(seed)
    blocks = [np.array([[s, w], [-w, s]]) for s, w in pairs] + [np.array([[r]]) for r in real]
    n = sum(b.shape[0] for b in blocks)
    Am = np.zeros((n, n))
    at = 0
    for b in blocks:
        Am[at:at + b.shape[0], at:at + b.shape[0]] = b
        at += b.shape[0]
    T = rng.standard_normal((n, n))
    A = T @ Am @ np.linalg.inv(T)
    poles = np.concatenate([[s + 1j * w, s - 1j * w] for s, w in pairs] + [list(real)])
    sys = control.ss(A, rng.standard_normal((n, 2)), rng.standard_normal((4, n)), np.zeros((4, 2)),
                     inputs=["u", "w"], outputs=["z1", "z1dot", "z4", "z4dot"])
    return sys, poles


@pytest.mark.parametrize("n", [2, 4, 6])
def test_modal_truncation_keeps_the_slowest_poles(n):
    # Reference: the prescribed poles, slowest first.
    sys, poles = known_system()
    reduced = reduce.modal_truncation(sys, n).sys
    expected = sorted(poles, key=lambda p: (abs(p), p.imag))[:n]
    assert_allclose(sorted(np.linalg.eigvals(reduced.A), key=lambda p: (abs(p), p.imag)), expected, rtol=1e-8)
    assert reduced.input_labels == ["u", "w"] and reduced.output_labels == ["z1", "z1dot", "z4", "z4dot"]


def test_modal_truncation_is_real_block_diagonal():
    # Reference: paper Section 2.3.1, the printed A_r of Model I.
    A = reduce.modal_truncation(known_system()[0], 4).sys.A
    assert_allclose(A[0, 1], -A[1, 0]) and assert_allclose(A[0, 0], A[1, 1])
    assert np.all(A[:2, 2:] == 0) and np.all(A[2:, :2] == 0)


@pytest.mark.parametrize("n", [2, 4, 6, 8])
def test_balanced_truncation_meets_the_error_bound(n):
    # Reference: Moore (1981) / Glover: ||G - G_r||_inf <= 2 (sum of the discarded Hankel singular values).
    sys, _ = known_system()
    model = reduce.balanced_truncation(sys, n)
    error = control.linfnorm(sys - model.sys)[0]
    bound = 2 * model.hankel_singular_values[n:].sum()
    assert error <= bound * (1 + 1e-8)
    assert error >= model.hankel_singular_values[n] * (1 - 1e-6)  # and the lower bound


@pytest.mark.parametrize("n", [2, 4, 6])
def test_singular_perturbation_matches_the_static_gain(n):
    # Reference: residualisation keeps G(0) exactly.
    sys, _ = known_system()
    model = reduce.singular_perturbation(sys, n)
    assert_allclose(model.sys.dcgain(), sys.dcgain(), rtol=1e-9, atol=1e-12)
    D_r, E_r = model.feedthrough
    assert D_r.shape == E_r.shape == (4, 1)


def test_refuses_marginally_stable_model():
    sys, _ = known_system(pairs=((0.0, 6.0), (-8.0, 50.0)), real=())
    for method in reduce.REDUCTIONS.values():
        with pytest.raises(ValueError, match="not asymptotically stable"):
            method(sys, 2)


def test_refuses_an_order_that_splits_a_pair():
    with pytest.raises(ValueError, match="order 3 splits the complex pair"):
        reduce.modal_truncation(known_system()[0], 3)


def test_refuses_bad_order():
    with pytest.raises(ValueError, match="order must be an integer from 1 to 8"):
        reduce.balanced_truncation(known_system()[0], 9)


def test_three_reductions_of_the_compliance_double_wishbone_agree():
    # Reference: paper Section 2.3.4, Table 2: the three models' retained
    # eigenvalues agree within 1 %.
    full = qcar.QuarterCar("double_wishbone", "compliance").linearize()
    eig = {}
    for name, method in reduce.REDUCTIONS.items():
        lam = np.linalg.eigvals(method(full, 4).sys.A)
        eig[name] = np.array(sorted(lam[lam.imag > 0], key=abs))
    for name in ("Model II", "Model III"):
        assert_allclose(eig[name], eig["Model I"], rtol=1e-2)


def test_step_error_is_zero_for_the_model_itself_and_small_at_order_four():
    # Reference: identity; and the chapter's criterion: four states within 10 %.
    full = qcar.QuarterCar("double_wishbone", "compliance").linearize()
    assert reduce.step_error(full, full) == 0.0
    assert reduce.step_error(full, reduce.balanced_truncation(full, 4).sys) < 0.1


def test_macpherson_compliance_reductions():
    # Reference: paper Section 2.3.4 warns that dominant modes and the most
    # controllable-observable states need not coincide. On our MacPherson
    # compliance model Model I keeps bounce and hop and gives parameters
    # within 30 % of the component data (paper Table 6), while balanced
    # truncation to 4 states keeps the wheel hop and a 16.6 Hz mode instead of
    # the body bounce.
    full = qcar.QuarterCar("macpherson", "compliance").linearize()
    data = qcar.load_layout("macpherson").component_data
    p = qcar.equivalent_parameters(reduce.modal_truncation(full, 4).sys).parameters.as_dict()
    assert all(abs(p[k] / data[k] - 1) < 0.3 for k in data)
    lam = np.linalg.eigvals(reduce.balanced_truncation(full, 4).sys.A)
    assert np.min(np.abs(lam)) / (2 * np.pi) > 5.0
    lam6 = np.linalg.eigvals(reduce.balanced_truncation(full, 6).sys.A)
    assert np.min(np.abs(lam6)) / (2 * np.pi) < 1.5  # the bounce returns at order 6
