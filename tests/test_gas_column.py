"""The borehole gas column (sph/gas_column.py, sph/column_load.py): the finite-volume scheme
against the exact Riemann solution, the column against the uniform load, conservation, the
stemming plug, bottom priming and checkpoints."""

import math

import numpy as np
import pytest

from rockblast.materials.library import get_material
from rockblast.sph import gas_column as gc
from rockblast.sph.borehole import BoreholeLoad, explosion_isentrope_C, isentrope_pressure
from rockblast.sph.column_load import GasColumnLoad

GAMMA = 1.4
IDEAL = np.array([1.0, 0.0, 0.0, 1.0, 1.0, GAMMA - 1.0, 0.0])  # JWL with A = B = 0


# ------------------------------------------------------------ exact Riemann solution
def _exact_riemann(WL, WR, g, xi):
    """Exact solution of the ideal-gas Riemann problem at x/t = ``xi`` (Toro 2009, ch. 4:
    Newton on the pressure function, then sampling). W = (ρ, u, p)."""
    rl, ul, pl = WL
    rr, ur, pr = WR
    cl, cr = math.sqrt(g * pl / rl), math.sqrt(g * pr / rr)

    def f(p, r, pk, ck):
        if p > pk:  # shock
            a, b = 2 / ((g + 1) * r), (g - 1) / (g + 1) * pk
            q = math.sqrt(a / (p + b))
            return (p - pk) * q, q * (1 - 0.5 * (p - pk) / (b + p))
        return 2 * ck / (g - 1) * ((p / pk) ** ((g - 1) / (2 * g)) - 1), (p / pk) ** (
            -(g + 1) / (2 * g)
        ) / (r * ck)

    p = 0.5 * (pl + pr)
    for _ in range(100):
        fl, dl = f(p, rl, pl, cl)
        fr, dr = f(p, rr, pr, cr)
        step = (fl + fr + ur - ul) / (dl + dr)
        p = max(p - step, 1e-12)
        if abs(step) < 1e-14 * p:
            break
    us = 0.5 * (ul + ur) + 0.5 * (f(p, rr, pr, cr)[0] - f(p, rl, pl, cl)[0])
    out = np.empty((xi.size, 3))
    for i, s in enumerate(xi):
        if s <= us:  # left of the contact
            r, u0, pk, ck, sign = rl, ul, pl, cl, 1.0
        else:
            r, u0, pk, ck, sign = rr, ur, pr, cr, -1.0
        if p > pk:  # shock
            ss = u0 - sign * ck * math.sqrt((g + 1) / (2 * g) * p / pk + (g - 1) / (2 * g))
            rs = r * (p / pk + (g - 1) / (g + 1)) / ((g - 1) / (g + 1) * p / pk + 1)
            out[i] = (r, u0, pk) if sign * (s - ss) < 0 else (rs, us, p)
        else:  # rarefaction
            cs = ck * (p / pk) ** ((g - 1) / (2 * g))
            head, tail = u0 - sign * ck, us - sign * cs
            if sign * (s - head) < 0:
                out[i] = (r, u0, pk)
            elif sign * (s - tail) > 0:
                out[i] = (r * (p / pk) ** (1 / g), us, p)
            else:
                c = 2 / (g + 1) * (ck + sign * (g - 1) / 2 * (u0 - s))
                uu = 2 / (g + 1) * (sign * ck + (g - 1) / 2 * u0 + s)
                out[i] = (r * (c / ck) ** (2 / (g - 1)), uu, pk * (c / ck) ** (2 * g / (g - 1)))
    return out


def _sod(n, kernel, t_end=0.2):
    dz = 1.0 / n
    z = (np.arange(n) + 0.5) * dz
    left = z < 0.5
    rho = np.where(left, 1.0, 0.125)
    p = np.where(left, 1.0, 0.1)
    V = np.full(n, dz)
    m, P, E = rho * V, np.zeros(n), p / (GAMMA - 1.0) * V
    area = np.ones(n + 1)
    link = np.ones(n + 1, bool)
    link[[0, -1]] = False
    active = np.ones(n, bool)
    t = 0.0
    while t < t_end:
        h = min(gc.stable_dt(IDEAL, m, P, E, V, area, active), t_end - t)
        kernel(IDEAL, m, P, E, V, area, link, active, h)
        t += h
    return z, m / V


