"""Axisymmetric SPH (rockblast.sph.axisymmetric) against closed forms: the breathing
period of a free elastic sphere (Love §195) and of a long free cylinder (the plane-strain
disc's, Love §196), energy conserved as in 2D, axial momentum exact, the compiled hoop
terms against their NumPy twins, and the set-up errors."""

import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.materials.library import get_material
from rockblast.materials.table import ADAPT_H, MaterialTable
from rockblast.run.step import march
from rockblast.simulation.energy import dashpot_force
from rockblast.sph import axisymmetric as axi
from rockblast.sph.boundaries import apply_stress
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.sph.state import VISCOUS, ParticleState
from rockblast.verification.axisymmetric import (
    axial_column,
    breathing_body,
    measured_period,
    spherical_charge,
)
from rockblast.verification.setups import elastic_material, front_speed, lattice
from rockblast.verification.sphere import (
    effective_radius,
    pressurised_sphere,
    run_pressurised_sphere,
    shell_medians,
    thick_sphere,
)


@pytest.mark.parametrize(
    "body, tol",
    [("sphere", 0.01), ("cylinder", 0.01), ("disc", 0.01)],  # disc: the plain 2D passes
)
def test_breathing_period_of_a_free_body(body, tol):
    """n = 20 across the radius; measured: sphere +0.50 % (n = 10: +1.88 %, n = 40:
    −0.24 %), cylinder −0.13 % (+0.37 %, −0.26 %), plane-strain disc +0.21 %. (Before the
    axis correction g: sphere +0.36 % (+1.35, −0.27), cylinder −0.34 % (−0.35, −0.32).)"""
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
    g = rng.uniform(0.4, 1.1, 50)
    rate = np.zeros((50, 6))
    axi.hoop_rate(x, v, 1e-3, g, rate)
    assert rate[:, 2] == pytest.approx(axi.hoop_rate_numpy(x, v, 1e-3, g), rel=1e-14)
    acc = np.zeros((50, 2))
    axi.hoop_forces(x, rho, sig, g, acc)
    assert acc[:, 0] == pytest.approx(axi.hoop_forces_numpy(x, rho, sig, g), rel=1e-14)
    assert np.all(acc[:, 1] == 0.0)
    barea = rng.uniform(0.01, 0.02, 50)
    ring = np.zeros(50)
    axi.ring_area(x, barea, ring)
    assert ring == pytest.approx(axi.ring_area_numpy(x, barea), rel=1e-14)
    mass, h0, dx0 = rng.uniform(0.5, 2.0, (3, 50))
    adapt = rng.uniform(size=50) < 0.5
    props = np.zeros((2, 10))
    props[1, ADAPT_H] = 1.0
    h = rng.uniform(0.5, 2.0, 50)
    want = axi.adaptive_h_numpy(x, mass, rho * 1e-3, h0, dx0, adapt, 0.5, 4.0, h)
    axi.adaptive_h(x, mass, rho * 1e-3, h0, dx0, adapt.astype(np.int32), props, 0.5, 4.0, h)
    assert h == pytest.approx(want, rel=1e-14)


def test_radial_gradient_matches_its_numpy_twin_and_is_one_off_the_mirrors():
    """g (the kink correction of the flux r·σ at planes of constant r) against all-pairs
    explicit images, with the axis, a mirror at r = R and one across z; 1 beyond 2h of
    the r-planes, 0.44 on the lattice row next to the axis."""
    dx, R = 0.1, 1.2
    x = lattice([0.0, 0.0], [R, 0.8], dx)
    x += np.random.default_rng(4).uniform(-0.05, 0.05, x.shape) * dx
    mirrors = [(0, 0.0), (0, R), (1, 0.0)]
    st = ParticleState.from_arrays(
        2, x, 1000.0 * x[:, 0] * dx * dx, np.full(len(x), 1000.0), np.full(len(x), 1.3 * dx)
    )
    mat = [elastic_material(1e7, 0.25, 1000.0)]
    sph = SPHSolver(st, mat, SPHConfig(symmetry=mirrors, axisymmetric=True))
    s = sph.state
    area = s.mass / (s.rho * s.x[:, 0])
    want = axi.radial_gradient_numpy(s.x, area, s.h, sph._kid, mirrors)
    assert sph._axi.grad_r == pytest.approx(want, rel=1e-12)
    far = (s.x[:, 0] > 2.6 * dx + 0.01) & (s.x[:, 0] < R - 2.6 * dx - 0.01)
    assert np.all(sph._axi.grad_r[far] == 1.0)
    first = sph._axi.grad_r[s.x[:, 0] < dx]
    assert np.all((first > 0.35) & (first < 0.65))  # jittered lattice (0.44 on the exact one)


