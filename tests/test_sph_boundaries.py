"""Ground contact and in-situ stress (sph/boundaries.py) against closed-form results."""

import math

import numpy as np
import pytest

from rockblast.materials.eos.ideal_gas import IdealGasEOS
from rockblast.materials.table import MaterialTable, SolverMaterial
from rockblast.sph.boundaries import (
    Ground,
    apply_stress,
    geostatic_stress,
    ground_positions,
    ground_positions_numpy,
    ground_velocities,
    ground_velocities_numpy,
)
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.sph.state import FIXED
from rockblast.verification.setups import elastic_material, lattice, make_state, p_wave_speed

G_ACC = 9.81
DT = 1.0e-3


# ----------------------------------------------------------------------------- ground
def _particles(x, v, ground):
    """Isolated particles (1 m apart, h = 13 mm: no neighbours) of a very soft solid, so
    that only gravity and the ground act on them; fixed step DT."""
    st = make_state(np.asarray(x, float), 0.01, 1000.0, v=np.asarray(v, float))
    return SPHSolver(
        st, [elastic_material(1.0, 0.25, 1000.0)], SPHConfig(gravity=(0.0, -G_ACC), ground=ground)
    )


def _by_id(s, key):
    return getattr(s.state, key)[np.argsort(s.state.id)]


def test_dropped_particle_lands_at_free_fall_time_and_stops():
    """From height H the particle lands at t = √(2H/g) (to within one step; the leapfrog
    is exact for a constant acceleration, y = H − g t²/2 before) and then stays on the
    ground at rest, also when it came in obliquely (μ = inf, and μ = 10 ≥ |v_t/v_n|)."""
    H = 1.0
    t_ff = math.sqrt(2.0 * H / G_ACC)
    for mu in (None, 10.0):
        s = _particles([[0.0, H], [1.0, H]], [[0.0, 0.0], [1.0, 0.0]], Ground(1, 0.0, mu))
        t_land = None
        while s.time < t_ff + 0.1:
            s.step(DT)
            y = _by_id(s, "x")[:, 1]
            if t_land is None and np.all(y == 0.0):
                t_land = s.time
            if t_land is None:
                np.testing.assert_allclose(y, H - 0.5 * G_ACC * s.time**2, rtol=1e-9)
            else:
                assert np.all(y == 0.0) and np.all(_by_id(s, "v") == 0.0)
        assert 0.0 <= t_land - t_ff < DT + 1e-12
        x_end = _by_id(s, "x")[1, 0]
        assert x_end == pytest.approx(1.0 + 1.0 * t_land, abs=1.5 * DT)  # no sliding


def test_sliding_particle_decelerates_at_mu_g():
    """On the ground with speed v0 and friction μ the particle decelerates at μg
    (Coulomb) and stops after v0²/(2μg) in v0/(μg); μ = 0 slides freely."""
    v0, mu = 2.0, 0.5
    s = _particles([[0.0, 0.0], [1.0, 0.0]], [[v0, 0.0], [0.0, 0.0]], Ground(1, 0.0, mu))
    t_stop = v0 / (mu * G_ACC)
    while s.time < 0.5 * t_stop:
        s.step(DT)
    assert _by_id(s, "v")[0, 0] == pytest.approx(v0 - mu * G_ACC * s.time, rel=1e-9)
    while s.time < 1.2 * t_stop:
        s.step(DT)
    x, v = _by_id(s, "x"), _by_id(s, "v")
    assert x[0, 0] == pytest.approx(v0**2 / (2.0 * mu * G_ACC), rel=0.01)
    assert np.all(v == 0.0) and np.all(x[:, 1] == 0.0)
    free = _particles([[0.0, 0.0], [1.0, 0.0]], [[v0, 0.0], [0.0, 0.0]], Ground(1, 0.0, 0.0))
    for _ in range(200):
        free.step(DT)
    assert _by_id(free, "x")[0, 0] == pytest.approx(v0 * free.time, rel=1e-12)


