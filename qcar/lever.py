"""What the equivalent parameters measure: the lever of the strut.

The actuator acts along the strut, and the strut moves ``r`` (the motion
ratio) per unit of wheel travel. Referred to the wheel, the suspension is a
two-mass model with a spring ``k_w``, a damper ``c_w``, masses ``m_sw``,
``m_uw`` and the tyre ``k_t``, driven by the force ``r u``. So the
transfer function from ``u`` to ``z_s - z_u`` is ``r`` times the
wheel-referred one, and the eq. (17) algorithm, which assumes a unit
actuator gain, returns every wheel-referred parameter divided by ``r``
(:func:`lever_derivation`).

No transfer function of the two-mass model fixes that scale: dividing all
five parameters by ``r`` leaves the characteristic polynomial, and with it
the road-input transfer functions, unchanged. One known absolute quantity
does, for example the corner mass ``m_s + m_u`` (:func:`scale_from_corner_mass`).

Examples
--------
>>> import qcar
>>> from qcar.lever import wheel_referred
>>> round(wheel_referred(qcar.QuarterCar("coaxial"))["ks"])
37278
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from qcar import twomass

__all__ = ["lever_derivation", "wheel_referred", "lever_check", "implied_ratios", "scale_from_corner_mass"]


def lever_derivation() -> dict:
    """Symbolic facts behind the lever argument, derived with sympy.

    Returns
    -------
    dict
        ``"parameter_ratios"``: each eq. (17) parameter computed from ``r``
        times a two-mass transfer function, divided by the parameter itself
        (all ``1/r``); ``"road_invariant"``: whether the road transfer
        functions ``z_s/w`` and ``z_u/w`` are unchanged when all five
        parameters are divided by ``r`` (True); ``"r"``: the symbol.
    """
    d = twomass.derivation()
    S = twomass.SYMBOLS
    r = sp.Symbol("r", positive=True)
    b0 = S["b0"]
    ratios = {name: sp.simplify(d.solution[S[name]].subs(b0, r * b0) / d.solution[S[name]])
              for name in twomass.PARAMETER_NAMES}
    scaled = {S[name]: S[name] / r for name in twomass.PARAMETER_NAMES}
    invariant = all(
        sp.simplify((num / d.characteristic_polynomial).subs(scaled, simultaneous=True)
                    - num / d.characteristic_polynomial) == 0
        for num in d.road_numerators.values())
    return {"parameter_ratios": ratios, "road_invariant": invariant, "r": r}


def wheel_referred(car) -> dict:
    """The kinematic multibody model referred to body and wheel-centre travel.

    The linear model of a 2-DOF (kinematic) quarter car, written in the
    coordinates ``(z1, z4)``, is ``M z'' + C z' + K z = b u + ...``. For a
    two-mass model ``M = diag(m_s, m_u)``, ``K = [[k, -k], [-k, k + k_t]]``,
    ``C = [[c, -c], [-c, c]]`` and ``b = [g, -g]``.

    Returns
    -------
    dict
        ``ks`` (N/m), ``bs`` (N s/m), ``ms``, ``mu`` (kg), ``kt`` (N/m) of the
        wheel-referred model, ``mass_coupling`` (kg, the off-diagonal of ``M``
        a two-mass model lacks) and ``actuator_gain`` (the wheel force per
        unit actuator force: the motion ratio).
    """
    if car.mobility != 2:
        raise ValueError("wheel_referred needs a kinematic model (mobility 2)")
    m = car.matrices()
    P = np.vstack([m.C_out[0, 1::2], m.C_out[2, 1::2]])  # (z1, z4) from the coordinates
    Pi = np.linalg.inv(P)
    M, K, C, b = Pi.T @ m.M @ Pi, Pi.T @ m.K @ Pi, Pi.T @ m.C @ Pi, Pi.T @ m.b_u
    return {"ks": float(K[0, 0]), "bs": float(C[0, 0]), "ms": float(M[0, 0]), "mu": float(M[1, 1]),
            "kt": float(K[1, 1] - K[0, 0]), "mass_coupling": float(M[0, 1]), "actuator_gain": float(b[0])}


def lever_check(car):
    """``r`` times the equivalent parameters against the wheel-referred model.

    Returns
    -------
    qcar.tables.Comparison
    """
    from qcar.equivalent import equivalent_parameters
    from qcar.tables import compare

    referred = wheel_referred(car)
    r = referred["actuator_gain"]
    ours = equivalent_parameters(car.linearize()).parameters.as_dict()
    return compare(f"{car.layout.template}: r x (equivalent parameters), r = {r:.4f}",
                   {car.layout.template: {k: referred[k] for k in twomass.PARAMETER_NAMES}},
                   {car.layout.template: {k: r * v for k, v in ours.items()}},
                   unit=twomass.PARAMETER_UNITS, reference="wheel-referred")


def implied_ratios(equivalent, component) -> dict:
    """The motion ratio each parameter would imply if the lever were all.

    With ``k_w = r^2 ks`` and ``c_w = r^2 bs``: ``ks_hat = r ks``,
    ``bs_hat = r bs``, and the masses and tyre divided by ``r``.
    """
    return {"ks": equivalent["ks"] / component["ks"], "bs": equivalent["bs"] / component["bs"],
            "ms": component["ms"] / equivalent["ms"], "mu": component["mu"] / equivalent["mu"],
            "kt": component["kt"] / equivalent["kt"]}


def scale_from_corner_mass(equivalent, corner_mass: float) -> float:
    """The lever ``r`` from a known corner mass (kg): ``(m_s + m_u) / (ms_hat + mu_hat)``.

    Multiplying the equivalent parameters by it gives the wheel-referred
    model, whose parameters have their physical scale.
    """
    return float(corner_mass / (equivalent["ms"] + equivalent["mu"]))
