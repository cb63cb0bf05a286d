"""Tests of qcar.identify: ARX and output-error identification of eq. (16)."""

import control
import numpy as np
import pytest

import qcar
from qcar import identify, paper, twomass

COEFFICIENTS = ("a3", "a2", "a1", "a0", "b0")


@pytest.fixture(scope="module")
def known():
    """A known 4th-order continuous system: the two-mass model of paper Table 4, Model I."""
    params = paper.TABLE_4["Model I"]
    c = twomass.coefficients(**params)
    tf = control.tf([c["b2"], c["b1"], c["b0"]], [1.0, c["a3"], c["a2"], c["a1"], c["a0"]])
    return tf, c


def held_response(tf, t, u):
    return identify.held_response(tf, t, u)


@pytest.mark.parametrize("kind", ["step", "prbs", "chirp"])
def test_arx_noise_free_recovers_the_coefficients(known, kind):
    # Reference: the known system's eq. (16) coefficients (analytic two-mass model), within 0.5 %.
    tf, c = known
    t = np.arange(601) / 200.0
    u = {"step": 1000.0 * (t >= 0.15), "prbs": 1000.0 * np.sign(np.sin(7.3 * t + 0.4 * np.cos(31 * t))),
         "chirp": 1000.0 * np.sin(2 * np.pi * (0.2 * t + 3.3 * t**2))}[kind]
    fit = identify.arx(t, u, held_response(tf, t, u))
    for name in COEFFICIENTS:
        assert fit.coefficients[name] == pytest.approx(c[name], rel=5e-3), name


def test_output_error_with_one_percent_noise(known):
    # Reference: the known system, within 2 %, with 1 % RMS output noise (seed 11).
    tf, c = known
    t = np.arange(801) / 200.0
    rng = np.random.default_rng(11)
    u = 1000.0 * np.repeat(np.where(rng.random(161) < 0.5, -1.0, 1.0), 5)[:t.size]
    y = held_response(tf, t, u)
    y_noisy = y + 0.01 * np.sqrt(np.mean(y**2)) * rng.standard_normal(t.size)
    # started, as an engineer would, from the nominal two-mass model (paper Table 4 component data)
    fit = identify.output_error(t, u, y_noisy, start=twomass.coefficients(**paper.COMPONENT_DATA_DOUBLE_WISHBONE))
    for name in COEFFICIENTS:
        assert fit.coefficients[name] == pytest.approx(c[name], rel=2e-2), name
    assert fit.fit_percent > 98.0


def test_zoh_inversion_round_trip(known):
    # Reference: control.c2d(zoh) followed by its inverse gives back the system.
    tf, _ = known
    sysc = control.ss(tf)
    back = identify.continuous_from_zoh(control.c2d(sysc, 0.005, method="zoh"))
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(back.A)),
                               np.sort_complex(np.linalg.eigvals(sysc.A)), rtol=1e-8)


def test_experiment_on_the_coaxial_layout_gives_its_component_data():
    # Reference: the coaxial layout's component data (analytic two-mass model), within 0.5 %.
    data = identify.experiment(qcar.QuarterCar("coaxial"), "prbs", duration=3.0, rate=200.0, linear=True)
    p = twomass.equivalent_parameters(**identify.arx(data.t, data.u, data.y).coefficients).as_dict()
    for key, value in paper.COMPONENT_DATA_DOUBLE_WISHBONE.items():
        assert p[key] == pytest.approx(value, rel=5e-3), key


@pytest.mark.parametrize("t, u, y, message", [
    (np.arange(100) / 100, np.ones(99), np.ones(100), "same length"),
    (np.sort(np.random.default_rng(0).random(100)), np.arange(100.0), np.ones(100), "not uniform"),
    (np.arange(20) / 100, np.arange(20.0), np.ones(20), "too few samples"),
    (np.arange(100) / 100, np.ones(100), np.arange(100.0), "input is constant"),
])
def test_bad_data_raise(t, u, y, message):
    with pytest.raises(ValueError, match=message):
        identify.arx(t, u, y)


def test_noise_has_the_stated_snr():
    data = identify.experiment(qcar.QuarterCar("coaxial"), "step", duration=2.0, rate=100.0, snr_db=20.0,
                               seed=3, linear=True)
    rms = np.sqrt(np.mean(data.y_clean**2))
    assert data.noise == pytest.approx(rms / 10.0, rel=1e-12)
    assert np.std(data.y - data.y_clean) == pytest.approx(data.noise, rel=0.15)


def test_arx_on_the_nonlinear_double_wishbone_matches_the_model_route():
    # Reference: the linearised model's own eq. (17) parameters (the model route);
    # issue acceptance: noise-free step data within 1 %.
    car = qcar.QuarterCar("double_wishbone")
    reference = qcar.equivalent_parameters(car.linearize()).parameters.as_dict()
    data = identify.experiment(car, "step", duration=3.0, rate=200.0, amplitude=100.0)
    assert identify.parameter_errors(identify.arx(data.t, data.u, data.y), reference) < 1e-2
