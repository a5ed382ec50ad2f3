"""The 3D sphere DEM (rockblast.dem.sphere_*) against closed forms and its NumPy twins:
normal impacts (linear spring–dashpot contact time and restitution), oblique impacts
(Coulomb impulse theory when sliding, Walton's elastic sticking impact), energy books of
a settling assembly, momentum of a free collision, thread independence, bad input
(docs/dem.md, "Spheres (3D)")."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from rockblast.dem import ContactParams
from rockblast.dem import contact as law2d
from rockblast.dem import sphere_kernels as nb
from rockblast.dem import sphere_reference as ref
from rockblast.dem.contact import contact_time, damping_from_restitution
from rockblast.dem.sphere_contact import project_history, tangential_force3
from rockblast.dem.sphere_state import SphereState, spheres
from rockblast.dem.sphere_system import SphereSystem
from rockblast.dem.sphere_walls import Planes, box, floor
from rockblast.dem.state import pair_table
from rockblast.errors import InputError

RHO, R = 2700.0, 0.05
NOG = (0.0, 0.0, 0.0)


def _through_contact(system, touching):
    """Step until the first contact has opened again; returns its number of steps."""
    dt, n = system.stable_dt(), 0
    while True:
        system.step(dt)
        if touching(system):
            n += 1
        elif n:
            return n


# ------------------------------------------------------------------ normal impact
@pytest.mark.parametrize("wall", [False, True])
@pytest.mark.parametrize("e", [0.3, 0.7, 1.0])
def test_normal_impact_lasts_the_spring_dashpot_time_and_rebounds_with_e(e, wall):
    """Two spheres head on (m* = m/2) or one on the floor (m* = m), no gravity: the contact
    lasts t_c = π/√(k/m* − (c/2m*)²) and the normal speed ratio is e (Luding 2008, the
    closed form of rockblast.dem.contact); dt = t_c0/100, so the measured duration is good
    to a step (≤ 1 %)."""
    kn = 1e6
    p = ContactParams(kn=kn, restitution=e)
    if wall:
        st = spheres([[0.0, 0.0, R + 1e-4]], R, RHO, v=[[0.0, 0.0, -1.0]])
        s = SphereSystem(st, p, floor(), gravity=NOG, dt_fraction=0.01)
        m_eff, touching = st.mass[0], lambda s: s.plane_keys.size > 0
    else:
        st = spheres([[-R - 1e-4, 0, 0], [R + 1e-4, 0, 0]], R, RHO, v=[[0.5, 0, 0], [-0.5, 0, 0]])
        s = SphereSystem(st, p, gravity=NOG, dt_fraction=0.01)
        m_eff, touching = 0.5 * st.mass[0], lambda s: s.pairs.size > 0
    steps = _through_contact(s, touching)
    t_c = contact_time(m_eff, kn, damping_from_restitution(e, m_eff, kn))
    assert steps * s.stable_dt() == pytest.approx(t_c, rel=0.015)
    v_out = st.v[0, 2] if wall else st.v[1, 0] - st.v[0, 0]
    assert v_out == pytest.approx(e, rel=0.015)
    np.testing.assert_allclose(st.w, 0.0, atol=1e-12)  # a central impact does not spin


# ------------------------------------------------------------------ oblique impact
def _oblique(p, vt, vn=1.0):
    st = spheres([[0.0, 0.0, R + 1e-5]], R, RHO, v=[[vt, 0.0, -vn]])
    s = SphereSystem(st, p, floor(), gravity=NOG, dt_fraction=0.01)
    _through_contact(s, lambda s: s.plane_keys.size > 0)
    return st.v[0], st.w[0], s


def _positive_impulse(e):
    """∫ max(f_n, 0) dt / (m v_n) of a linear spring–dashpot contact (the Coulomb limit
    uses max(f_n, 0), rockblast.dem.contact): with δ = (v/ω) e^{−ηt} sin ωt the force
    m(ω₀²δ + 2ηδ̇) turns attractive at tan ωt* = −2ηω/(ω₀² − 2η²), and the impulse up to
    then is m(v − δ̇(t*)); in units ω = 1, η = −ln e/π."""
    q = -math.log(e) / math.pi
    ts = math.pi - math.atan2(2 * q, 1 + q * q - 2 * q * q)
    return 1.0 - math.exp(-q * ts) * (math.cos(ts) - q * math.sin(ts))


@pytest.mark.parametrize(("mu", "e"), [(0.1, 0.5), (0.3, 0.8), (0.2, 0.3)])
def test_oblique_impact_in_gross_sliding_follows_coulomb_impulse_theory(mu, e):
    """v_t = 3 v_n ≫ (7/2) μ (1 + e) v_n: the sphere slides through the whole contact, so
    Δv_t = μ J_n/m and Δω = (5/2) Δv_t/r (a solid sphere, I = 2/5 mr²). Here J_n/m is the
    positive part of the normal impulse (:func:`_positive_impulse`: (1 + e) v_n but for the
    brief attraction at the end of a damped contact, +0.4 % to +7 % for e = 0.8 to 0.3);
    stiff (δ/r ≈ 0.2 %) so that the lever arm r − δ is r to 0.2 %."""
    vt = 3.0
    v, w, s = _oblique(ContactParams(kn=1e8, restitution=e, friction=mu), vt)
    dv = vt - v[0]
    assert dv == pytest.approx(mu * _positive_impulse(e), rel=0.005)
    assert dv == pytest.approx(mu * (1 + e), rel=0.08)  # the plain impulse theory
    assert w[1] * R == pytest.approx(2.5 * dv, rel=0.005)
    assert v[0] - w[1] * R > 0.0  # still sliding at the end: the gross-sliding regime
    assert v[2] == pytest.approx(e, rel=0.01)
    assert s.energies()["friction"] > 0.0


@pytest.mark.parametrize("vt", [0.5, 1.0])
def test_oblique_impact_in_the_sticking_regime_reverses_the_contact_slip(vt):
    """Rolling regime: μ large, e = 1, no tangential dashpot and k_t/k_n = 2/7, so the
    tangential spring (effective mass 2m/7 for a solid sphere) swings with the normal
    spring's period and the contact ends after half a swing: the contact point's slip
    velocity reverses, β = 1 (Walton 1993, "Numerical simulation of inclined chute flows
    of monodisperse, inelastic, frictional spheres", Mech. Mater. 16:239–247). With
    Δv_c = (7/2) J_t/m that gives v_t' = 3/7 v_t and ω' r = 10/7 v_t, against the rigid
    rolling end 5/7 v_t of β = 0; the energy is kept (no slip, no dashpot)."""
    p = ContactParams(kn=1e8, restitution=1.0, friction=1.0, kt_ratio=2 / 7, ct_ratio=0.0)
    v, w, s = _oblique(p, vt)
    assert v[0] == pytest.approx(3 / 7 * vt, rel=0.015)
    assert w[1] * R == pytest.approx(10 / 7 * vt, rel=0.015)
    e = s.energies()
    ke0 = 0.5 * s.state.mass[0] * (vt**2 + 1.0)
    assert e["friction"] < 1e-3 * ke0
    assert e["total"] == pytest.approx(ke0, rel=2e-3)


@pytest.mark.parametrize(("theta", "mu"), [(20.0, 0.5), (40.0, 0.1)])
def test_sphere_on_a_skew_incline_rolls_or_slides_with_the_rigid_body_acceleration(theta, mu):
    """A sphere released on a plane tilted by θ towards (1, 1, 0) (a normal off the axes):
    for tan θ < (7/2) μ it rolls without slipping, a = (5/7) g sin θ, α r = a; beyond it
    slides, a = g (sin θ − μ cos θ), α r = (5/2) μ g cos θ (rigid-body dynamics of a
    solid sphere; any mechanics text); the books keep the start's energy."""
    g, kn = 9.81, 1e6
    th = math.radians(theta)
    h, z = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0), np.array([0.0, 0.0, 1.0])
    n, down = math.cos(th) * z + math.sin(th) * h, math.cos(th) * h - math.sin(th) * z
    st = spheres([[0.0, 0.0, 0.0]], R, RHO)
    st.x[0] = (R - st.mass[0] * g * math.cos(th) / kn) * n  # at rest on its overlap
    s = SphereSystem(
        st, ContactParams(kn=kn, restitution=0.5, friction=mu), Planes([[0, 0, 0]], [n])
    )
    e0, dt, axis = s.energies()["total"], s.stable_dt(), np.cross(n, down)
    t, u, om = [], [], []
    while s.time < 0.5:
        s.step(dt)
        t.append(s.time)
        u.append(st.v[0] @ down)
        om.append(st.w[0] @ axis)
    t, u, om = np.array(t), np.array(u), np.array(om)
    late = t > 0.05
    a, alpha = (np.polyfit(t[late], y[late], 1)[0] for y in (u, om))
    if math.tan(th) < 3.5 * mu:
        assert a == pytest.approx(5 / 7 * g * math.sin(th), rel=0.005)
        assert alpha * R == pytest.approx(a, rel=0.005)
        assert s.energies()["friction"] < 1e-6 * e0  # no slip
    else:
        assert a == pytest.approx(g * (math.sin(th) - mu * math.cos(th)), rel=0.005)
        assert alpha * R == pytest.approx(2.5 * mu * g * math.cos(th), rel=0.005)
    assert s.energies()["total"] == pytest.approx(e0, rel=1e-3)


