"""Tests of qcar.multibody: the DART quarter cars, their equilibrium,
linearisation and nonlinear simulation."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import qcar
import qcar.multibody as multibody
from qcar import twomass


@pytest.fixture(scope="module")
def cars():
    return {name: qcar.QuarterCar(name) for name in ("coaxial", "double_wishbone", "macpherson")}


def two_mass_coordinates(car):
    """The linear model in the coordinates [z1, z1dot, z4, z4dot]: eq. (13)'s x = C z."""
    m = car.matrices()
    T = m.C_out
    return T @ m.A @ np.linalg.inv(T), T @ m.B, T @ m.G


def test_coaxial_is_the_analytic_two_mass_model(cars):
    # Reference: analytic two-mass model, qcar.twomass eq. (12), with the layout's component data.
    car = cars["coaxial"]
    A, B, G = two_mass_coordinates(car)
    A2, B2, G2 = twomass.two_mass_matrices(car.layout.component_data)
    for ours, exact in ((A, A2), (B, B2), (G, G2)):
        assert_allclose(ours, exact, rtol=1e-6, atol=1e-6 * np.max(np.abs(exact)))


def test_coaxial_gives_back_its_component_data(cars):
    # Reference: the layout's component data (paper Table 4 column), within 0.1 %.
    p = qcar.equivalent_parameters(cars["coaxial"].linearize()).parameters.as_dict()
    data = cars["coaxial"].layout.component_data
    assert_allclose([p[k] for k in data], [data[k] for k in data], rtol=1e-3)


def random_state(car, seed=1):
    rng = np.random.default_rng(seed)
    q = car.project(car._retract(car.equilibrium().q, 0.01 * rng.standard_normal(car.n)))
    S, _ = car._null_space(q)
    return q, S @ (0.1 * rng.standard_normal(S.shape[1]))


@pytest.mark.parametrize("name", ["double_wishbone", "macpherson"])
def test_accelerations_do_not_depend_on_dart_time_step(cars, name):
    # Reference: no DART joint springs are used, so the skeleton's time step must not matter.
    car = cars[name]
    q, v = random_state(car)
    car.skeleton.setTimeStep(1e-3)
    a1, _ = car.accelerations(q, v, u=200.0, w=0.01)
    car.skeleton.setTimeStep(1e-9)
    a2, _ = car.accelerations(q, v, u=200.0, w=0.01)
    assert_allclose(a1, a2, rtol=0, atol=1e-12 * np.max(np.abs(a1)))


@pytest.mark.parametrize("name, variant", [("double_wishbone", "kinematic"), ("double_wishbone", "compliance"),
                                           ("macpherson", "kinematic")])
def test_equation_of_motion_residual(name, variant):
    # Reference: DART's own inverse dynamics, M vdot + c + g, against the applied
    # and constraint forces, and the acceleration-level loop constraint.
    car = qcar.QuarterCar(name, variant)
    q, v = random_state(car, seed=4)
    vdot, lam = car.accelerations(q, v, u=150.0, w=0.005)
    applied = car._generalized_forces(q, v, 150.0, 0.005) + np.asarray(car.skeleton.getCoriolisAndGravityForces())
    J = car._closure_jacobian()
    car.skeleton.setAccelerations(vdot)
    car.skeleton.computeInverseDynamics()
    inverse = np.asarray(car.skeleton.getForces())
    scale = np.max(np.abs(inverse))
    assert np.max(np.abs(inverse - applied - J.T @ lam)) < 1e-9 * scale
    car._set(q, v)
    assert np.max(np.abs(J @ vdot + car._closure_bias())) < 1e-9


@pytest.mark.parametrize("name", ["double_wishbone", "macpherson"])
def test_loops_closed_at_equilibrium(cars, name):
    car = cars[name]
    assert car.closure_residual() <= 1e-10
    assert car.equilibrium().force_residual < 1e-8


def test_kinematic_double_wishbone_frequencies(cars):
    # Reference: typical passenger car: body bounce near 1 Hz, wheel hop near 10 Hz.
    lam = np.linalg.eigvals(cars["double_wishbone"].linearize().A)
    f = np.sort(np.abs(lam[lam.imag > 0])) / (2 * np.pi)
    assert 0.8 < f[0] < 1.3 and 8.0 < f[1] < 13.0


@pytest.mark.parametrize("name", ["double_wishbone", "macpherson"])
def test_compliance_variant_is_high_order(name):
    # Reference: paper Section 2.2, 32 states; the issue asks at least 24.
    car = qcar.QuarterCar(name, "compliance")
    assert car.state_count >= 24
    assert car.linearize().nstates == car.state_count