def test_sod_shock_tube_converges_to_the_exact_solution():
    """Sod (ρ, p) = (1, 1) | (0.125, 0.1), γ = 1.4, t = 0.2: L1 density error against the
    exact solution. A first-order scheme smears a contact as N^−½ (its L1 error falls as
    N^−½) and a shock over a fixed number of cells (N^−1), so on Sod the observed order lies
    between: measured 0.0243, 0.0166, 0.0109 at N = 100, 200, 400 (orders 0.55, 0.61). The
    smooth standing wave below shows the first order itself."""
    errs = []
    for n in (100, 200, 400):
        z, rho = _sod(n, gc.substep)
        exact = _exact_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA, (z - 0.5) / 0.2)
        errs.append(float(np.mean(np.abs(rho - exact[:, 0]))))
    print("Sod L1", errs)
    assert errs[0] < 0.05
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 0.5), orders
    # exact solution by hand: the star-state pressure of Sod is 0.30313 (Toro, Table 4.3)
    star = _exact_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA, np.array([0.5]))
    assert star[0, 2] == pytest.approx(0.30313, abs=2e-5)


def _standing_wave(n, eps=1e-4):
    """Closed tube of length 1, ideal gas ρ0 = p0 = 1: the linear standing wave
    p = p0 (1 + ε cos(πz) cos(ωt)), ω = cπ, after one period T = 2/c; returns the L1
    error of p/p0 − 1 over ε."""
    c = math.sqrt(GAMMA)
    dz = 1.0 / n
    ze = np.arange(n + 1) * dz
    cos_avg = (np.sin(np.pi * ze[1:]) - np.sin(np.pi * ze[:-1])) / (np.pi * dz)
    rho = (1.0 + eps * cos_avg) ** (1.0 / GAMMA)  # isentropic
    V = np.full(n, dz)
    m, P, E = rho * V, np.zeros(n), rho**GAMMA / (GAMMA - 1.0) * V
    area, active = np.ones(n + 1), np.ones(n, bool)
    link = np.ones(n + 1, bool)
    link[[0, -1]] = False
    t, t_end = 0.0, 2.0 / c
    while t < t_end:
        h = min(gc.stable_dt(IDEAL, m, P, E, V, area, active), t_end - t)
        gc.substep(IDEAL, m, P, E, V, area, link, active, h)
        t += h
    p = gc.primitives_numpy(IDEAL, m, P, E, V)[3]
    return float(np.mean(np.abs((p - 1.0) / eps - cos_avg)))


def test_smooth_standing_wave_converges_at_first_order():
    """A smooth solution shows the scheme's order: measured errors 0.0598, 0.0307, 0.0155
    at N = 50, 100, 200 (orders 0.96, 0.98; the Rusanov diffusion ½ s Δz damps the wave)."""
    errs = [_standing_wave(n) for n in (50, 100, 200)]
    print("standing wave L1", errs)
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 0.02
    assert np.all(orders > 0.85), orders


def test_numba_kernel_agrees_with_the_numpy_twin():
    rng = np.random.default_rng(3)
    n = 30
    par = get_material("el_aljibe_emulsion").flatten()[1]
    V = rng.uniform(0.5, 1.5, n) * 1e-3
    m = par[0] * V * rng.uniform(0.3, 1.2, n)
    P = m * rng.uniform(-300, 300, n)
    E = m * rng.uniform(1.0e6, 2.5e6, n) + 0.5 * P**2 / m
    area = rng.uniform(0.8, 1.2, n + 1) * 5e-3
    link = rng.uniform(size=n + 1) < 0.8
    link[[0, -1]] = False
    active = rng.uniform(size=n) < 0.9
    link[1:-1] &= active[:-1] & active[1:]
    a = [m.copy(), P.copy(), E.copy()]
    b = [m.copy(), P.copy(), E.copy()]
    gc.substep(par, *a, V, area, link, active, 1e-7)
    gc.substep_numpy(par, *b, V, area, link, active, 1e-7)
    for x, y, x0 in zip(a, b, (m, P, E), strict=True):
        assert not np.array_equal(x, x0)
        assert np.allclose(x, y, rtol=1e-12, atol=1e-12 * np.abs(x0).max())


