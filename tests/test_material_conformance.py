"""Conformance of every registered material model (its unit) and every library entry.

Each test iterates over the registry, so a newly registered model is checked without
editing this file beyond its sample (a model without a sample fails here).
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.materials import dispatch, dispatch_source, layout, registry
from rockblast.materials.eos import JWLEOS, IdealGasEOS, LinearEOS, MieGruneisenEOS, PolynomialEOS
from rockblast.materials.eos.compiled import eos_pressure_sound, eos_pressure_sound_numpy
from rockblast.materials.library import build_params, load_library
from rockblast.materials.material import KINDS
from rockblast.materials.strength import DruckerPrager, Elastic, TensileFailure, VonMises
from rockblast.materials.strength.compiled import (
    failure_update,
    failure_update_numpy,
    strength_update,
    strength_update_numpy,
    tension_limited,
    tension_limited_numpy,
)
from rockblast.materials.strength.jh2 import JH2Params
from rockblast.materials.strength.soil_and_foam import SoilAndFoamParams
from rockblast.materials.table import P_MIN, MaterialTable, SolverMaterial

LIB = load_library()
UNITS = registry.load_models()
ROCK = LIB.get("el_aljibe_rock").strength
# One representative set per model; a newly registered model without a sample fails.
SAMPLES = {
    "linear": LinearEOS(rho0=1650.0, K=13.6e9),
    "polynomial": PolynomialEOS(2714.0, 75e9, 90e9, 15.5e9, 1.2, 1.2, 75e9, 0.0),
    "jwl": JWLEOS(1177.5, 35.243e9, 4.163e9, 5.612, 1.185, 0.37, 2.757e9, 5448.0, 7.94e9),
    "ideal_gas": IdealGasEOS(1.225, 1.41, 717.3 * 288.2),
    "mie_gruneisen": MieGruneisenEOS(8930.0, 3940.0, 1.49, 2.02),
    "elastic": Elastic(shear_modulus=10e9),
    "von_mises": VonMises(shear_modulus=10e9, yield_stress=50e6, hardening_modulus=1e9),
    "drucker_prager": DruckerPrager(shear_modulus=10e9, friction_angle_deg=30.0, cohesion=10e6),
    "rht": ROCK,
    "jh2": JH2Params.from_rht(ROCK),
    "soil_and_foam": SoilAndFoamParams(G=10e9, K_unload=20e9, a0=1e14, a1=1e6, a2=0.3, p_cut=-1e6),
    "tensile": TensileFailure(tensile_strength=5e6, crack_strain=1e-3),
}
ALL = [(kind, name) for kind in registry.KINDS for name in sorted(UNITS[kind])]
STRENGTHS = sorted(UNITS["strength"])


def _sample(kind, name):
    assert name in SAMPLES, f"add a sample for the new {kind} model '{name}'"
    return SAMPLES[name]


def test_dispatch_module_matches_the_registry():
    """dispatch.py is generated: regenerate it after registering a model."""
    text = Path(dispatch.__file__).read_text()
    assert text == dispatch_source.render(), (
        "run: PYTHONPATH=src python -m rockblast.materials.dispatch_source"
    )


def test_every_listed_module_declares_one_unit_with_unique_ids():
    seen = {k: set() for k in registry.KINDS}
    for mod in registry.MODEL_MODULES:
        unit = __import__(mod, fromlist=["UNIT"]).UNIT
        assert unit.id not in seen[unit.kind], f"{mod}: duplicate {unit.kind} id {unit.id}"
        seen[unit.kind].add(unit.id)
    assert {k: {u.id for u in UNITS[k].values()} for k in registry.KINDS} == seen


@pytest.mark.parametrize("kind,name", ALL)
def test_parameters_named_complete_and_frozen(kind, name):
    obj = _sample(kind, name)
    unit = UNITS[kind][name]
    assert isinstance(obj, unit.params) and obj.MODEL == name and obj.MODEL_ID == unit.id
    arr = obj.to_array()
    assert arr.dtype == np.float64 and arr.shape == (registry.ROW_LENGTH[kind],)
    assert np.all(np.isfinite(arr)) and not np.any(arr[len(unit.params.PARAMS) :])
    for i, pname in enumerate(unit.params.PARAMS):  # each slot holds the named value
        v = getattr(obj, pname)
        assert arr[i] == (0.0 if v is None else min(max(float(v), -1e300), 1e300)), pname
    field = dataclasses.fields(obj)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(obj, field, 1.0)
    # set-up rejects unknown and missing parameters, naming them
    table = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.init}
    table = {k: v for k, v in table.items() if v is not None and not isinstance(v, tuple)}
    assert build_params(unit.params, table, "m") == obj
    with pytest.raises(InputError) as err:
        build_params(unit.params, {**table, "not_a_parameter": 1.0}, "m")
    assert err.value.field == "m.not_a_parameter"
    required = [
        f.name
        for f in dataclasses.fields(obj)
        if f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    with pytest.raises(InputError) as err:
        build_params(unit.params, {k: v for k, v in table.items() if k != required[0]}, "m")
    assert err.value.field == f"m.{required[0]}"


@pytest.mark.parametrize("name", sorted(UNITS["eos"]))
def test_eos_numpy_numba_and_positive_sound_speed(name):
    eos = _sample("eos", name)
    assert eos.to_array()[0] == eos.rho0  # every EOS layout starts with rho0
    rng = np.random.default_rng(7)
    rho = eos.rho0 * rng.uniform(0.5, 1.6, 300)
    e = rng.uniform(0.0, 5e6, 300)
    p_np, c_np = eos_pressure_sound_numpy(eos.MODEL_ID, eos.to_array(), rho, e)
    assert np.all(np.isfinite(p_np)) and np.all(c_np > 0)
    for i in range(0, 300, 7):
        p, c = eos_pressure_sound(eos.MODEL_ID, eos.to_array(), rho[i], e[i])
        assert p == pytest.approx(p_np[i], rel=1e-12, abs=1e-6)
        assert c == pytest.approx(c_np[i], rel=1e-12)
        assert c > 0 and math.isfinite(c)


@pytest.mark.parametrize("name", sorted(UNITS["eos"]))
def test_eos_pressure_continuous_at_reference_density(name):
    eos = _sample("eos", name)
    for e in (0.0, 1e5, 2e6):
        lo = eos.pressure(eos.rho0 * (1 - 1e-10), e)
        hi = eos.pressure(eos.rho0 * (1 + 1e-10), e)
        scale = max(abs(float(eos.pressure(eos.rho0 * 1.01, e))), 1.0)
        assert abs(hi - lo) <= 1e-6 * scale


def _states(rng, scale, n=40):
    for _ in range(n):
        S = rng.normal(0, 0.3 * scale, 6)
        S[:3] -= S[:3].mean()
        yield (
            S,
            rng.uniform(-0.03, 2.0) * scale,  # p
            rng.normal(0, 1.0, 6) * 10 ** rng.uniform(-2, 1),  # rate (1/s)
            rng.normal(0, 1.0, 3),  # spin
            10.0 ** rng.uniform(-5, -3),  # dt
            10.0 ** rng.uniform(-3, 2),  # eps_rate
            rng.choice([0.0, 0.3]),  # damage
        )


@pytest.mark.parametrize("name", STRENGTHS)
def test_strength_numba_matches_numpy_twin(name):
    """The compiled dispatcher and the unit's twin agree on random states."""
    obj, unit = _sample("strength", name), UNITS["strength"][name]
    par = obj.to_array()
    scale = float(getattr(obj, "fc", 50e6))
    rng = np.random.default_rng(unit.id)
    for S, p, rate, spin, dt, er, dmg in _states(rng, scale):
        sv = np.zeros(max(len(unit.state), 1))
        if unit.state:
            sv[0] = rng.choice([0.0, 0.5, 1.0])  # RHT κ: elastic, hardening, failed
        dmg = dmg if (not unit.state or sv[0] == 1.0) else 0.0
        S1, sv1 = S.copy(), sv.copy()
        w1, dl1, d1 = strength_update(
            unit.id, par, S1, p, rate, spin, dt, er, 1e-3, sv1, 2500.0, 0.0, dmg
        )
        sv2 = sv.copy()
        S2, w2, dl2, d2 = strength_update_numpy(
            unit.id, par, S.copy(), p, rate, spin, dt, er, 1e-3, sv2, 2500.0, 0.0, dmg
        )
        np.testing.assert_allclose(S1, S2, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(sv1, sv2, rtol=1e-9, atol=1e-12)
        assert (w1, dl1) == pytest.approx((w2, dl2), rel=1e-9, abs=1e-13)
        assert d1 == pytest.approx(d2, abs=1e-9) and d1 >= dmg
        assert w1 >= 0.0 and dl1 >= 0.0


@pytest.mark.parametrize("name", STRENGTHS)
def test_tension_limit_and_pressure_floor_respected(name):
    obj, unit = _sample("strength", name), UNITS["strength"][name]
    par = obj.to_array()
    for dmg in (0.0, 0.4, 1.0):
        for er in (1e-3, 1.0, 1e3):
            for p in (-1e12, -1e6, 0.0, 1e6):
                got = tension_limited(unit.id, par, dmg, er, p)
                assert got == pytest.approx(
                    tension_limited_numpy(unit.id, par, dmg, er, p), rel=1e-12
                )
                assert got >= p  # a limit only ever raises a tension
                if unit.tension_limit_nb is None:
                    assert got == p
                else:
                    lim = unit.tension_limit_nb(par, dmg, er)
                    assert lim <= 0.0 and got == max(p, lim)
    eos = LinearEOS(rho0=2500.0, K=30e9)
    table = MaterialTable([SolverMaterial("m", eos, obj)])
    floor = unit.pressure_floor
    want = table.props[0, P_MIN] if floor is None else floor(par)
    assert table.props[0, P_MIN] == want and want <= 0.0
    assert table.nsv == len(unit.state)


@pytest.mark.parametrize("name", sorted(UNITS["failure"]))
def test_failure_numba_matches_numpy_twin(name):
    obj, unit = _sample("failure", name), UNITS["failure"][name]
    par = obj.to_array()
    rng = np.random.default_rng(3)
    for S, p, rate, _spin, dt, _er, dmg in _states(rng, 10 * obj.tensile_strength):
        S1 = S.copy()
        d1 = failure_update(unit.id, par, S1, p, rate, dt, dmg)
        S2, d2 = failure_update_numpy(unit.id, par, S.copy(), p, rate, dt, dmg)
        np.testing.assert_allclose(S1, S2, rtol=1e-9, atol=1e-6)
        assert d1 == pytest.approx(d2, abs=1e-12) and dmg <= d1 <= 1.0


def test_unknown_ids_poison_and_none_ids_are_inert():
    par = np.zeros(layout.N_STRENGTH_PAR)
    S = np.ones(6)
    assert (
        strength_update(
            999, par, S, 0.0, np.zeros(6), np.zeros(3), 1e-6, 0.0, 0.0, np.zeros(1), 1.0, 0.0, 0.0
        )[2]
        == 0.0
    )
    assert np.all(np.isnan(S))
    assert all(math.isnan(v) for v in eos_pressure_sound(999, np.zeros(16), 1.0, 0.0))
    assert eos_pressure_sound(layout.EOS_NONE, np.zeros(16), 1.0, 0.0) == (0.0, 0.0)
    assert failure_update(layout.FAILURE_NONE, par, S, 0.0, np.ones(6), 1.0, 0.2) == 0.2


@pytest.mark.parametrize("name", LIB.names())
def test_library_entry(name):
    raw = LIB.entry(name)
    assert str(raw["source"]).strip()
    mat = LIB.get(name)
    assert mat.kind in KINDS and mat.source == raw["source"]
    eos_id, eos_par, s_id, s_par, f_id, f_par = mat.flatten()
    assert eos_par.shape == (layout.N_EOS_PAR,) and s_par.shape == (layout.N_STRENGTH_PAR,)
    assert f_par.shape == (layout.N_FAILURE_PAR,)
    assert all(np.isfinite(a).all() for a in (eos_par, s_par, f_par))
    if mat.kind == "bonded":
        assert mat.bonded is not None
        return
    assert eos_id != layout.EOS_NONE and eos_par[0] == mat.density
    p, c = eos_pressure_sound(
        eos_id, eos_par, mat.density, 0.0 if mat.kind != "air" else mat.eos.e0
    )
    assert math.isfinite(p) and c > 1.0
    if mat.kind == "explosive":
        assert mat.burn is not None and eos_par[7] == mat.burn.D and eos_par[8] == mat.burn.P_CJ
    if mat.kind in ("rock", "concrete"):
        assert s_id == UNITS["strength"]["rht"].id
