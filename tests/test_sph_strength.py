"""Strength, failure and programmed-burn point functions: compiled vs NumPy, and physics."""

import math

import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.materials.layout import STRENGTH_NONE
from rockblast.materials.programmed_burn import (
    burn_fraction,
    burn_fraction_numpy,
    lighting_times,
)
from rockblast.materials.strength import DruckerPrager, Elastic, TensileFailure, VonMises
from rockblast.materials.strength.compiled import (
    failure_update,
    failure_update_numpy,
    strength_update,
    strength_update_numpy,
)
from rockblast.materials.strength.soil_and_foam import SoilAndFoamParams
from rockblast.materials.tensors import (
    max_principal,
    positive_part_scaled,
    positive_part_scaled_numpy,
)

FAILURE_TENSILE = TensileFailure.MODEL_ID
STRENGTH_ELASTIC = Elastic.MODEL_ID
STRENGTH_VON_MISES = VonMises.MODEL_ID
STRENGTH_DRUCKER_PRAGER = DruckerPrager.MODEL_ID
STRENGTH_SOIL_AND_FOAM = SoilAndFoamParams.MODEL_ID

MODELS = {
    STRENGTH_NONE: None,
    STRENGTH_ELASTIC: Elastic(shear_modulus=10e9),
    STRENGTH_VON_MISES: VonMises(shear_modulus=10e9, yield_stress=50e6, hardening_modulus=1e9),
    STRENGTH_DRUCKER_PRAGER: DruckerPrager(
        shear_modulus=10e9, friction_angle_deg=30.0, cohesion=10e6
    ),
    STRENGTH_SOIL_AND_FOAM: SoilAndFoamParams(
        G=10e9, K_unload=20e9, a0=1e14, a1=1e6, a2=0.3, p_cut=-1e6
    ),
}


@pytest.mark.parametrize("mid", list(MODELS))
def test_strength_update_matches_numpy(mid):
    rng = np.random.default_rng(mid)
    par = np.zeros(48) if MODELS[mid] is None else MODELS[mid].to_array()
    for trial in range(40):
        S = rng.normal(0, 30e6, 6)
        S[:3] -= S[:3].mean()
        rate = rng.normal(0, 1.0, 6)
        spin = rng.normal(0, 1.0, 3)
        dt = 10.0 ** rng.uniform(-6, -3)
        p = rng.normal(0, 50e6)
        dmg = rng.choice([0.0, 0.3])
        ref = strength_update_numpy(
            mid, par, S.copy(), p, rate, spin, dt, 1.0, 0.01, np.zeros(0), 2500.0, 0.0, dmg
        )
        got_s = S.copy()
        got = strength_update(
            mid, par, got_s, p, rate, spin, dt, 1.0, 0.01, np.zeros(0), 2500.0, 0.0, dmg
        )
        assert np.allclose(got_s, ref[0], rtol=1e-10, atol=1e-6), trial
        assert got[0] == pytest.approx(ref[1], rel=1e-10, abs=1e-12)
        assert got[1] == pytest.approx(ref[2], rel=1e-10, abs=1e-15)


def _uniaxial_strain_path(par, mid, n_steps, total=0.02):
    S = np.zeros(6)
    rate = np.array([1.0, 0, 0, 0, 0, 0])
    dt = total / n_steps
    eps_p = 0.0
    for _ in range(n_steps):
        _w, dep, _d = strength_update(
            mid, par, S, 0.0, rate, np.zeros(3), dt, 1.0, eps_p, np.zeros(0), 1000.0, 0.0, 0.0
        )
        eps_p += dep
    return S, eps_p


def test_von_mises_radial_return_exact_for_large_steps():
    vm = MODELS[STRENGTH_VON_MISES]
    par = vm.to_array()
    one, ep1 = _uniaxial_strain_path(par, STRENGTH_VON_MISES, 1)
    many, epn = _uniaxial_strain_path(par, STRENGTH_VON_MISES, 2000)
    # proportional loading: one big radial return = the converged path
    assert np.allclose(one, many, rtol=1e-9)
    assert ep1 == pytest.approx(epn, rel=1e-9)
    # and it lies on the hardened yield surface q = Y0 + H ε_p (independent check)
    q = math.sqrt(1.5 * (one[:3] @ one[:3] + 2 * one[3:] @ one[3:]))
    assert q == pytest.approx(vm.yield_stress + vm.hardening_modulus * ep1, rel=1e-12)


def test_drucker_prager_matching_formulas():
    phi, c = 35.0, 2e6
    s = math.sin(math.radians(phi))
    outer = DruckerPrager(shear_modulus=1e9, friction_angle_deg=phi, cohesion=c, match="outer_cone")
    alpha, k = outer.alpha_k
    # triaxial compression meridian of Mohr–Coulomb: σ1 = UCS + σ3 (1+s)/(1-s) with
    # UCS = 2c cosφ/(1 − sinφ); the outer cone must pass through uniaxial compression
    ucs = 2 * c * math.cos(math.radians(phi)) / (1 - s)
    # uniaxial compression σ = −ucs: p = ucs/3, √J2 = ucs/√3, I1 = −ucs
    assert ucs / math.sqrt(3) + alpha * (-ucs) == pytest.approx(k, rel=1e-12)
    ps = DruckerPrager(shear_modulus=1e9, friction_angle_deg=phi, cohesion=c)
    a2, k2 = ps.alpha_k
    t = math.tan(math.radians(phi))
    assert a2 == pytest.approx(t / math.sqrt(9 + 12 * t * t))
    assert k2 == pytest.approx(3 * c / math.sqrt(9 + 12 * t * t))
    assert ps.t_cut == pytest.approx(k2 / (3 * a2))
    with pytest.raises(InputError):
        DruckerPrager(shear_modulus=1e9, friction_angle_deg=30, cohesion=1e6, match="x")
    with pytest.raises(InputError):
        VonMises(shear_modulus=-1.0, yield_stress=1e6)