# ------------------------------------------------------------ the column as a wall load
@pytest.fixture(scope="module")
def emulsion():
    m = get_material("el_aljibe_emulsion")
    return m.flatten()[1], m.burn.D


class _Slot:
    """A 2D slot of width d from depth ``top`` (the stemming's base) to ``top + L``: one
    face per side every ``s`` (x = ∓d/2, y = −depth), the stemming's base (normal +y) and
    the bottom (normal −y); lit from a bottom primer at speed D (faces of one cell share
    their cell's time when ``by_cell``)."""

    def __init__(self, d=0.1, L=2.0, s=0.1, top=1.0, D=math.inf):
        n = int(round(L / s))
        z = top + (np.arange(n) + 0.5) * s
        self.depth = np.concatenate([z, z, [top, top + L]])
        self.normal = np.array([[-1.0, 0.0]] * n + [[1.0, 0.0]] * n + [[0, 1.0], [0, -1.0]])
        self.area = np.concatenate([np.full(2 * n, s), [d, d]])
        self.x0 = np.c_[np.r_[np.full(n, -d / 2), np.full(n, d / 2), 0.0, 0.0], -self.depth]
        self.particle = np.arange(self.depth.size)
        self.hole = np.zeros(self.depth.size, np.int64)
        self.t_light = np.clip((top + L - self.depth) / D, 0.0, None)
        self.cavity_volume = np.array([d * L])
        self.charge_volume = np.array([d * L])
        self.n, self.d, self.L, self.s = n, d, L, s


def _column(wall, par, D, mu=0.5, **kw):
    return GasColumnLoad(
        wall, [(par, D)], wall.x0, wall.s, vent_area=wall.d, plug_density=1650.0,
        perimeter=2.0, friction=mu, **kw
    )  # fmt: skip


def test_closed_column_stays_uniform_and_follows_the_uniform_load(emulsion):
    """All lit at t = 0, the plug held by its friction (μK/2 · 2L_s = 0.2 m ≥ d): the
    slot's walls open uniformly to V = 3; every face carries the uniform load's p_s(V)
    (the JWL isentrope through the explosion state) within 2e−5, and the column stays
    uniform to round-off (measured 2.2e−6 against p_s)."""
    par, _ = emulsion
    wall = _Slot()
    col = _column(wall, par, math.inf)
    uni = BoreholeLoad(wall, [(par, math.inf)], wall.x0, wall.s)
    side = np.abs(wall.normal[:, 0]) > 0
    worst = 0.0
    for k in range(401):
        x = wall.x0.copy()
        x[side, 0] += wall.normal[side, 0] * wall.d * k / 400  # V from 1 to 3
        t = k * 1e-6
        col.vent(t, x)
        pc, pu = col.pressure(t, x), uni.pressure(t, x)
        assert np.ptp(pc) <= 1e-12 * pc.max()
        worst = max(worst, float(np.max(np.abs(pc / pu - 1))))
    C = explosion_isentrope_C(par)
    assert pu[0] == pytest.approx(isentrope_pressure(par, C, 3.0), rel=1e-12)
    assert col.plug[0, 0] == 0.0 and not col.ejected[0]
    print("closed column vs uniform", worst)
    assert worst < 2e-5


