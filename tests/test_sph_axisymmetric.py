"""Axisymmetric SPH (rockblast.sph.axisymmetric) against closed forms: the breathing
period of a free elastic sphere (Love §195) and of a long free cylinder (the plane-strain
disc's, Love §196), energy conserved as in 2D, axial momentum exact, the compiled hoop
terms against their NumPy twins, and the set-up errors."""

import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.sph import axisymmetric as axi
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.verification.axisymmetric import breathing_body, measured_period


@pytest.mark.parametrize(
    "body, tol",
    [("sphere", 0.01), ("cylinder", 0.01), ("disc", 0.01)],  # disc: the plain 2D passes
)
def test_breathing_period_of_a_free_body(body, tol):
    """n = 20 across the radius; measured: sphere +0.36 % (n = 10: +1.35 %, n = 40:
    −0.27 %), cylinder −0.34 % (−0.35 %, −0.32 %), plane-strain disc +0.21 %."""
    case = breathing_body(n=20, body=body)
    period, crossings = measured_period(case)
    assert crossings >= 3
    assert period == pytest.approx(case.meta["period"], rel=tol)
    if body == "sphere":  # converging: coarser is further off
        coarse, _ = measured_period(breathing_body(n=10, body=body))
        assert abs(coarse / case.meta["period"] - 1) > abs(period / case.meta["period"] - 1)


def _energy(st):
    return float(np.sum(st.mass * (0.5 * np.sum(st.v**2, axis=1) + st.e)))


@pytest.mark.parametrize("body", ["sphere", "cylinder"])
def test_energy_is_conserved_as_in_2d(body):
    """Two breathing periods: the largest excursion of Σ m(½v² + e) per radian within 1 %
    (measured 9.6e-4 sphere, 4.2e-4 cylinder; the plane-strain disc 1.4e-3). With the hoop
    force added to the plain 2D divergence instead of the r·σ flux it lost 5–6 %."""
    case = breathing_body(n=20, body=body)
    sph = case.solver()
    e0, worst = _energy(sph.state), 0.0
    while sph.time < 2 * case.meta["period"]:
        sph.step(sph.stable_dt())
        worst = max(worst, abs(_energy(sph.state) - e0))
    assert worst < 0.01 * e0


def test_axial_momentum_is_exact_and_the_axis_mirror_balances():
    """A quarter sphere without the z = 0 mirror, random velocities: after 20 steps the
    axial momentum Σ m v_z (per radian) is unchanged to round-off."""
    case = breathing_body(n=10, body="sphere")
    st = case.state
    rng = np.random.default_rng(3)
    st.v[:] = 0.05 * case.meta["c_p"] * 1e-3 * rng.standard_normal(st.v.shape)
    cfg = SPHConfig(symmetry=[(0, 0.0)], axisymmetric=True, artificial_stress=False)
    sph = SPHSolver(st, case.materials, cfg)
    p0 = float(np.sum(st.mass * st.v[:, 1]))
    scale = float(np.sum(st.mass * np.abs(st.v[:, 1])))
    for _ in range(20):
        sph.step(sph.stable_dt())
    assert abs(float(np.sum(sph.state.mass * sph.state.v[:, 1])) - p0) < 1e-12 * scale


def test_compiled_hoop_terms_match_their_numpy_twins():
    rng = np.random.default_rng(0)
    x = rng.uniform(0.1, 1.0, (50, 2))
    v = rng.standard_normal((50, 2))
    rho = rng.uniform(900.0, 1100.0, 50)
    sig = rng.standard_normal((50, 6))
    rate = np.zeros((50, 6))
    axi.hoop_rate(x, v, 1e-3, rate)
    assert rate[:, 2] == pytest.approx(axi.hoop_rate_numpy(x, v, 1e-3), rel=1e-14)
    acc = np.zeros((50, 2))
    axi.hoop_forces(x, rho, sig, acc)
    assert acc[:, 0] == pytest.approx(axi.hoop_forces_numpy(x, rho, sig), rel=1e-14)
    assert np.all(acc[:, 1] == 0.0)


def test_axisymmetric_set_up_errors_name_the_field():
    case = breathing_body(n=6, body="sphere")
    with pytest.raises(InputError, match="symmetry"):
        SPHSolver(case.state, case.materials, SPHConfig(axisymmetric=True))
    st = case.state
    st.x[0, 0] = -0.01
    with pytest.raises(InputError, match="r > 0"):
        SPHSolver(st, case.materials, case.config)