def test_drucker_prager_return_lands_on_cone():
    dp = MODELS[STRENGTH_DRUCKER_PRAGER]
    par = dp.to_array()
    alpha, k = dp.alpha_k
    for p in (-5e6, 0.0, 40e6):
        S = np.zeros(6)
        strength_update(
            STRENGTH_DRUCKER_PRAGER,
            par,
            S,
            p,
            np.array([0, 0, 0, 1.0, 0, 0]),
            np.zeros(3),
            0.05,
            1.0,
            0.0,
            np.zeros(0),
            2000.0,
            0.0,
            0.0,
        )
        sj2 = math.sqrt(0.5 * S[:3] @ S[:3] + S[3:] @ S[3:])
        assert sj2 == pytest.approx(max(k + 3 * alpha * p, 0.0), rel=1e-12, abs=1e-6)


@pytest.mark.parametrize("seed", range(5))
def test_principal_parts_match_eigh(seed):
    rng = np.random.default_rng(seed)
    for plane in (True, False):
        t = rng.normal(0, 1e6, 6)
        if plane:
            t[4:] = 0.0
        out = np.zeros(6)
        positive_part_scaled(t, 0.3, out)
        assert np.allclose(out, positive_part_scaled_numpy(t, 0.3), atol=1e-6)
        lam = np.linalg.eigvalsh(
            np.array([[t[0], t[3], t[5]], [t[3], t[1], t[4]], [t[5], t[4], t[2]]])
        )
        assert max_principal(t) == pytest.approx(lam.max(), rel=1e-10)


def test_tensile_failure_softens_to_zero():
    tf = TensileFailure(tensile_strength=5e6, crack_strain=1e-3)
    fpar = tf.to_array()
    rng = np.random.default_rng(3)
    for _ in range(20):  # compiled vs numpy
        S = rng.normal(0, 5e6, 6)
        rate = rng.normal(0, 1.0, 6)
        d0 = rng.choice([0.0, 0.5])
        p = rng.normal(-2e6, 3e6)
        s1 = S.copy()
        d1 = failure_update(FAILURE_TENSILE, fpar, s1, p, rate, 1e-4, d0)
        s_ref, d_ref = failure_update_numpy(FAILURE_TENSILE, fpar, S, p, rate, 1e-4, d0)
        assert d1 == pytest.approx(d_ref, rel=1e-12)
        assert np.allclose(s1, s_ref, rtol=1e-12)
    # uniaxial tension beyond the strength: damage reaches 1 after ε_crack more strain
    S = np.array([6e6, 0, 0, 0, 0, 0.0])
    d = 0.0
    rate = np.array([1.0, 0, 0, 0, 0, 0])
    steps = 0
    while d < 1.0 and steps < 10000:
        d = failure_update(FAILURE_TENSILE, fpar, S, 0.0, rate, 1e-5, d)
        S[0] = max(S[0], 6e6 * (1 - d))  # keep loading at the softened strength
        steps += 1
    assert steps == pytest.approx(100, abs=1)  # ε_crack / Δε = 1e-3 / 1e-5
    assert S[0] == 0.0


def test_programmed_burn_fraction_and_lighting():
    x = np.array([[0.0, 0.0], [3.0, 4.0], [10.0, 0.0]])
    t = lighting_times(x, [[0.0, 0.0], [10.0, 0.0]], [0.0, 1e-4], 5000.0)
    assert np.allclose(t, [0.0, 1e-3, 1e-4])  # earliest arrival of the two primers
    tg = lighting_times(
        x, [[0.0, 0.0], [10.0, 0.0]], [0.0, 1e-4], 5000.0, group=[0, 0, 0], primer_group=[0, 1]
    )
    assert np.allclose(tg, [0.0, 1e-3, 2e-3])  # only the own charge's primer
    rng = np.random.default_rng(0)
    D, omv = 6930.0, 0.27
    for beta in (0, 1, 2):
        tl = rng.uniform(0, 1e-5, 50)
        v = rng.uniform(0.6, 1.1, 50)
        f_old = rng.choice([0.0, 0.5, 1.0], 50)
        ref = burn_fraction_numpy(5e-6, tl, 1e-3, D, v, omv, beta, f_old)
        got = [burn_fraction(5e-6, tl[i], 1e-3, D, v[i], omv, beta, f_old[i]) for i in range(50)]
        assert np.allclose(got, ref, rtol=1e-14)
    # hand values: F1 = 2 (t − t_l) D /(3Δx); F2 = (1 − V)/(1 − V_CJ); latched at 1
    assert burn_fraction(1e-7, 0.0, 1e-3, D, 1.0, omv, 2, 0.0) == pytest.approx(2 * 1e-7 * D / 3e-3)
    assert burn_fraction(0.0, 1.0, 1e-3, D, 0.9, omv, 1, 0.0) == pytest.approx(0.1 / omv)
    assert burn_fraction(0.0, 1.0, 1e-3, D, 1.5, omv, 0, 1.0) == 1.0