def _moving_run(wall, load, t_end, steps, speed=20.0, probe=None):
    """Walls opening unevenly (the deep faces faster, each from its lighting time), the
    column advanced every step; returns the independent wall work Σ p̄ A n·Δx of the face
    pressures the load returned (trapezoid over each step)."""
    side = np.abs(wall.normal[:, 0]) > 0
    rate = speed * (0.5 + (wall.depth - wall.depth.min()) / wall.L)
    x_old = wall.x0.copy()
    load.vent(0.0, x_old)
    p_old, work = load.pressure(0.0, x_old), 0.0
    for t in np.linspace(0.0, t_end, steps + 1)[1:]:
        x = wall.x0.copy()
        x[side, 0] += wall.normal[side, 0] * rate[side] * np.maximum(t - wall.t_light[side], 0)
        load.vent(t, x)
        p = load.pressure(t, x)
        work += float(
            np.sum(0.5 * (p + p_old) * wall.area * np.einsum("ij,ij->i", x - x_old, wall.normal))
        )
        if probe is not None:
            probe(t, x)
        x_old, p_old = x, p
    return work


def test_mass_and_energy_are_conserved_with_moving_walls_and_venting(emulsion):
    """Bottom priming at the emulsion's D, walls opening unevenly, a short frictionless plug
    that is blown out and the top cell venting: mass in the gas + vented = mass released to
    1e−12, gas energy + work on walls and plug + vented = energy released to 1e−12
    (measured ~1e−15: the fluxes telescope)."""
    par, D = emulsion
    wall = _Slot(L=2.0, s=0.1, top=0.3, D=D)
    load = _column(wall, par, D, mu=0.0)
    plug_work = []

    def probe(t, x):
        plug_work.append(load.plug.copy())

    face_work = _moving_run(wall, load, 1.5e-3, 600, probe=probe)
    released_m = float(np.sum(load.M[load.lit]))
    released_E = load.budget[0, 0]
    assert load.lit.all() and load.ejected[0] and load.budget[0, 2] > 0.05 * released_m
    assert np.sum(load.m) + load.budget[0, 2] == pytest.approx(released_m, rel=1e-12)
    assert abs(load.energy()[0]) < 1e-12 * released_E
    print("work: gas", load.budget[0, 1], "faces", face_work)


def test_independent_wall_work_with_the_plug_held(emulsion):
    """The plug held (default friction), no venting: the energy the gas gives up equals
    the work of the face pressures the load returned, Σ p̄ A n·Δx, within 0.5 % (measured
    0.12 %: the returned pressures include each step's flow, the gas's p̄ does not)."""
    par, D = emulsion
    wall = _Slot(L=2.0, s=0.1, top=1.0, D=D)
    load = _column(wall, par, D)
    face_work = _moving_run(wall, load, 1.5e-3, 600)
    assert not load.ejected[0] and load.budget[0, 2] == 0.0
    print("work: gas", load.budget[0, 1], "faces", face_work)
    assert face_work == pytest.approx(load.budget[0, 1], rel=5e-3)


# ------------------------------------------------------------ the stemming plug
def _plug_path(p, t_end, n, mu, k_lat, L=1.0, d=0.1, rho=1650.0):
    s = u = 0.0
    mass, dt = rho * L * d, t_end / n
    for _ in range(n):
        s, u, _ = gc.plug_step(s, u, p, dt, d, mass, 2.0, L, mu, k_lat)
    return s, mass


def test_frictionless_plug_under_constant_pressure():
    """x = pA t²/(2m) within 1 % (semi-implicit Euler: measured 0.1 % at 1000 steps)."""
    p, t, d = 5e6, 2e-3, 0.1
    s, mass = _plug_path(p, t, 1000, 0.0, 0.4)
    assert s == pytest.approx(p * d * t**2 / (2 * mass), rel=1e-2)


def test_plug_friction_slows_it_as_the_coulomb_law_says():
    """With friction F = μK(p/2)·2(L − x) the plug obeys ẍ = a0 + b x, a0 = (pd − μKpL)/m,
    b = μKp/m, so x = (a0/b)(cosh √b t − 1) (within 1 %); a plug whose friction can
    hold the pressure (μKL ≥ d) does not move."""
    p, t, d, L, mu, k = 5e6, 2e-3, 0.1, 1.0, 0.2, 0.4  # μKL = 0.08 < d
    s, mass = _plug_path(p, t, 2000, mu, k, L=L, d=d)
    a0, b = (p * d - mu * k * p * L) / mass, mu * k * p / mass
    exact = a0 / b * (math.cosh(math.sqrt(b) * t) - 1.0)
    assert s == pytest.approx(exact, rel=1e-2)
    assert s < 0.9 * p * d * t**2 / (2 * mass)  # friction does slow it
    held, _ = _plug_path(p, t, 100, 0.5, 0.4, L=L, d=d)  # μKL = 0.2 ≥ d
    assert held == 0.0