def test_uniform_stress_is_in_equilibrium_by_the_axis_and_across_the_gas_wall():
    """Gas at p in a spherical cavity, the rock prestressed to the same isotropic −p: every
    particle in equilibrium up to the kernel's lattice normalisation (|ρ r a| ≤ 1.2
    % of p, the divergence of r read as 1.0105; measured 1.05 %). Before the kink
    correction g the row next to the axis read 55 % (hundreds of m/s in the gas
    within a step), and with 2σ_gas on the one-sided gas–rock pairs, as in 2D, the
    gas by the wall 49 % (rock side 52 %; the cavity run went unstable); the (r_a +
    r_b)σ_gas pair balances it."""
    case = pressurised_sphere(a=0.1, extent=0.2, dx=0.1 / 8, outer="sphere", axisymmetric=True)
    st, p0, dx = case.state, case.meta["p0"], case.meta["dx"]
    st.flags[:] = 0
    table = MaterialTable(case.materials)
    sig = np.zeros((st.n, 6))
    sig[:, :3] = -p0
    apply_stress(st, table, sig, select=st.mat == 0)
    st.mass[:] = st.rho * st.x[:, 0] * dx * dx
    sph = SPHSolver(st, table, case.config)
    s = sph.state
    inner = np.hypot(s.x[:, 0], s.x[:, 1]) < 0.2 - 3 * dx  # off the free surface
    resid = np.abs(s.rho * s.x[:, 0] * np.linalg.norm(s.acc, axis=1))[inner] / p0
    assert (s.mat[inner] == 1).sum() > 40
    assert resid.max() < 0.012


def test_axisymmetric_set_up_errors_name_the_field():
    case = breathing_body(n=6, body="sphere")
    with pytest.raises(InputError, match="symmetry"):
        SPHSolver(case.state, case.materials, SPHConfig(axisymmetric=True))
    st = case.state
    st.x[0, 0] = -0.01
    with pytest.raises(InputError, match="r > 0"):
        SPHSolver(st, case.materials, case.config)


# ---------------------------------------------------------------- dashpots, plane wave


def test_dashpot_acceleration_goes_with_the_rings_area():
    """A ring's Lysmer–Kuhlemeyer force ρ c_p v (r·barea) on its per-radian mass ρ r A:
    the acceleration −c_p v barea/A of the 2D edge at every r (the solver takes r·barea;
    with barea itself the force would fall as 1/r). The energy recorder's dashpot force
    is the same force."""
    case = axial_column(n=40, absorbing=True)
    st = case.state
    st.v[:] = (0.0, 0.1)  # rigid motion: no strain, only the dashpots act
    sph = SPHSolver(st, case.materials, case.config)
    s = sph.state
    end = (s.flags & VISCOUS) != 0
    assert end.sum() == 6
    want = -case.meta["c_p"] * 0.1 / case.meta["dx"]
    assert s.acc[end, 1] == pytest.approx(np.full(6, want), rel=1e-9)
    assert np.abs(s.acc[~end]).max() < 1e-9 * abs(want)
    rows = np.flatnonzero(end)
    force = dashpot_force(sph, rows, s.v[rows])
    assert force[:, 1] == pytest.approx(s.mass[rows] * want, rel=1e-9)


def _axial_front(case):
    """Speed of the front's midpoint (v_z = v0/4) between the two probes, and the largest
    |v_r|/v0 at the end away from the column's ends (0.05 L < z < 0.95 L)."""
    speed, sph = front_speed(case, axis=1)
    f = sph.fields()
    body = (f["x"][:, 1] > 0.05) & (f["x"][:, 1] < 0.95)
    return speed, float(np.abs(f["v"][body, 0]).max()) / case.meta["v0"]


