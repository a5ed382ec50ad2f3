"""SPH verification in 3D (issue 12): P-wave speed, conservation, plane detonation, the
mirror planes against the doubled body, the spherical cavity. Every case is a set-up of
rockblast.verification marched through the one run loop (run.step.march); figures in
docs/sph.md (Verification, 3D rows)."""

import numpy as np
import pytest

from rockblast.materials.library import get_material
from rockblast.run.step import guarded_step, march
from rockblast.verification.setups import (
    detonation_tube,
    elastic_block,
    elastic_strip,
    front_speed,
)
from rockblast.verification.sphere import (
    effective_radius,
    lame_sphere,
    pressurised_sphere,
    run_pressurised_sphere,
    sharpe_stresses,
    shell_medians,
    shell_solution,
    thick_sphere,
)


def _front_speed(case):
    return front_speed(case)[0]


def test_p_wave_speed_3d_prism():
    """Square prism 6 × 6 particles across with mirror planes on all four sides, n = 100
    along: the front runs at c_p = √((K + 4G/3)/ρ) within 2 % (measured −0.85 %; the 2D
    strip at the same n: +1.0 %)."""
    case = elastic_strip(n=100, dim=3)
    assert case.state.dim == 3 and len(case.config.symmetry) == 4
    assert _front_speed(case) == pytest.approx(case.meta["c_p"], rel=0.02)


@pytest.mark.validation
def test_p_wave_speed_3d_prism_converged():
    """n = 200 along (24 000 particles): −0.72 % of c_p."""
    case = elastic_strip(n=200, dim=3)
    assert _front_speed(case) == pytest.approx(case.meta["c_p"], rel=0.02)


def test_energy_and_momentum_closed_elastic_cube():
    """The 2D test's tolerances (total energy within 1e-4, momentum to 1e-12 of M v0) on a
    free, strongly deforming elastic cube, 8³ particles, 2000 steps (artificial viscosity
    and stress on). Measured −4.4·10⁻⁵ (a margin of 2.3, the 2D test's is 2.5); 5000
    steps: −9.7·10⁻⁵, 10⁴: −1.1·10⁻⁴, while the 2D square at the same n = 8 over 10⁴
    steps gives −4.1·10⁻⁴ (the error is the resolution's, not 3D's; 2D's n = 16 gives
    −2.1·10⁻⁵). Momentum: 1.2·10⁻¹⁵ of M v0 after 5000 steps."""
    v0 = 5.0
    case = elastic_block(n=8, dim=3, v0=v0)
    sim = case.simulation()
    sph = sim.system("sph")
    e0 = sph.energies()
    for _ in range(2000):
        guarded_step(sim, np.inf)
    e1 = sph.energies()
    assert e1["kinetic"] < 0.7 * e0["kinetic"]  # the cube really deformed and heated
    assert e1["total"] == pytest.approx(e0["total"], rel=1e-4)
    scale = float(np.sum(sph.state.mass) * v0)
    assert np.allclose(e1["momentum"], e0["momentum"], rtol=0, atol=1e-12 * scale)
    assert np.abs(sph.state.strain_rate[:, 4:]).max() > 0.0  # out-of-plane shear alive


def _detonation_3d(name, n, layers=4):
    case = detonation_tube(get_material(name), length=0.1, n=n, dim=3, layers=layers)
    sim = case.simulation()
    sph = sim.system("sph")
    D, fronts, peaks = case.meta["D"], [], []

    def after(_sim, k):
        if k % 10 == 0:
            f = sph.fields()
            i = int(np.argmax(f["p"]))
            fronts.append((sph.time, f["x"][i, 0]))
            peaks.append(f["p"][i])

    march(sim, 0.8 * 0.1 / D, after)
    fr = np.array(fronts)
    k = len(fr) // 3  # once the front has formed
    speed = np.polyfit(fr[k:, 0], fr[k:, 1], 1)[0]
    return speed / D, float(np.mean(peaks[k:])) / case.meta["P_CJ"]


# validation tier: the default suite reached 19 min 28 s from a fresh clone
@pytest.mark.validation
def test_plane_detonation_3d_prism():
    """TNT column 0.1 m, n = 200 along, 4 × 4 across with mirror planes: the pressure peak
    runs at the set VOD within 2 % (measured −0.4 %; n = 250: −0.3 %) and stands within
    10 % of P_CJ as in 1D (measured 0.91; n = 250: 0.93; 1D n = 500: 1.03)."""
    speed, peak = _detonation_3d("tnt", 200)
    assert speed == pytest.approx(1.0, abs=0.02)
    assert peak == pytest.approx(1.0, abs=0.10)