def test_plug_is_blown_out_after_its_own_length_then_the_top_vents(emulsion):
    """Rigid slot, all lit at once, a frictionless 0.3 m plug: its travel adds to the top
    cell, whose pressure falls as it moves, so it leaves later than a plug under the
    constant p0 would, L√(2ρ_s/p0) (measured 1.17 times that); once out the top cell vents
    (mass leaves) and its pressure falls below the bottom's."""
    par, _ = emulsion
    wall = _Slot(L=2.0, s=0.1, top=0.3)
    load = _column(wall, par, math.inf, mu=0.0)
    p0 = isentrope_pressure(par, explosion_isentrope_C(par), 1.0)
    t_fast = 0.3 * math.sqrt(2 * 1650.0 / p0)
    t, dt = 0.0, t_fast / 400
    while not load.ejected[0]:
        load.vent(t, wall.x0)
        t += dt
        assert t < 20 * t_fast
    assert t_fast - dt <= t <= 1.5 * t_fast
    for _ in range(100):
        t += dt
        load.vent(t, wall.x0)
    p = load.cell_pressure(wall.x0)
    assert load.budget[0, 2] > 0.0 and p[0] < p[-1] < p0


# ------------------------------------------------------------ bottom priming
def _jwl_p(par, rho, e):
    """JWL p(ρ, e) written out (Lee, Hornig & Kury 1968), independently of the library."""
    rho0, A, B, R1, R2, w = par[:6]
    V = rho0 / rho
    return (
        A * (1 - w / (R1 * V)) * np.exp(-R1 * V)
        + B * (1 - w / (R2 * V)) * np.exp(-R2 * V)
        + w * rho * e
    )


def test_bottom_priming_lights_the_column_from_the_bottom(emulsion):
    """A rigid 2 m slot primed at the bottom: at t = L/(2D) the cells the front has passed
    (depth > bottom − D t, within one cell) hold the explosion state, p = p_JWL(ρ0, E0/ρ0)
    by hand, and the rest none: the bottom faces are loaded, the top ones not, until the
    front reaches the top; then every face carries the explosion pressure."""
    par, D = emulsion
    wall = _Slot(L=2.0, s=0.1, top=1.0, D=D)
    load = _column(wall, par, D)
    p_ex = _jwl_p(par, par[0], par[6] / par[0])
    t = 0.5 * wall.L / D
    for tt in np.linspace(0.0, t, 50):
        load.vent(tt, wall.x0)
    p = load.cell_pressure(wall.x0)
    z = wall.depth[: wall.n]  # the cells' centres (one face per side per cell)
    front = wall.depth.max() - D * t
    assert np.allclose(p[z > front + wall.s], p_ex, rtol=1e-9)
    assert np.all(p[z < front - wall.s] == 0.0)
    pf = load.pressure(t + 1e-9, wall.x0)
    assert pf[np.argmax(wall.depth)] > 0.9 * p_ex and pf[np.argmin(wall.depth)] == 0.0
    for tt in np.linspace(t, 3 * t, 50):
        load.vent(tt, wall.x0)
    assert np.allclose(load.pressure(3 * t, wall.x0), p_ex, rtol=1e-9)


# ------------------------------------------------------------ restart
def _state_arrays(load):
    return {k: np.array(v) for k, v in load.get_state().items()}