def test_plane_p_wave_along_the_axis():
    """Uniaxial strain along the axis (column r < 6Δx, mirror at r = R, n = 200 along):
    the front runs at c_p within 1 % (measured +0.93 %; n = 100: +0.78 %; the plane 2D
    strip at n = 200: +1.0 %, the cubic kernel's lattice normalisation 1.0105), and the
    hoop terms leave it plane: |v_r| ≤ 2 % of v0 (measured 0.9 %, the same 1 %
    normalisation between the flux's σ_rr/r and the hoop σ_θθ/r)."""
    speed, vr = _axial_front(axial_column(n=200))
    assert speed == pytest.approx(axial_column(n=10).meta["c_p"], rel=0.01)
    assert vr < 0.02


@pytest.mark.parametrize("absorbing, want", [(True, 0.5), (False, 1.0)])
def test_dashpot_end_takes_the_wave_without_reflection(absorbing, want):
    """The front (v0/2) reaches the end z = L at 0.7 L/c_p; 0.15 L/c_p later the last
    0.1 L move at v0/2 with dashpots there (matched impedance; measured 0.503 v0) and at
    v0 at a free end (the reflection doubles it; measured 0.993 v0). With barea taken
    as the ring's area (before the fix) the dashpots were 1/r too strong, the ring next
    to the axis by a factor 1/(0.5Δx) = 200 m⁻¹ here: the run went unstable (runaway
    velocity at step 53)."""
    case = axial_column(n=100, absorbing=absorbing)
    sim = case.simulation()
    sph = sim.system("sph")
    march(sim, 0.85 / case.meta["c_p"])
    f = sph.fields()
    end = f["x"][:, 1] > 0.9
    mean = float(np.mean(f["v"][end, 1])) / case.meta["v0"]
    assert mean == pytest.approx(want, abs=0.1 if not absorbing else 0.05)


# ---------------------------------------------------------------- spherical cavity


def _cavity(n, dim=3, axisymmetric=True, t_over=14.0):
    """Gas-filled spherical cavity a = nΔx, b = 4a, dashpot surface, artificial stress
    off, settled at t_over a/c_p (as tests/test_sph_3d.py reads the 3D octant): (the
    measured σ_r, σ_θ over the free thick shell at 1.5, 2, 2.5a; the fitted cavity
    offset in Δx; the residuals about the shell of that radius)."""
    a = 0.1
    case = pressurised_sphere(
        a=a,
        extent=4 * a,
        dx=a / n,
        outer="sphere",
        read_radii=(1.5, 2.0, 2.5),
        artificial_stress=False,
        dim=dim,
        axisymmetric=axisymmetric,
    )
    m = case.meta
    out = run_pressurised_sphere(case, t_end=t_over * a / m["c_p"], every=10**9)
    sr, st = (
        np.array(v)
        for v in shell_medians(out["fields"], a, m["read_radii"], axisymmetric=axisymmetric)
    )
    r, b = np.array(m["read_radii"]) * a, 4 * a
    tr, tt = thick_sphere(m["p0"], a, b, r)
    ae = effective_radius(sr, st, r, m["p0"], a, b, 3)
    er, et = thick_sphere(m["p0"], ae, b, r)
    return np.r_[sr / tr, st / tt], (ae - a) / m["dx"], np.r_[sr / er, st / et] - 1.0


def test_spherical_cavity_within_5_percent_of_the_thick_shell_at_24_spacings():
    """The 3D octant's pressurised cavity (gas 2000:1 at p, b = 4a, dashpots on the
    sphere r = b) as a quarter of the meridian plane, a = 24Δx (7 242 rings, ~8 s):
    σ_r and σ_θ at 1.5, 2, 2.5a within 5 % of the free thick shell (Lamé; measured
    +1.5 … +4.5 %), the 5 % the 3D octant would need ~3·10⁵ particles for. The field is
    the shell of a cavity a + δΔx: δ = 0.24 (bounds 0.1–0.5; 3D 0.35–0.42, 2D
    0.44–0.50), within 1.5 % once fitted (bound 3 %)."""
    ratio, off, resid = _cavity(24)
    assert np.allclose(ratio, 1.0, atol=0.05)
    assert np.all(ratio > 1.0)  # the offset is outward, as in 2D and 3D
    assert 0.1 < off < 0.5
    assert np.abs(resid).max() < 0.03