def test_ground_span_limits_the_plane():
    """A floor over x ≥ 0.5 only: the particle above it lands, the one beside it falls on
    (a bench floor in front of the toe, not under the bench)."""
    g = Ground(1, 0.0, None, span=(0.5, math.inf))
    s = _particles([[0.0, 1.0], [1.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]], g)
    for _ in range(700):
        s.step(DT)
    y = _by_id(s, "x")[:, 1]
    assert y[1] == 0.0
    assert y[0] == pytest.approx(1.0 - 0.5 * G_ACC * s.time**2, rel=1e-9)


@pytest.mark.parametrize("dim", [2, 3])
def test_ground_compiled_matches_numpy(dim):
    rng = np.random.default_rng(3)
    n = 400
    x0 = rng.uniform(-1.0, 1.0, (n, dim))
    v0 = rng.normal(0.0, 1.0, (n, dim))
    x0[:20, 1] = 0.1  # exactly on the plane
    v0[:10, 1 % dim] = 0.0
    v0[10:20, 0] = 0.0
    for axis in (1, dim - 1):
        for span in ((-math.inf, math.inf), (-0.2, 0.3)):
            for mu in (-1.0, 0.0, 0.3, 5.0):
                xs = x0.copy()
                ground_positions(xs, axis, 0.1, span[0], span[1], 0)
                xr = ground_positions_numpy(x0, axis, 0.1, span[0], span[1], 0)
                np.testing.assert_array_equal(xs, xr)
                vs = v0.copy()
                ground_velocities(xs, vs, axis, 0.1, mu, span[0], span[1], 0)
                vr = ground_velocities_numpy(xr, v0, axis, 0.1, mu, span[0], span[1], 0)
                np.testing.assert_allclose(vs, vr, rtol=1e-14, atol=1e-15)
                assert not np.array_equal(vs, v0)  # the case does exercise the contact


# ----------------------------------------------------------------------- in-situ stress
E, NU, RHO, K0 = 50e9, 0.25, 2700.0, 0.5


def _column(initialise, steps=3000, dx=0.25, width=10, height=40, base=3):
    """Rock column on a rigid base (``base`` layers of FIXED particles), laterally confined
    by symmetry planes, under gravity; optionally with the geostatic stress."""
    W, H = width * dx, height * dx
    x = lattice([0.0, -base * dx], [W, H], dx)
    st = make_state(x, dx, RHO)
    st.flags[x[:, 1] < 0.0] = FIXED
    mats = [elastic_material(E, NU, RHO)]
    if initialise:
        apply_stress(st, MaterialTable(mats), geostatic_stress(st, H, G_ACC, K0))
    s = SPHSolver(st, mats, SPHConfig(gravity=(0.0, -G_ACC), symmetry=[(0, 0.0), (0, W)]))
    v_max = 0.0
    for _ in range(steps):
        s.step(s.stable_dt())
        v_max = max(v_max, float(np.abs(s.state.v).max()))
    s.check()
    f = s.fields()
    y = f["x"][:, 1]
    inner = (y > 4 * dx) & (y < H - 4 * dx)
    return (
        v_max,
        f["stress"][inner],
        RHO * G_ACC * (H - y[inner]),
        G_ACC * H / p_wave_speed(E, NU, RHO),
    )


def test_geostatic_column_stays_at_rest():
    """Initialised with σ_v = −ρ g depth, σ_h = K0 σ_v, a column under gravity stays at
    rest over 3000 steps (≈ 7 P-wave transits): max |v| < 3 % of g H/c_p, the speed the
    gravity load gives a column released without it (measured 1.0 %: the cubic kernel's
    lattice gradient normalisation 1.01 at h = 1.3Δx); interior σ_v within 2 % of ρ g depth
    (measured 0.7 %) and σ_h = K0 σ_v within 1 % (measured 0.1 %)."""
    v_max, sig, sv, v_ref = _column(True)
    assert v_max < 0.03 * v_ref
    np.testing.assert_allclose(-sig[:, 1], sv, rtol=0.02)
    np.testing.assert_allclose(sig[:, 0], K0 * sig[:, 1], rtol=0.01)
    np.testing.assert_allclose(sig[:, 2], K0 * sig[:, 1], rtol=0.01)  # plane strain σzz
    np.testing.assert_allclose(sig[:, 3:], 0.0, atol=1e-3 * sv.max())


