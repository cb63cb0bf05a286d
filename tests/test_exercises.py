"""Tests of qcar.exercises: every solution passes its check, a wrong answer fails,
and the shipped layouts are untouched afterwards."""

import hashlib
from importlib import resources

import pytest
from scipy.optimize import minimize_scalar

import qcar
from qcar import exercises, identify, twomass
from qcar.kinematics import motion_ratio


def shipped_hashes():
    folder = resources.files("qcar") / "layouts"
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.iterdir() if p.name.endswith(".toml")}


@pytest.fixture(scope="module")
def layout():
    return qcar.load_layout("double_wishbone")


@pytest.fixture(scope="module", autouse=True)
def shipped_files_unchanged():
    before = shipped_hashes()
    yield
    assert shipped_hashes() == before, "an exercise changed a shipped layout file"


def test_strut_mount(layout):
    moved = layout.with_hardpoint("strut_lower", (0.0, 0.74, -0.30))
    r = motion_ratio(qcar.QuarterCar(moved))
    data = layout.component_data
    assert exercises.check_strut_mount_prediction(moved, data["ms"] / r, r * data["ks"]).ok
    assert not exercises.check_strut_mount_prediction(moved, data["ms"], data["ks"]).ok
    assert not exercises.check_strut_mount_prediction(layout, 500.0, 30000.0).ok  # not moved


def test_coaxial_behaviour(layout):
    solution = layout.with_hardpoint("strut_lower", (0.0, 0.765, -0.318)).with_hardpoint("strut_upper", (0.0, 0.765, 0.25))
    assert exercises.check_coaxial_behaviour(solution).ok
    verdict = exercises.check_coaxial_behaviour(layout)
    assert not verdict.ok and "tolerance 5 %" in verdict.message


def test_bushing_scale():
    assert exercises.check_bushing_scale(10.0).ok
    assert not exercises.check_bushing_scale(3.0).ok
    assert not exercises.check_bushing_scale(7.0).ok


def test_upper_arm(layout):
    longer = layout
    for name in ("uca_front", "uca_rear"):
        x, y, z = layout.hardpoints[name]
        longer = longer.with_hardpoint(name, (x, y - 0.05, z))
    gain = exercises._camber_gain(longer)
    before, after = exercises._parameters(layout), exercises._parameters(longer)
    change = max(abs(after[k] / before[k] - 1) for k in before)
    assert exercises.check_upper_arm(longer, gain, change).ok
    assert not exercises.check_upper_arm(longer, exercises._camber_gain(layout) * 1.1, change).ok


def test_mystery(layout):
    m = exercises.mystery_measurement()
    fit = identify.output_error(m.t, m.u, m.y, start=twomass.coefficients(**layout.component_data))
    assert exercises.check_mystery(twomass.equivalent_parameters(**fit.coefficients).as_dict()).ok
    assert not exercises.check_mystery(dict(layout.component_data)).ok


def test_inverse_design(layout):
    x, _, z = layout.hardpoints["strut_lower"]
    result = minimize_scalar(
        lambda y: (exercises._parameters(layout.with_hardpoint("strut_lower", (x, y, z)))["ms"]
                   - exercises.INVERSE_TARGET["ms"]) ** 2,
        bounds=(0.66, 0.76), method="bounded", options={"xatol": 1e-5})
    assert exercises.check_inverse_design(result.x).ok
    assert not exercises.check_inverse_design(0.70).ok


def test_verdict_prints_its_verdict():
    assert repr(exercises.Verdict(True, "x")) == "correct: x"
    assert repr(exercises.Verdict(False, "y")) == "not yet: y"
    assert not bool(exercises.Verdict(False, "y"))