@pytest.mark.validation
def test_spherical_cavity_axisymmetric_against_the_3d_octant():
    """The same cavity at a = 6Δx and 8Δx, axisymmetric against the 3D octant (7 232 and
    17 172 particles, ~1 min): both read high by the surface offset, the axisymmetric
    field by less (δ = 0.21, 0.33 against 0.35, 0.38), so the cross-check converges as
    the offsets' difference, ~(δ₃ − δ_axi)·3Δx/a. Measured, axisymmetric over 3D: at
    6Δx −6.4, −4.6, −2.3 % (σ_r at 1.5, 2, 2.5a), −8.0, −6.3, −10.6 % (σ_θ), mean
    −6.4 %; at 8Δx −2.5, −1.4, +3.6 %, −8.0, −3.6, −1.3 %, mean −2.2 %. Bounds: each
    within 12 %, the means within 8 % (6Δx) and 4 % (8Δx)."""
    for n, mean_tol in ((6, 0.08), (8, 0.04)):
        r_axi, off_axi, _ = _cavity(n)
        r_3d, off_3d, _ = _cavity(n, axisymmetric=False)
        assert 0.15 < off_axi < 0.5 and 0.3 < off_3d < 0.5
        assert off_axi < off_3d
        assert np.allclose(r_axi / r_3d, 1.0, atol=0.12)
        assert abs(r_axi.mean() / r_3d.mean() - 1.0) < mean_tol


# ---------------------------------------------------------------- spherical detonation


def _spherical_front(n):
    """Front radius (the outermost particle above P_CJ/2) against time of a TNT sphere
    of radius 5 cm lit at its centre, to 0.8 R/D; its slope over the last two thirds of
    the run over D, and the mean peak pressure over P_CJ there."""
    case = spherical_charge(get_material("tnt"), radius=0.05, n=n)
    sim = case.simulation()
    sph = sim.system("sph")
    D, P = case.meta["D"], case.meta["P_CJ"]
    rows = []

    def after(_sim, k):
        if k % 5 == 0:
            f = sph.fields()
            R = np.hypot(f["x"][:, 0], f["x"][:, 1])
            hot = f["p"] > 0.5 * P
            if hot.any():
                rows.append((sph.time, R[hot].max(), f["p"].max()))

    march(sim, 0.8 * 0.05 / D, after)
    fr = np.array(rows)
    k = len(fr) // 3
    return np.polyfit(fr[k:, 0], fr[k:, 1], 1)[0] / D, float(fr[k:, 2].mean()) / P


def test_spherical_detonation_runs_at_the_vod():
    """A TNT sphere (5 cm, 100 particles across the radius, 7 857 rings, programmed burn
    as the plane columns) lit at its centre: the front's radius grows at the VOD within
    2 % (measured +0.34 %; 50 across: +0.81 %, 200: +0.14 %). The diverging front's
    peak stands below P_CJ (measured 0.72; the smeared front and the spherical Taylor
    wave's steeper fall), bounded loosely."""
    speed, peak = _spherical_front(100)
    assert speed == pytest.approx(1.0, abs=0.02)
    assert 0.5 < peak < 1.1


@pytest.mark.validation
def test_spherical_detonation_converges_to_the_vod():
    """200 particles across the radius (31 000 rings): +0.14 % (bound 1 %)."""
    speed, _ = _spherical_front(200)
    assert speed == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize(
    "kw", [{"dim": 2}, {"full_z": True}, {"loading": "wall"}], ids=["dim", "full_z", "wall"]
)
def test_axisymmetric_cavity_names_unsupported_options(kw):
    """The axisymmetric cavity is the sphere (dim 3) with gas loading: the plane-strain
    twin, the doubled body and the wall load (no axisymmetric borehole load yet) are
    refused by name."""
    with pytest.raises(ValueError, match="axisymmetric"):
        pressurised_sphere(axisymmetric=True, **kw)


def test_axisymmetric_cavity_masses_are_per_radian():
    """Σm over the rock rings is the mass per radian of the half shell z ≥ 0,
    ∫∫ ρ r dr dz = ρ (b³ − a³)/3 (= its mass ρ (2π/3)(b³ − a³) over 2π), to the
    lattice's staircase (measured +0.4 %, bound 2 %)."""
    a, b = 0.1, 0.4
    case = pressurised_sphere(a=a, extent=b, dx=a / 8, outer="sphere", axisymmetric=True)
    st, rho = case.state, case.meta["rho"]
    rock = st.mat == 0
    want = rho * (b**3 - a**3) / 3.0  # ∫∫ ρ r dr dz over the quarter annulus
    assert float(st.mass[rock].sum()) == pytest.approx(want, rel=0.02)
    assert case.config.axisymmetric and (0, 0.0) in case.config.symmetry