def test_mirror_planes_match_the_doubled_body():
    """Gas-filled spherical cavity (a = 4Δx) in a cube with dashpot faces: the octant
    (mirrors x = 0, y = 0, z = 0) against the body doubled across z = 0 (−L ≤ z ≤ L, no
    mirror there). The probe's peak radial velocity at 1.5a and the σ_r shell medians
    at 1.5a and 2a agree within 2 % (measured: to 2·10⁻¹⁵)."""
    kw = dict(a=0.1, extent=0.3, dx=0.025)
    octant = pressurised_sphere(**kw)
    half = pressurised_sphere(full_z=True, **kw)
    assert half.state.n == 2 * octant.state.n
    t_end = 4.0 * kw["a"] / octant.meta["c_p"]
    ro = run_pressurised_sphere(octant, t_end=t_end, every=1)
    rh = run_pressurised_sphere(half, t_end=t_end, every=1)
    assert ro["steps"] == rh["steps"]
    peak_o, peak_h = ro["probe_vr"].max(), rh["probe_vr"].max()
    assert peak_o > 0.0
    assert peak_o == pytest.approx(peak_h, rel=0.02)
    assert ro["srr"][-1] == pytest.approx(rh["srr"][-1], rel=0.02)


def test_spherical_cavity_references():
    """The closed forms the cavity check reads against: Sharpe's step-pressure solution
    settles on Lamé's σ_r = −p (a/r)³, σ_θ = +p/2 (a/r)³ (within 2 % by τ = 8 a/c_p at
    1.5a and 2a, the set-up's t_read), the thick shell is in equilibrium
    (dσ_r/dr + 2(σ_r − σ_θ)/r = 0), has σ_r = −p at a and 0 at b, and tends to Lamé as
    b → ∞; the staircase wall carries the octant's projected area π a²/4 per axis."""
    case = pressurised_sphere()
    m = case.meta
    a, p0 = m["a"], m["p0"]
    r = np.array(m["read_radii"]) * a
    sr, st = sharpe_stresses(r, m["t_read"], p0, a, m["c_p"], m["c_s"], m["G"], m["rho"])
    lr, lt = lame_sphere(p0, a, r)
    assert np.allclose(sr, lr, rtol=0.02) and np.allclose(st, lt, rtol=0.02)
    early = 0.5 * (r - a) / m["c_p"]
    s0, _ = sharpe_stresses(r, early, p0, a, m["c_p"], m["c_s"], m["G"], m["rho"])
    assert np.all(s0 == 0.0)  # nothing ahead of the front
    b = 4.0 * a
    rr = np.linspace(a, b, 2001)
    tr, tt = thick_sphere(p0, a, b, rr)
    assert tr[0] == pytest.approx(-p0) and tr[-1] == pytest.approx(0.0, abs=1e-9 * p0)
    resid = np.gradient(tr, rr) + 2.0 * (tr - tt) / rr
    assert np.abs(resid[2:-2]).max() < 1e-3 * p0 / a
    assert np.allclose(thick_sphere(p0, a, 1e3 * a, r), lame_sphere(p0, a, r), rtol=1e-6)
    wall = pressurised_sphere(loading="wall", dx=a / 8).loads[0]
    for axis in range(3):
        proj = wall.area[wall.normal[:, axis] > 0.5].sum()
        assert proj == pytest.approx(np.pi * a**2 / 4.0, rel=0.05)


def _cavity(n, dim, t_over=14.0):
    """Gas-filled cavity a = nΔx in a quarter/octant of a disc/ball b = 4a with a dashpot
    surface, artificial stress off, settled at t_over a/c_p: returns (the measured σ_r,
    σ_θ over the shell solution at 1.5, 2, 2.5a; the fitted effective radius offset in
    units of Δx; the relative residuals about the shell of that effective radius)."""
    a = 0.1
    case = pressurised_sphere(
        a=a,
        extent=4 * a,
        dx=a / n,
        outer="sphere",
        read_radii=(1.5, 2.0, 2.5),
        artificial_stress=False,
        dim=dim,
    )
    m = case.meta
    out = run_pressurised_sphere(case, t_end=t_over * a / m["c_p"], every=10**9)
    sr, st = (np.array(v) for v in shell_medians(out["fields"], a, m["read_radii"]))
    r, b = np.array(m["read_radii"]) * a, 4 * a
    tr, tt = shell_solution(m["p0"], a, b, r, dim)
    ae = effective_radius(sr, st, r, m["p0"], a, b, dim)
    er, et = shell_solution(m["p0"], ae, b, r, dim)
    return np.r_[sr / tr, st / tt], (ae - a) / m["dx"], np.r_[sr / er, st / et] - 1.0


