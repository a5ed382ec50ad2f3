"""A new material model needs one module: a toy model, written in a test, is registered,
dispatched by a generated module, flattened by the material table and read from a
library table, with no other file edited. Plus the registry's own rules."""

import importlib

import numpy as np
import pytest
from numba import njit

from rockblast.errors import InputError
from rockblast.materials import dispatch_source, registry
from rockblast.materials.eos import LinearEOS
from rockblast.materials.library import build_material
from rockblast.materials.strength.elastic import UNIT as ELASTIC
from rockblast.materials.table import P_MIN, MaterialTable, SolverMaterial

TOY = '''"""Toy perfectly plastic J2 model: sqrt(J2) <= k, plastic strain kept in sv[0]."""

from dataclasses import dataclass
from typing import ClassVar

from numba import njit

from rockblast.materials.registry import ModelUnit, StrengthRow
from rockblast.materials.strength.elastic import rotate_and_predict
from rockblast.materials.tensors import radial_return, radial_return_np, trial_deviator_np

ID = 99
NAME = "toy_plastic"


@njit(cache=True, error_model="numpy")
def update_nb(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    G = rotate_and_predict(par, S, rate, spin, dt, damage)
    w, dep = radial_return(S, G, par[1], rho)
    sv[0] += dep
    return w, dep, damage


def update_np(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    G = par[0] * (1.0 - damage)
    s, w, dep = radial_return_np(trial_deviator_np(S, rate, spin, dt, G), G, par[1], rho)
    sv = sv.copy()
    sv[0] += dep
    return s, sv, w, dep, damage


@njit(cache=True, error_model="numpy")
def limit_nb(par, damage, eps_rate):
    return -par[1] * (1.0 - damage)


def limit_np(par, damage, eps_rate):
    return -par[1] * (1.0 - damage)


def floor(row):
    return -2.0 * row[1]


@dataclass(frozen=True)
class ToyPlastic(StrengthRow):
    shear_modulus: float
    k: float

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple] = ("shear_modulus", "k")
    NSV: ClassVar[int] = 1


UNIT = ModelUnit(
    "strength",
    ToyPlastic,
    update_nb,
    update_np,
    state=("eps_toy",),
    tension_limit_nb=limit_nb,
    tension_limit_np=limit_np,
    pressure_floor=floor,
)
'''


@pytest.fixture
def toy(tmp_path, monkeypatch):
    (tmp_path / "toy_model.py").write_text(TOY)
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    return importlib.import_module("toy_model")


def test_toy_model_needs_only_its_module(toy, tmp_path, monkeypatch):
    units = {k: {} for k in registry.KINDS}
    registry.register(ELASTIC, units)
    registry.register(toy.UNIT, units)
    (tmp_path / "toy_dispatch.py").write_text(dispatch_source.render(units))
    gen = importlib.import_module("toy_dispatch")
    par = toy.ToyPlastic(shear_modulus=10e9, k=20e6).to_array()
    rng = np.random.default_rng(5)
    yielded = 0
    for _ in range(20):
        S = rng.normal(0, 10e6, 6)
        S[:3] -= S[:3].mean()
        rate, spin, dt = rng.normal(0, 1, 6), rng.normal(0, 1, 3), 1e-4
        S1, sv1 = S.copy(), np.zeros(1)
        w, dep, d = gen.strength_update(99, par, S1, 0.0, rate, spin, dt, 1.0, 0.0, sv1, 2e3, 0, 0)
        S2, sv2, w2, dep2, _ = toy.update_np(
            par, S, 0.0, rate, spin, dt, 1.0, 0.0, np.zeros(1), 2e3, 0, 0
        )
        np.testing.assert_allclose(S1, S2, rtol=1e-10, atol=1e-3)
        assert sv1[0] == pytest.approx(sv2[0], rel=1e-10, abs=1e-18) and sv1[0] == dep
        assert w == pytest.approx(w2, rel=1e-10, abs=1e-12)
        # on or inside the surface √J2 ≤ k after the return
        assert np.sqrt(0.5 * np.sum(S1[:3] ** 2) + np.sum(S1[3:] ** 2)) <= 20e6 * (1 + 1e-12)
        yielded += dep > 0
    assert yielded > 0  # the samples reached the surface
    assert gen.tension_limited(99, par, 0.5, 1.0, -1e9) == -10e6
    assert gen.tension_limited(ELASTIC.id, par, 0.5, 1.0, -1e9) == -1e9
    S = np.zeros(6)
    gen.strength_update(
        7, par, S, 0.0, np.ones(6), np.zeros(3), 1e-6, 0.0, 0.0, np.zeros(1), 1.0, 0, 0
    )
    assert np.all(np.isnan(S))  # an id the generated module does not know

    # unregistered, the material table refuses it at set-up; registered (as the package
    # registry does for every listed module), the table and the library take it with no edit
    with pytest.raises(InputError, match="not a registered strength model"):
        MaterialTable([SolverMaterial("t", LinearEOS(2e3, 10e9), toy.ToyPlastic(1e9, 5e6))])
    monkeypatch.setitem(registry.UNITS["strength"], toy.NAME, toy.UNIT)
    monkeypatch.setitem(registry.STRENGTH_MODELS, toy.NAME, toy.ToyPlastic)
    table = MaterialTable([SolverMaterial("t", LinearEOS(2e3, 10e9), toy.ToyPlastic(1e9, 5e6))])
    assert table.strength_id[0] == 99 and table.strength_par[0, 1] == 5e6
    assert table.nsv == 1 and table.props[0, P_MIN] == -10e6
    raw = {
        "kind": "soil",
        "density": 2000.0,
        "source": "test",
        "eos": {"model": "linear", "rho0": 2000.0, "K": 1e9},
        "strength": {"model": "toy_plastic", "shear_modulus": 1e9, "k": 5e6},
    }
    assert build_material("toy", raw, "f.toml").strength == toy.ToyPlastic(1e9, 5e6)
    with pytest.raises(InputError, match="unknown parameter"):
        build_material("toy", {**raw, "strength": {**raw["strength"], "kk": 1.0}}, "f.toml")


def test_registry_rejects_a_taken_id_and_a_non_module_update(toy):
    units = {k: {} for k in registry.KINDS}
    registry.register(toy.UNIT, units)
    other = type("Other", (toy.ToyPlastic,), {"MODEL": "other"})
    with pytest.raises(ValueError, match="id 99 taken"):
        registry.register(
            registry.ModelUnit("strength", other, toy.update_nb, toy.update_np, state=("a",)), units
        )

    def make():
        @njit
        def inner(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
            return 0.0, 0.0, damage

        return inner

    with pytest.raises(ValueError, match="module-level"):
        registry.register(
            registry.ModelUnit("strength", other, make(), toy.update_np, state=("a",)), units
        )
    with pytest.raises(ValueError, match="NSV"):
        registry.register(
            registry.ModelUnit("strength", other, toy.update_nb, toy.update_np), units
        )