def test_column_without_initial_stress_moves():
    """The control: without the initial stress the same column starts to fall and
    oscillates (max |v| near g H/c_p, measured 0.94), and under lateral confinement its
    elastic response gives σ_h/σ_v = ν/(1 − ν), whatever the initial K0."""
    v_max, sig, _sv, v_ref = _column(False)
    assert v_max > 0.5 * v_ref
    np.testing.assert_allclose(sig[:, 0] / sig[:, 1], NU / (1.0 - NU), rtol=0.01)


def test_apply_stress_sets_a_given_stress_exactly():
    """A given Cauchy σ (tension positive, with shear) on the solid particles: p = −tr σ/3,
    S = σ + pI, ρ = ρ0(1 + p/K) from the linear EOS; gas particles untouched; the solver
    reports σ back."""
    x = lattice([0.0, 0.0], [0.04, 0.02], 0.01)
    st = make_state(
        x,
        0.01,
        np.where(x[:, 0] < 0.02, RHO, 1.2),
        mat=(x[:, 0] >= 0.02) * 1,
        e=np.where(x[:, 0] < 0.02, 0.0, 2.0e5),
    )
    gas = SolverMaterial("air", IdealGasEOS(rho0=1.2, gamma=1.4))
    mats = [elastic_material(E, NU, RHO), gas]
    sigma = np.array([-3.0e6, -5.0e6, -2.5e6, 1.0e6, 0.0, 0.0])
    rock = st.mat == 0
    gas_before = (st.rho[~rock].copy(), st.p[~rock].copy(), st.S[~rock].copy())
    apply_stress(st, MaterialTable(mats), sigma)
    p = 3.5e6
    K = E / (3.0 * (1.0 - 2.0 * NU))
    np.testing.assert_allclose(st.p[rock], p, rtol=1e-15)
    dev = sigma + p * np.array([1, 1, 1, 0, 0, 0])
    np.testing.assert_allclose(st.S[rock], np.tile(dev, (rock.sum(), 1)), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(st.rho[rock], RHO * (1.0 + p / K), rtol=1e-12)
    for a, b in zip(gas_before, (st.rho[~rock], st.p[~rock], st.S[~rock]), strict=True):
        np.testing.assert_array_equal(a, b)
    f = SPHSolver(st, mats, SPHConfig()).fields()
    np.testing.assert_allclose(
        f["stress"][f["material"] == 0], np.tile(sigma, (4, 1)), rtol=1e-9, atol=1e-3
    )


def test_geostatic_stress_formula():
    """σ_v = −ρ g (surface − y) below the surface, 0 above; σ_h = K0 σ_v; no shear."""
    st = make_state(np.array([[0.0, 2.0], [0.0, -3.0], [0.0, 7.0]]), 0.5, 2000.0)
    sig = geostatic_stress(st, 5.0, 10.0, 0.4)
    sv = np.array([-2000.0 * 10.0 * 3.0, -2000.0 * 10.0 * 8.0, 0.0])
    np.testing.assert_allclose(sig[:, 1], sv)
    np.testing.assert_allclose(sig[:, [0, 2]], 0.4 * np.stack([sv, sv], axis=1))
    np.testing.assert_array_equal(sig[:, 3:], 0.0)
    sig_x = geostatic_stress(st, 5.0, 10.0, 0.4, axis=0, rho=1000.0)
    np.testing.assert_allclose(sig_x[:, 0], -1000.0 * 10.0 * 5.0)


def test_ground_span_is_validated():
    from rockblast.errors import InputError

    with pytest.raises(InputError, match="span_axis"):
        Ground(1, 0.0, None, span=(0.0, 1.0), span_axis=1)
    with pytest.raises(InputError, match="lo <= hi"):
        Ground(1, 0.0, None, span=(2.0, 1.0))
    assert Ground(0, 0.0, None).arrays()[1:3] == (-math.inf, math.inf)  # everywhere
