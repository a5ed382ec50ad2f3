"""The SPH solver: wave speed, conservation, determinism, resume, guards, 3D, symmetry."""

import numpy as np
import pytest

from rockblast.errors import InstabilityError
from rockblast.run.protocol import Solver
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.verification.setups import (
    elastic_block,
    elastic_material,
    elastic_strip,
    front_speed,
    lattice,
    make_state,
)


def _front_speed(case):
    return front_speed(case)[0]


def test_p_wave_speed_in_uniaxial_strip():
    """Midpoint of a velocity front crosses two probes at c_p = √((K + 4G/3)/ρ), 2 %."""
    case = elastic_strip(n=100)
    c = _front_speed(case)
    assert c == pytest.approx(case.meta["c_p"], rel=0.02)


@pytest.mark.validation
def test_p_wave_speed_converged():
    for n in (200, 400):
        case = elastic_strip(n=n)
        assert _front_speed(case) == pytest.approx(case.meta["c_p"], rel=0.02)


def test_energy_and_momentum_closed_elastic_block():
    """10⁴ steps of a free, strongly deforming elastic block: total energy within 1e-4
    (docs/sph.md and docs/validation.md quote 4·10⁻⁵; measured −2.1·10⁻⁵, so the bound is
    the documented figure with a margin of 2.5), linear momentum to round-off (artificial
    viscosity and stress on)."""
    case = elastic_block(n=16, v0=5.0)
    s = case.solver()
    e0 = s.energies()
    for _ in range(10_000):
        s.step(s.stable_dt())
    s.check()
    e1 = s.energies()
    assert e1["kinetic"] < 0.5 * e0["kinetic"]  # the block really deformed and heated
    assert e1["total"] == pytest.approx(e0["total"], rel=1e-4)
    scale = float(np.sum(s.state.mass) * 5.0)
    assert np.allclose(e1["momentum"], e0["momentum"], rtol=0, atol=1e-12 * scale)


def test_protocol_determinism_and_bitwise_resume():
    case = elastic_block(n=12, v0=20.0)
    base = case.state.copy()
    a = SPHSolver(base.copy(), case.materials, case.config)
    assert isinstance(a, Solver)
    for _ in range(60):
        a.step(a.stable_dt())
    b = SPHSolver(base.copy(), case.materials, case.config)
    for _ in range(25):
        b.step(b.stable_dt())
    snap = b.get_state()
    assert all(isinstance(v, np.ndarray | float | int | str) for v in snap.values())
    c = SPHSolver(base.copy(), case.materials, case.config)  # a fresh start, then resume
    c.set_state(snap)
    for _ in range(35):
        c.step(c.stable_dt())
    fa, fc = a.fields(), c.fields()
    assert a.rebuilds > 1  # lists were rebuilt on the way
    for k in ("x", "v", "rho", "e", "stress", "p"):
        assert np.array_equal(fa[k], fc[k]), k
    assert a.time == c.time and a.step_count == c.step_count == 60


def test_instability_guard_names_particles_and_material():
    case = elastic_block(n=6)
    s = case.solver()
    s.check()
    s.state.rho[5] = -1.0
    s.state.v[7, 0] = np.nan
    with pytest.raises(InstabilityError) as err:
        s.check()
    bad = {int(s.state.id[5]), int(s.state.id[7])}
    assert set(err.value.particles) == bad
    assert err.value.materials == ["elastic", "elastic"]
    assert "non-positive density" in err.value.reason and "NaN" in err.value.reason


def test_tiny_3d_elastic_cube_conserves():
    case = elastic_block(n=6, dim=3, v0=2.0)
    s = case.solver()
    e0 = s.energies()
    for _ in range(300):
        s.step(s.stable_dt())
    s.check()
    e1 = s.energies()
    assert e1["total"] == pytest.approx(e0["total"], rel=2e-3)
    assert np.allclose(e1["momentum"], e0["momentum"], atol=1e-10)
    assert s.state.strain_rate[:, 4:].any()  # out-of-plane components are alive


@pytest.mark.parametrize("dim", [2, 3])
def test_symmetry_plane_equals_mirrored_full_model(dim):
    """A half model with a mirror plane at x = 0 reproduces the full model's half."""
    rng = np.random.default_rng(dim)
    dx = 0.1
    n = 6 if dim == 3 else 10
    half = lattice([0.0] + [0.0] * (dim - 1), [n * dx / 2] + [n * dx] * (dim - 1), dx)
    half = half + rng.normal(0, 0.05 * dx, half.shape)
    vel = rng.normal(0, 1.0, half.shape)
    full = np.concatenate([half, half * np.r_[-1.0, np.ones(dim - 1)]])
    vfull = np.concatenate([vel, vel * np.r_[-1.0, np.ones(dim - 1)]])
    mat = [elastic_material(1e7, 0.3, 1000.0)]
    sh = SPHSolver(make_state(half, dx, 1000.0, v=vel), mat, SPHConfig(symmetry=[(0, 0.0)]))
    sf = SPHSolver(make_state(full, dx, 1000.0, v=vfull), mat, SPHConfig())
    for _ in range(20):
        dt = 1e-5
        sh.step(dt)
        sf.step(dt)
    fh, ff = sh.fields(), sf.fields()
    m = len(half)
    assert np.allclose(fh["x"], ff["x"][:m], rtol=0, atol=1e-12)
    assert np.allclose(fh["v"], ff["v"][:m], rtol=1e-9, atol=1e-9)
    assert np.allclose(fh["stress"], ff["stress"][:m], rtol=1e-8, atol=1e-3)