def test_state_round_trips_and_a_resumed_column_is_bit_identical(emulsion):
    """get_state/set_state into a fresh load, then both run the same moving-wall steps
    (venting included): identical states, bit for bit."""
    par, D = emulsion
    wall = _Slot(L=2.0, s=0.1, top=0.3, D=D)
    a = _column(wall, par, D, mu=0.0)
    side = np.abs(wall.normal[:, 0]) > 0

    def run(load, times):
        for t in times:
            x = wall.x0.copy()
            x[side, 0] += wall.normal[side, 0] * 30.0 * np.maximum(t - wall.t_light[side], 0)
            load.vent(t, x)

    times = np.linspace(0.0, 1.5e-3, 301)
    run(a, times[:150])
    saved = _state_arrays(a)
    b = _column(wall, par, D, mu=0.0)
    b.set_state(saved)
    assert all(np.array_equal(v, _state_arrays(b)[k], equal_nan=True) for k, v in saved.items())
    run(a, times[150:])
    run(b, times[150:])
    assert a.ejected[0] and a.budget[0, 2] > 0.0
    for k, v in _state_arrays(a).items():
        assert np.array_equal(v, _state_arrays(b)[k], equal_nan=True), k


def test_column_run_in_the_solver_resumes_bit_for_bit(tmp_path):
    """The column inside the SPH solver (the pulse-cavity case, its depth along x):
    checkpoint through HDF5, run on, restore into a fresh solver: identical states."""
    from resume_check import assert_same_state, cavity_with_load, checkpoint_and_resume

    par = np.array([1000.0, 0.0, 0.0, 4.0, 1.0, 0.4, 2.5e8])

    def load(s, wall, dx):
        wall.depth = s.state.x[wall.particle, 0].copy()
        wall.t_light = wall.depth / 5000.0
        return GasColumnLoad(
            wall, [(par, 5000.0)], s.state.x[wall.particle], dx, vent_area=0.02,
            plug_density=2000.0, perimeter=2.0, friction=0.0,
        )  # fmt: skip

    s, r = checkpoint_and_resume(lambda: cavity_with_load(load), tmp_path / "c.h5")
    assert s.loads[0].lit.all() and s.loads[0].budget[0, 1] > 0.0
    assert_same_state(s, r)


# ------------------------------------------------------------ venting through damage
def test_damage_linking_a_cell_to_the_free_surface_vents_it(emulsion):
    """Two chains of damaged rock leave the slot's left wall: one from cell 5 reaching a
    free-surface particle, one from cell 15 with a gap of two spacings. Only cell 5 opens,
    and then loses gas while the plug (held by friction) keeps the top shut."""
    from types import SimpleNamespace

    par, D = emulsion
    wall = _Slot(L=2.0, s=0.1, top=1.0)
    nw = wall.depth.size
    chain_a = np.c_[-0.05 - 0.1 * np.arange(1, 11), np.full(10, -wall.depth[5])]
    chain_b = np.c_[-0.05 - 0.1 * np.r_[1, 2, 3, 5, 6], np.full(5, -wall.depth[15])]
    x = np.vstack([wall.x0, chain_a, chain_b])
    ids = np.arange(len(x))
    free = np.r_[nw + 9, len(x) - 1]  # the chains' far ends lie on the free surface
    damage = np.ones(len(x))
    state = SimpleNamespace(id=ids, x=x, damage=damage, dx0=np.full(len(x), 0.1))
    dv = {"free": free, "rock": ids, "threshold": 0.9, "every": 1e-5}
    load = _column(wall, par, math.inf, damage_vent=dv)
    for t in np.linspace(0.0, 2e-4, 41):
        load.vent(t, wall.x0, state)
    assert np.nonzero(load.open)[0].tolist() == [5]
    assert not load.ejected[0] and load.budget[0, 2] > 0.0
    p = load.cell_pressure(wall.x0)
    assert p[5] < p[15]
    # undamaged rock (below the threshold) opens nothing
    quiet = _column(wall, par, math.inf, damage_vent=dv)
    state.damage = np.full(len(x), 0.5)
    for t in np.linspace(0.0, 2e-4, 41):
        quiet.vent(t, wall.x0, state)
    assert not quiet.open.any() and quiet.budget[0, 2] == 0.0