def slow_pair(sys):
    lam = np.linalg.eigvals(sys.A)
    lam = lam[lam.imag > 0]
    return lam[np.argsort(np.abs(lam))][:2]


@pytest.mark.parametrize("name", ["double_wishbone", "macpherson"])
def test_stiff_bushings_tend_to_the_kinematic_model(cars, name):
    # Reference: the kinematic model is the limit of infinitely stiff bushings.
    kinematic = slow_pair(cars[name].linearize())
    stiff = slow_pair(qcar.QuarterCar(name, "compliance", bushing_scale=100).linearize())
    assert_allclose(stiff, kinematic, rtol=5e-3)


def test_linearisation_independent_of_finite_difference_step(monkeypatch):
    # Reference: central differences; a decade of step must not change A.
    results = []
    for step in (1e-5, 1e-6):
        monkeypatch.setattr(multibody, "_FD_STEP", step)
        results.append(qcar.QuarterCar("double_wishbone", "compliance").linearize().A)
    assert_allclose(results[0], results[1], rtol=1e-6, atol=1e-6 * np.max(np.abs(results[1])))


def test_road_step_final_offsets_are_a_rigid_shift(cars):
    # Reference: a road step lifts the whole car: body and wheel end up raised by the step.
    step = 0.025
    sim = cars["double_wishbone"].simulate(np.linspace(0.0, 9.0, 451), w=step)
    assert abs(sim.z1[-1] - step) < 1e-6
    assert abs(sim.z4[-1] - step) < 1e-6
    assert sim.closure_residual <= 1e-10
    gain = np.asarray(cars["double_wishbone"].linearize().dcgain())
    assert_allclose(gain[[0, 2], 1], [1.0, 1.0], rtol=1e-9)


@pytest.mark.parametrize("name", ["double_wishbone", "macpherson"])
def test_nonlinear_agrees_with_linear_at_small_amplitude(cars, name):
    # Reference: the linearisation: at 1 mm the peak responses agree within 1 %.
    import control

    car = cars[name]
    t = np.linspace(0.0, 2.0, 401)
    sim = car.simulate(t, w=0.001)
    lin = control.forced_response(car.linearize(), t, np.vstack([np.zeros_like(t), 0.001 * np.ones_like(t)]))
    for ours, linear in ((sim.z1, lin.outputs[0]), (sim.z4, lin.outputs[2])):
        assert np.max(np.abs(ours)) == pytest.approx(np.max(np.abs(linear)), rel=1e-2)


def test_simulation_converged_in_tolerance(cars):
    # Reference: the same run at 100 times tighter tolerances.
    t = np.linspace(0.0, 1.0, 101)
    a = cars["double_wishbone"].simulate(t, w=0.025)
    b = cars["double_wishbone"].simulate(t, w=0.025, rtol=1e-10, atol=1e-13)
    assert np.max(np.abs(a.z4 - b.z4)) < 1e-9


def test_actuator_static_response(cars):
    # Reference: analytic two-mass model: a steady actuator force lifts the body by
    # u / ks (coaxial) and leaves the wheel where it is (the force is internal).
    gain = np.asarray(cars["coaxial"].linearize().dcgain())
    assert gain[0, 0] == pytest.approx(1.0 / cars["coaxial"].layout.strut.spring_stiffness, rel=1e-9)
    for name in ("double_wishbone", "macpherson"):
        gain = np.asarray(cars[name].linearize().dcgain())
        assert gain[0, 0] > 0
        assert abs(gain[2, 0]) < 1e-9 * gain[0, 0]


def test_simulate_refuses_compliance_variant_clearly():
    with pytest.raises(NotImplementedError, match="compliance variants are simulated through their linearisation"):
        qcar.QuarterCar("double_wishbone", "compliance").simulate(np.linspace(0, 1, 11), w=0.01)


def test_bad_arguments():
    with pytest.raises(ValueError, match="variant must be one of"):
        qcar.QuarterCar("coaxial", "rigid")
    with pytest.raises(ValueError, match="bushing_scale must be a positive finite number"):
        qcar.QuarterCar("coaxial", "compliance", bushing_scale=-1)
    with pytest.raises(ValueError, match="t must be increasing"):
        qcar.QuarterCar("coaxial").simulate([0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="w must be a number, a function of time or 3 samples"):
        qcar.QuarterCar("coaxial").simulate([0.0, 0.5, 1.0], w=[0.0, 1.0])


def test_table_1_lists_the_paper_bodies(cars):
    # Reference: paper Table 1 body numbers.
    rows = cars["double_wishbone"].table_1()
    assert [r[0] for r in rows] == [1, 2, 3, 4, 5, 6, 7, 8]
