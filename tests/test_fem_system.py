"""The FEM system as a whole: protocols, checkpoint round trip, guard, coupling hooks,
dashpots, erosion, pressure loads."""

import numpy as np
import pytest

from rockblast.errors import InputError, InstabilityError
from rockblast.fem import FEMConfig, FEMSystem, box_hex, box_quad
from rockblast.materials.eos.linear import LinearEOS
from rockblast.materials.library import get_material
from rockblast.materials.strength import VonMises
from rockblast.materials.table import SolverMaterial
from rockblast.run.protocol import Solver
from rockblast.simulation.system import System
from rockblast.verification.setups import elastic_material, p_wave_speed

E, NU, RHO = 50e9, 0.25, 2700.0


def _block(kind="quad", n=6, **cfg):
    m = (
        box_quad((0, 0), (1, 1), (n, n))
        if kind == "quad"
        else box_hex((0, 0, 0), (1, 1, 1), (n, n, n))
    )
    return m, FEMSystem(m, [elastic_material(E, NU, RHO)], FEMConfig(**cfg))


def test_implements_system_and_solver_protocols():
    _m, s = _block()
    assert isinstance(s, System) and isinstance(s, Solver)
    f = s.fields()
    assert f["x"].shape == (s.x.shape[0], 2) and f["stress"].shape == (s.conn.shape[0], 6)
    assert {"conn", "rho", "p", "damage", "material", "v"} <= set(f)


def _rock_system():
    """RHT rock blasted by a short pressure pulse on its left face, dashpots on the
    right: damage, plasticity, internal variables and dashpot work all move."""
    m = box_quad((0, 0), (0.5, 0.1), (25, 5))
    s = FEMSystem(m, [get_material("el_aljibe_rock")], FEMConfig(hourglass="stiffness"))
    s.fix("ymin", [1])
    s.fix("ymax", [1])
    s.add_pressure("xmin", lambda t: 2e9 if t < 2e-5 else 0.0)
    s.add_dashpots("xmax")
    return s


def test_checkpoint_round_trip_is_bit_identical():
    a = _rock_system()
    for _ in range(60):
        a.step(a.stable_dt())
    saved = a.get_state()
    for _ in range(60):
        a.step(a.stable_dt())
    b = _rock_system()
    b.set_state(saved)
    for _ in range(60):
        b.step(b.stable_dt())
    assert a.damage.max() > 0.0 and a.energies()["absorbed"] > 0.0
    sa, sb = a.get_state(), b.get_state()
    for k, v in sa.items():
        if isinstance(v, np.ndarray):
            assert np.array_equal(v, sb[k]), k
        else:
            assert v == sb[k], k


def test_guard_names_bad_elements():
    _m, s = _block()
    s.step(s.stable_dt())
    s.check()
    s.v[7, 0] = np.nan
    with pytest.raises(InstabilityError) as err:
        s.check()
    assert set(err.value.particles) == set(np.nonzero((s.conn == 7).any(axis=1))[0].tolist())
    assert "non-finite" in err.value.reason and err.value.materials[0] == "elastic"
    _m, s = _block()
    s.x[s.conn[4, 2]] = s.x[s.conn[4, 0]] - 0.05  # fold element 4 inside out
    s.update(0.0, 0.0)
    with pytest.raises(InstabilityError, match="inverted") as err:
        s.check()
    assert 4 in err.value.particles


def test_bad_input_names_the_field():
    with pytest.raises(InputError) as err:
        FEMConfig(hourglass="sticky")
    assert err.value.field == "fem.hourglass"
    _m, s = _block()
    with pytest.raises(InputError) as err:
        s.fix("north")
    assert err.value.field == "fem.node_set"


@pytest.mark.parametrize("kind", ["quad", "hex"])
def test_external_force_and_added_mass_conserve_momentum(kind):
    """apply_external keeps acc = force/mass; a constant force F on a free block for time t
    changes the momentum by F·t exactly (central differences), with the added mass in."""
    m, s = _block(kind, n=3)
    node = m.node_sets["xmax"][0]
    s.add_nodal_mass([node], 5.0)
    F = np.zeros_like(s.x)
    F[node, 0] = 1e6
    s.apply_external(F)  # the force acts from t = 0 (the first half-kick uses it)
    t = 0.0
    for _ in range(50):
        dt = s.stable_dt()
        s.kick_drift(dt)
        s.update(dt, s.time + dt)
        s.forces(s.time + dt)
        s.apply_external(F)
        np.testing.assert_array_equal(s.acc, s.force / s.mass[:, None])
        s.kick(dt)
        t += dt
    mom = (s.mass[:, None] * s.v).sum(axis=0)
    assert mom[0] == pytest.approx(1e6 * t, rel=1e-10)
    assert np.abs(mom[1:]).max() < 1e-9 * 1e6 * t


@pytest.mark.parametrize("kind", ["quad", "hex"])
def test_dashpots_absorb_a_plane_wave(kind):
    """A Gaussian velocity pulse in a laterally constrained bar splits and leaves through
    the dashpots at both ends: < 0.1 % of the energy stays, and the dashpot work accounts
    for the rest (balance kept to 0.5 %). Bulk viscosity off: it would leave the heat of
    the compressive half (4 % here) behind, which is not the boundary's doing."""
    h = 0.01
    if kind == "quad":
        m = box_quad((0, 0), (1, h), (100, 1))
        sides = ("ymin", "ymax")
    else:
        m = box_hex((0, 0, 0), (1, h, h), (100, 1, 1))
        sides = ("ymin", "ymax", "zmin", "zmax")
    v0 = np.zeros_like(m.x)
    v0[:, 0] = np.exp(-(((m.x[:, 0] - 0.4) / 0.05) ** 2))
    s = FEMSystem(m, [elastic_material(E, NU, RHO)], FEMConfig(bulk_c0=0.0, bulk_c1=0.0), v0=v0)
    for k, name in enumerate(sides):
        s.fix(name, [1 + k // 2])
    s.add_dashpots("xmin")
    s.add_dashpots("xmax")
    e0 = s.energies()["balance"]
    while s.time < 1.5 / p_wave_speed(E, NU, RHO):
        s.step(s.stable_dt())
    en = s.energies()
    assert en["kinetic"] + en["internal"] < 0.001 * e0
    assert en["balance"] == pytest.approx(e0, rel=0.005)


def test_erosion_on_plastic_strain_reports_mass():
    m = box_quad((0, 0), (1, 0.2), (10, 2))
    mat = SolverMaterial(
        "steel",
        LinearEOS(rho0=7800.0, K=160e9),
        VonMises(shear_modulus=80e9, yield_stress=1e8, hardening_modulus=0.0),
    )
    s = FEMSystem(m, [mat], FEMConfig(erosion="eps_p", erosion_limit=0.02))
    s.fix("xmin")
    s.fix("xmax", [0], velocity=50.0)
    while s.time < 2e-3 and s.alive.all():
        s.step(s.stable_dt())
    assert not s.alive.all()
    dead = ~s.alive
    assert s.energies()["eroded_mass"] == pytest.approx(float(s.emass[dead].sum()))
    assert np.all(s.sig[dead] == 0.0) and np.all(s.eps_p[dead] >= 0.02)


def test_face_pressure_total_force():
    """p on the x = 1 face of a unit block: total nodal force −p·n·area."""
    m, s = _block("hex", n=2)
    s.add_pressure("xmax", 3e6)
    s.forces(0.0)
    np.testing.assert_allclose(s.force[m.node_sets["xmax"]].sum(axis=0), [-3e6, 0, 0], atol=1e-6)