# validation tier (39 s with a cold compile cache): the default tier checks the spherical
# cavity against the closed form in axisymmetric form (tests/test_sph_axisymmetric.py)
@pytest.mark.validation
def test_spherical_cavity_settles_on_the_thick_shell_of_the_2d_offset():
    """Quasi-static spherical cavity (the octant, a = 6Δx, b = 4a, gas at p; dashpots on
    the outer sphere damp the waves and carry no static load, so the field settles on the
    free thick shell, :func:`thick_sphere`), read at 14 a/c_p. The field has the shell's
    shape (σ_r ∝ and σ_θ ∝ the shell's r-dependence, within 7 % once the cavity radius is
    fitted; measured ≤ 4.5 %), but its magnitude is 13–23 % high: the loaded surface of a
    lattice cavity lies 0.35Δx beyond the cell faces (fitted). The 2D cylinder at the same
    a/Δx has the same offset (0.44Δx; 2D and 3D within 0.2Δx), so this is SPH's
    first-order surface error, not a 3D one; it falls with Δx (-m validation). Issue 12's
    5 % on the absolute stresses needs a ≳ 25Δx in 3D (2D: within 4.3 % at a = 24Δx)."""
    ratio3, off3, resid3 = _cavity(6, 3)
    ratio2, off2, _ = _cavity(6, 2)
    assert 0.2 < off3 < 0.6 and 0.2 < off2 < 0.6
    assert abs(off3 - off2) < 0.2
    assert np.abs(resid3).max() < 0.07
    assert np.all((ratio3 > 1.0) & (ratio3 < 1.35))


@pytest.mark.validation
def test_spherical_cavity_converges_to_the_thick_shell():
    """a = 6, 8, 10, 12Δx (7 232 … 57 925 particles; ~5 min on one core): the stresses are
    those of the thick shell of a cavity a + δΔx with δ = 0.35, 0.38, 0.42, 0.36 (first
    order: the offset shrinks with Δx), to within 5.3, 2.3, 2.3, 1.0 % once δ is fitted;
    the excess over the true shell (mean of σ_r, σ_θ at 1.5, 2, 2.5a) falls, +18.8,
    +15.3, +13.3, +9.4 %, and its straight-line extrapolation to Δx → 0 is +1.6 %
    (bound: issue 12's 5 %)."""
    ns = (6, 8, 10, 12)
    runs = [_cavity(n, 3) for n in ns]
    excess = np.array([float(r[0].mean()) - 1.0 for r in runs])
    for _, off, _ in runs:
        assert 0.3 < off < 0.5
    for _, _, resid in runs[1:]:
        assert np.abs(resid).max() < 0.03
    assert np.all(np.diff(excess) < 0.0) and excess[-1] > 0.0
    _, at_zero = np.polyfit(1.0 / np.array(ns), excess, 1)
    assert abs(at_zero) < 0.05


@pytest.mark.validation
def test_cylindrical_cavity_within_5_percent_at_24_spacings():
    """The 2D twin (quarter disc, a = 24Δx, b = 4a): σ_r and σ_θ within 5 % of the free
    thick cylinder at 1.5–2.5a (measured +1.8…+4.3 % at 14 a/c_p)."""
    ratio, _, _ = _cavity(24, 2)
    assert np.allclose(ratio, 1.0, atol=0.05)


@pytest.mark.parametrize(
    "kw, word",
    [
        ({"dim": 4}, "dim"),
        ({"outer": "box"}, "outer"),
        ({"loading": "jwl"}, "loading"),
        ({"dim": 2, "full_z": True}, "full_z"),
    ],
)
def test_cavity_setup_names_bad_options(kw, word):
    with pytest.raises(ValueError, match=word):
        pressurised_sphere(**kw)


@pytest.mark.parametrize("fn, kw", [(elastic_strip, {"dim": 1}), (detonation_tube, {"dim": 4})])
def test_3d_setups_name_a_bad_dimension(fn, kw):
    args = (get_material("tnt"),) if fn is detonation_tube else ()
    with pytest.raises(ValueError, match="dim"):
        fn(*args, **kw)