def test_sphere_rolling_off_a_fixed_dome_leaves_it_at_cos_10_17():
    """A sphere rolling without slipping from the top of a fixed sphere (μ = 5) leaves it
    where the normal force vanishes: energy m g (R + r)(1 − cos θ) = ½ m v² (1 + 2/5) and
    m v²/(R + r) = m g cos θ give cos θ = 10/17, θ = 53.97° (frictionless sliding: 2/3,
    48.19°). The contact normal turns by 51° while the contact sticks, so the tangential
    spring must follow it (without the projection onto the tangent plane: 56.9°)."""
    big, g, kn = 1.0, 9.81, 1e5
    th = math.radians(3.0)
    st = spheres([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [big, R], RHO, fixed=[True, False])
    d = big + R - st.mass[1] * g * math.cos(th) / kn
    st.x[1] = (d * math.sin(th), 0.0, d * math.cos(th))
    s = SphereSystem(st, ContactParams(kn=kn, restitution=0.5, friction=5.0))
    e0, dt = s.energies()["total"], s.stable_dt()
    while s.pairs.size:
        s.step(dt)
    leave = math.degrees(math.atan2(st.x[1, 0], st.x[1, 2]))
    assert leave == pytest.approx(math.degrees(math.acos(10 / 17)), abs=0.5)
    assert s.energies()["total"] == pytest.approx(e0, rel=1e-3)


def test_rolling_sphere_decelerates_at_five_sevenths_mu_r_g_and_stops():
    """A sphere rolling on the floor against a rolling moment at its limit μ_r R* f_n (Ai
    et al. 2011 model C; R* = r on a wall, f_n = mg): m a = F, I α = −F r − μ_r r m g and
    a = α r give a = −μ_r g/(1 + I/(m r²)) = −(5/7) μ_r g for a solid sphere; it stops at
    v₀/a and stays, rocking on the elastic moment (below 1 % of v₀ after 0.1 s); the
    books keep the start's energy."""
    mur, kn, g = 0.1, 1e5, 9.81
    st = spheres([[0.0, 0.0, 0.0]], R, RHO, v=[[1.0, 0.0, 0.0]], w=[[0.0, 1.0 / R, 0.0]])
    st.x[0, 2] = R - st.mass[0] * g / kn  # at rest on its overlap
    s = SphereSystem(st, ContactParams(kn=kn, restitution=0.5, friction=0.5, rolling=mur), floor())
    e0, dt = s.energies()["total"], s.stable_dt()
    a = 5 / 7 * mur * g
    t_stop = 1.0 / a
    t, u = [], []
    while s.time < t_stop + 0.3:
        s.step(dt)
        t.append(s.time)
        u.append(st.v[0, 0])
    t, u = np.array(t), np.array(u)
    rolling = (t > 0.05) & (u > 0.2) & (t < t_stop - 0.05)
    assert -np.polyfit(t[rolling], u[rolling], 1)[0] == pytest.approx(a, rel=0.01)
    assert np.all(np.abs(u[t > t_stop + 0.1]) < 0.01)  # rocking on the elastic moment
    assert s.energies()["total"] == pytest.approx(e0, rel=1e-3)
    assert s.energies()["friction"] > 0.9 * 0.5 * st.mass[0] * 1.4  # the rolling work


# ------------------------------------------------------------------ books, momentum
def _cloud(seed, n_side=4, spacing=0.1, spin=5.0):
    rng = np.random.default_rng(seed)
    idx = np.stack(np.meshgrid(*[np.arange(n_side)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = idx * spacing + 0.06 + rng.uniform(-0.005, 0.005, idx.shape)
    r = rng.uniform(0.035, 0.045, len(x))
    return spheres(x, r, RHO, v=rng.normal(0.0, 0.5, x.shape), w=rng.normal(0.0, spin, x.shape))


@pytest.mark.parametrize("rolling", [0.0, 0.1])
def test_energy_books_of_an_assembly_settling_in_a_box_close(rolling):
    """64 spheres dropped spinning into a box (floor and four sides), e = 0.5, μ = 0.5,
    rolling resistance μ_r = 0 or 0.1, 1.5 s: kinetic + potential + springs + dashpot work
    + friction and rolling work stays at its start within 1 % of the energy dissipated
    (measured 0.23 % and 0.21 % at dt = t_c/25), and the heap has come to rest."""
    st = _cloud(0)
    p = ContactParams(kn=1e5, restitution=0.5, friction=0.5, rolling=rolling)
    s = SphereSystem(st, p, box([0, 0, 0], [0.42, 0.42, 2.0]))
    dt = s.stable_dt()
    e0, worst = s.energies()["total"], 0.0
    for k in range(int(1.5 / dt)):
        s.step(dt)
        if k % 10 == 0:
            worst = max(worst, abs(s.energies()["total"] - e0))
    e = s.energies()
    lost = e["damping"] + e["friction"]
    assert e["friction"] > 0.2 * lost and e["damping"] > 0.2 * lost
    assert worst < 0.01 * lost
    assert e["kinetic"] < 1e-3 * lost
    assert s.pairs.size > 60 and s.plane_keys.size >= 16  # a heap on the floor


def test_free_collision_conserves_linear_and_angular_momentum_to_round_off():
    """27 spheres flying into each other without gravity or walls, friction, rolling
    resistance and dashpots on: Σ m v and Σ (x × m v + I ω) keep their values to round-off
    (the pair's forces are equal and opposite and act at one point, the rolling moments
    ±M; rockblast.dem.sphere_kernels)."""
    st = _cloud(1, n_side=3, spacing=0.085, spin=20.0)
    st.v[:] -= (st.x - st.x.mean(axis=0)) * 5.0  # converging
    p = ContactParams(kn=1e5, restitution=0.5, friction=0.4, rolling=0.1)
    s = SphereSystem(st, p, gravity=NOG)
    p0, l0 = s.momentum(), s.angular_momentum()
    scale_p = np.sum(st.mass * np.linalg.norm(st.v, axis=1))
    scale_l = np.sum(st.mass * np.linalg.norm(np.cross(st.x, st.v), axis=1))
    opened, dt = 0, s.stable_dt()
    for _ in range(1500):
        old = s.pairs
        s.step(dt)
        opened += np.setdiff1d(old, s.pairs).size
    assert opened > 20 and s.energies()["friction"] > 0
    np.testing.assert_allclose(s.momentum(), p0, rtol=0, atol=1e-13 * scale_p)
    np.testing.assert_allclose(s.angular_momentum(), l0, rtol=0, atol=1e-13 * scale_l)


# ------------------------------------------------------------------ laws and twins
def test_tangential_law_in_one_plane_is_the_2d_law_and_projection_keeps_length():
    """ξ along a fixed tangent t, v_t along t: the 3D law gives the 2D scalar law's force,
    spring, work and dashpot part (rockblast.dem.contact), sticking and sliding; the
    projection into a new tangent plane is ⟂ n and keeps |ξ|."""
    rng = np.random.default_rng(2)
    k = 400
    xi, vt = rng.normal(0, 1e-3, k), rng.normal(0, 1.0, k)
    fn, dt = rng.uniform(-10, 1e3, k), 1e-4
    kt, ct, mu = 1e5, 20.0, 0.4
    t = np.array([0.6, -0.8, 0.0])
    ft2, xi2, w2, d2 = law2d.tangential_force(xi, vt, dt, kt, ct, mu, fn)
    out = tangential_force3(
        *(xi[None] * t[:, None]), *(vt * dt * t[:, None]), *(vt * t[:, None]), kt, ct, mu, fn
    )
    assert 50 < np.sum(np.abs(ft2) < mu * np.maximum(fn, 0) * (1 - 1e-9)) < k - 50  # both
    np.testing.assert_allclose(np.stack(out[:3]), ft2 * t[:, None], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.stack(out[3:6]), xi2 * t[:, None], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(out[6], w2, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(out[7] * vt, d2, rtol=1e-12, atol=1e-15)
    h, n = rng.normal(size=(3, k)), rng.normal(size=(3, k))
    n /= np.linalg.norm(n, axis=0)
    p = np.stack(project_history(*h, *n))
    np.testing.assert_allclose(np.sum(p * n, axis=0), 0.0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(p, axis=0), np.linalg.norm(h, axis=0), rtol=1e-13)


def _agree(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10 * (1 + np.abs(b).max()))


def test_search_and_contact_forces_agree_with_the_numpy_twins():
    """300 random spheres (some fixed, some not rotating, some inactive, two contact groups
    with rolling resistance), half of the contacts with an old spring and rolling moment
    (not in the tangent plane: the projection; some beyond their limits), drift and
    force-time velocities different: the cell search equals the brute force, the pair and
    plane forces, torques, dashpot shares, histories and energies the twins' to 1e-10."""
    rng = np.random.default_rng(3)
    n = 300
    r = rng.uniform(0.05, 0.15, n)
    x = rng.uniform(0.0, 1.5, (n, 3))
    v, w = rng.normal(0, 2, (n, 3)), rng.normal(0, 10, (n, 3))
    vh, wh = v + rng.normal(0, 0.1, (n, 3)), w + rng.normal(0, 1, (n, 3))
    m = RHO * 4 / 3 * np.pi * r**3
    inv_m, inv_i = 1.0 / m, 2.5 / (m * r**2)
    inv_m[:5], inv_i[:5] = 0.0, 0.0
    inv_i[5:10] = 0.0
    active = (rng.uniform(size=n) > 0.1).astype(np.uint8)
    hard = ContactParams(kn=1e7, restitution=0.4, friction=0.5, rolling=0.2)
    soft = ContactParams(kn=2e6, restitution=0.4, friction=0.1, kt_ratio=0.5, rolling=0.1)
    par, group, dt = pair_table([hard, soft]), np.arange(n) % 2, 1e-5
    keys = nb.find_pairs(x, r, active, nb.cell_size(r))
    np.testing.assert_array_equal(keys, ref.find_pairs(x, r, active))
    planes = box([0, 0, 0], [1.5, 1.5, 1.5])
    pk = nb.find_plane_contacts(x, r, active, planes.point, planes.normal)
    np.testing.assert_array_equal(pk, ref.find_plane_contacts(x, r, active, planes))
    assert keys.size > 200 and pk.size > 50
    body = (x, v, w, vh, wh, r, inv_m, inv_i)
    for kind, kk in (("pairs", keys), ("planes", pk)):
        old = np.sort(rng.choice(kk, kk.size // 2, replace=False))
        oh = np.hstack([rng.normal(0, 1e-3, (old.size, 3)), rng.normal(0, 50.0, (old.size, 3))])
        f, tq, fd, td = (np.zeros((n, 3)) for _ in range(4))
        en = np.zeros(2)
        out = (f, tq, fd, td, en)
        if kind == "pairs":
            hist = nb.pair_forces(*body, kk, old, oh, par, group, dt, *out)
            want = ref.pair_forces(*body, kk, old, oh, par, group, dt)
        else:
            pl = (planes.point, planes.normal)
            hist = nb.plane_forces(*body, *pl, kk, old, oh, par, group, dt, *out)
            want = ref.plane_forces(*body, planes, kk, old, oh, par, group, dt)
        for got, exp in zip((f, tq, fd, td, hist, en), want, strict=True):
            _agree(got, exp)
        assert np.abs(tq).max() > 0 and np.abs(fd).max() > 0 and en[0] != 0
        assert np.abs(hist[:, 3:]).max() > 0  # rolling moments there


@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e300])
def test_search_leaves_out_a_blown_up_sphere_and_finds_the_other_pairs(bad):
    rng = np.random.default_rng(4)
    n = 200
    r = rng.uniform(0.05, 0.1, n)
    x = rng.uniform(0.0, 1.0, (n, 3))
    x[7] = (bad, 0.5, 0.5)
    active = np.ones(n, np.uint8)
    keys = nb.find_pairs(x, r, active, nb.cell_size(r))
    with np.errstate(over="ignore", invalid="ignore"):  # the twin's distances to it
        want = ref.find_pairs(x, r, active)
    np.testing.assert_array_equal(keys, want)
    assert keys.size > 100


THREADS_SCRIPT = """
import copy, json
import numba, numpy as np
from rockblast.dem import ContactParams
from rockblast.dem.sphere_state import spheres
from rockblast.dem.sphere_system import SphereSystem
from rockblast.dem.sphere_walls import box
rng = np.random.default_rng(0)
idx = np.stack(np.meshgrid(*[np.arange(6)] * 3, indexing="ij"), -1).reshape(-1, 3)
x = idx * 0.0199 + 0.0101  # neighbours overlap a little, the bottom layer on the floor
st = spheres(x, rng.uniform(0.0099, 0.01005, len(x)), 2600.0, v=rng.normal(0, 0.05, x.shape),
             w=rng.normal(0, 5.0, x.shape))
base = SphereSystem(st, ContactParams(kn=1e4, restitution=0.5, friction=0.5, rolling=0.1),
                    box([0, 0, 0], [0.15, 0.15, 0.3]))
res = []
for nt in (1, 2):
    numba.set_num_threads(nt)
    s = copy.deepcopy(base)
    dt, opened = s.stable_dt(), 0
    for _ in range(400):
        old = s.pairs
        s.step(dt)
        opened += int(np.setdiff1d(old, s.pairs).size)
    res.append((s, opened))
a, b = res[0][0], res[1][0]
same = (all(np.array_equal(getattr(a.state, k), getattr(b.state, k)) for k in ("x", "v", "w"))
        and all(np.array_equal(getattr(a, k), getattr(b, k))
                for k in ("pairs", "pair_hist", "plane_keys", "plane_hist", "fd", "td", "acc"))
        and a.energies() == b.energies())
print(json.dumps({"same": same, "contacts": int(a.pairs.size), "opened": res[0][1]}))
"""


def test_results_do_not_depend_on_the_thread_count():
    """216 spheres stepped 400 times at 1 and 2 threads (contacts forming and opening,
    planes) end bit for bit the same (parallel rows, serial scatter in key order). In a
    process of its own with a pool of 2 threads."""
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    res = subprocess.run(
        [sys.executable, "-c", THREADS_SCRIPT], capture_output=True, text=True, timeout=300, env=env
    )
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["same"] is True, out
    assert out["contacts"] > 100 and out["opened"] > 50, out


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: spheres([[0, 0, 0]], -0.1, RHO), "r"),
        (lambda: spheres([[0, 0, 0]], 0.1, 0.0), "density"),
        (lambda: spheres([[0, 0, 0], [1, 0, 0]], [0.1, np.nan], RHO), "r"),
        (lambda: spheres([[0, 0, 0]], 0.1, RHO, v=[[0, np.inf, 0]]), "v"),
        (lambda: spheres([[0, 0, 0]], 0.1, RHO, w=[1.0, 2.0]), "w"),
        (lambda: SphereState([[0, 0]], [[0, 0, 0]], [0.1], [1.0], [1.0]), "x"),
        (lambda: spheres([[0, 0], [1, 1]], 0.1, RHO), "x"),
        (lambda: spheres(np.zeros((0, 3)), 0.1, RHO), "x"),
        (lambda: SphereState([[0, 0, 0]], [[0, 0, 0]], [0.1], [1.0], [0.0]), "inertia"),
        (lambda: spheres([[0, 0, 0]], 0.1, RHO, group=[-1]), "group"),
        (lambda: Planes([[0, 0, 0]], [[0, 0, 0]]), "planes.normal"),
        (lambda: box([0, 0, 0], [1, 0, 1]), "box"),
        (
            lambda: SphereSystem(spheres([[0, 0, 0]], 0.1, RHO, group=[1]), ContactParams(kn=1e5)),
            "group",
        ),
        (
            lambda: SphereSystem(
                spheres([[0, 0, 0]], 0.1, RHO), ContactParams(kn=1e5), dt_fraction=2.0
            ),
            "dt_fraction",
        ),
    ],
)
def test_bad_input_is_a_named_input_error(make, field):
    with pytest.raises(InputError) as err:
        make()
    assert err.value.field == field
