"""Compiled FEM kernels against their NumPy twins (to ~1e-12), and the shared material
point update against its twin for every strength model."""

import numpy as np
import pytest

from rockblast.fem import box_hex, box_quad
from rockblast.fem import kernels as K
from rockblast.fem.hexa import (
    hex_forces,
    hex_forces_numpy,
    hex_geometry,
    hex_kinematics,
    hex_kinematics_numpy,
)
from rockblast.fem.locate import (
    interpolate,
    interpolate_numpy,
    locate,
    locate_numpy,
    spread,
)
from rockblast.fem.mass import lumped_mass
from rockblast.fem.quad import (
    HG_NONE,
    HG_STIFFNESS,
    HG_VISCOUS,
    n_chunks,
    quad_forces,
    quad_forces_numpy,
    quad_kinematics,
    quad_kinematics_numpy,
)
from rockblast.materials.eos.linear import LinearEOS
from rockblast.materials.library import get_material
from rockblast.materials.point_update import (
    material_point_update,
    material_point_update_numpy,
)
from rockblast.materials.strength import DruckerPrager, Elastic, TensileFailure, VonMises
from rockblast.materials.strength.jh2 import JH2Params
from rockblast.materials.strength.soil_and_foam import SoilAndFoamParams
from rockblast.materials.table import (
    BURN_1MVCJ,
    BURN_BETA,
    BURN_D,
    P_MIN,
    RHO0,
    MaterialTable,
    SolverMaterial,
)
from test_fem_verification import distorted

RNG = np.random.default_rng(42)


def _mesh(kind):
    if kind == "quad":
        return distorted(box_quad((0, 0), (1, 0.7), (6, 5)), 0.04, seed=2)
    return distorted(box_hex((0, 0, 0), (1, 0.7, 0.6), (4, 3, 3)), 0.04, seed=2)


def close(a, b, rel=1e-12, scale=1e-300):
    """|a − b| ≤ rel·max(|b|, scale) elementwise-max (scale: the size below which values
    count as zero, e.g. 1 MPa for stresses)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    if b.size:
        np.testing.assert_allclose(a, b, rtol=0, atol=rel * max(np.abs(b).max(), scale))


KINDS = [("quad", False), ("quad", True), ("hex", False)]


@pytest.mark.parametrize(("kind", "axi"), KINDS)
def test_kinematics_match_twin(kind, axi):
    m = _mesh(kind)
    v = RNG.normal(size=m.x.shape)
    ne = m.nelem
    out = [np.zeros((ne, 6)), np.zeros((ne, 3)), np.zeros(ne), np.zeros(ne), np.zeros(ne)]
    kern = quad_kinematics if kind == "quad" else hex_kinematics
    twin = quad_kinematics_numpy if kind == "quad" else hex_kinematics_numpy
    kern(m.x + 0.1, v, m.conn, 1e-3, *out, n_chunks(ne), axi)
    # the twin's last output (b at xⁿ⁺¹) is the force pass's business
    for a, b in zip(out, twin(m.x + 0.1, v, m.conn, 1e-3, axi)[:5], strict=True):
        close(a, b)


@pytest.mark.parametrize(("kind", "axi"), KINDS)
@pytest.mark.parametrize("mode", [HG_NONE, HG_VISCOUS, HG_STIFFNESS])
def test_forces_match_twin(kind, axi, mode):
    m = _mesh(kind)
    m.x += 0.1  # off the axis for the axisymmetric case
    ne, nen, d = m.nelem, m.conn.shape[1], m.dim
    v = RNG.normal(size=m.x.shape)
    kin = quad_kinematics_numpy if kind == "quad" else hex_kinematics_numpy
    _r, _s, vol, _vm, _lm, bmat = kin(m.x, v, m.conn, 0.0, axi)
    sig = RNG.normal(size=(ne, 6)) * 1e6
    rho = 2000 + RNG.uniform(size=ne) * 100
    cp = 3000 + RNG.uniform(size=ne) * 100
    alive = RNG.uniform(size=ne) > 0.1
    nmode = 1 if d == 2 else 4
    q0 = RNG.normal(size=(ne, d, nmode)) * 1e3
    e0 = RNG.uniform(size=ne)
    q1, e1, fe, bb = q0.copy(), e0.copy(), np.zeros((ne, nen, d)), np.zeros(ne)
    kern = quad_forces if kind == "quad" else hex_forces
    twin = quad_forces_numpy if kind == "quad" else hex_forces_numpy
    kern(
        m.x,
        v,
        m.conn,
        sig,
        vol,
        rho,
        cp,
        alive,
        mode,
        0.07,
        1e-4,
        q1,
        e1,
        fe,
        bb,
        n_chunks(ne),
        axi,
    )
    # b at xⁿ⁺¹, recomputed by the compiled pass, against the kinematics twin's
    close(bb[alive], np.einsum("eai,eai->e", bmat, bmat)[alive])
    fe_t, q_t, e_t = twin(
        m.x, v, m.conn, sig, vol, bmat, rho, cp, alive, mode, 0.07, 1e-4, q0, e0, axi
    )
    close(fe, fe_t)
    close(q1, q_t)
    close(e1, e_t)


@pytest.mark.parametrize("kind", ["quad", "hex"])
def test_gather_stable_dt_bulk_viscosity_match_twins(kind):
    m = _mesh(kind)
    ne, nen, d = m.nelem, m.conn.shape[1], m.dim
    fe = RNG.normal(size=(ne, nen, d))
    ptr, order = K.node_slots_numpy(m.conn)
    got = np.empty(m.conn.size, np.int32)
    K.node_slots(m.conn, ptr, got)
    np.testing.assert_array_equal(got, order)
    force = np.zeros((m.nnode, d))
    K.gather(fe.reshape(-1, d), ptr, order, force)
    close(force, K.gather_numpy(fe, m.conn, m.nnode))
    kin = quad_kinematics_numpy if kind == "quad" else hex_kinematics_numpy
    rate, _s, _v, _vm, _lm, bmat = kin(m.x, RNG.normal(size=m.x.shape), m.conn, 0.0)
    cp, c = 3000 + RNG.uniform(size=ne) * 500, 2000 + RNG.uniform(size=ne) * 500
    alive = np.ones(ne, bool)
    alive[::3] = False
    bb = np.einsum("eai,eai->e", bmat, bmat)
    got = K.stable_dt(d, bb, rate, cp, c, alive, 1.5, 0.06, n_chunks(ne))
    assert got == pytest.approx(
        K.stable_dt_numpy(d, bmat, rate, cp, c, alive, 1.5, 0.06), rel=1e-13
    )
    trd = RNG.normal(size=50)
    want = K.bulk_viscosity_numpy(2000.0, 0.1, 3000.0, trd, 1.5, 0.06)
    close([K.bulk_viscosity(2000.0, 0.1, 3000.0, t, 1.5, 0.06) for t in trd], want)


def test_hex_closed_form_gradients_are_the_volume_derivative():
    """FB's closed form b = ∂V/∂x/V (the compiled geometry the force pass calls) against a
    finite difference of the exact volume, and against the twin."""
    m = _mesh("hex")
    rate, _s, vol, _vm, _lm, bmat = hex_kinematics_numpy(m.x, np.zeros_like(m.x), m.conn, 0.0)
    got = np.zeros((m.nelem, 8, 3))
    for el in range(m.nelem):
        assert hex_geometry(np.ascontiguousarray(m.x[m.conn[el]]), got[el]) == pytest.approx(
            vol[el], rel=1e-13
        )
    e, a, i, h = 5, 3, 2, 1e-6
    xp, xm = m.x.copy(), m.x.copy()
    xp[m.conn[e, a], i] += h
    xm[m.conn[e, a], i] -= h
    vp = hex_kinematics_numpy(xp, np.zeros_like(m.x), m.conn, 0.0)[2][e]
    vm = hex_kinematics_numpy(xm, np.zeros_like(m.x), m.conn, 0.0)[2][e]
    assert got[e, a, i] * vol[e] == pytest.approx((vp - vm) / (2 * h), rel=1e-7)
    close(got, bmat)


@pytest.mark.parametrize("kind", ["quad", "hex"])
def test_lumped_mass_sums_to_element_mass(kind):
    m = _mesh(kind)
    rho0 = 1000 + RNG.uniform(size=m.nelem) * 500
    vol = (quad_kinematics_numpy if kind == "quad" else hex_kinematics_numpy)(
        m.x, np.zeros_like(m.x), m.conn, 0.0
    )[2]
    mass = lumped_mass(m.x, m.conn, rho0)
    assert mass.sum() == pytest.approx(np.sum(rho0 * vol), rel=1e-13)
    assert np.all(mass > 0)


@pytest.mark.parametrize("kind", ["quad", "hex"])
def test_locate_and_interpolate_match_twins(kind):
    m = _mesh(kind)
    rng = np.random.default_rng(7)
    lo, hi = m.x.min(axis=0), m.x.max(axis=0)
    pts = lo + rng.uniform(-0.05, 1.05, size=(60, m.dim)) * (hi - lo)
    elem, xi = locate(m.x, m.conn, pts)
    elem_t, xi_t = locate_numpy(m.x, m.conn, pts)
    inside = elem >= 0
    np.testing.assert_array_equal(inside, elem_t >= 0)
    assert inside.sum() > 20 and (~inside).sum() > 0
    same = elem == elem_t
    close(xi[same & inside], xi_t[same & inside], rel=1e-10)
    # a point on an edge shared by two elements may be given either of them
    assert np.abs(xi[inside]).max() <= 1.0 + 1e-9 and np.abs(xi_t[inside]).max() <= 1.0 + 1e-9
    # interpolating the coordinates returns the points (the map is isoparametric)
    got = interpolate(m.conn, elem[inside], xi[inside], m.x)
    close(got, pts[inside], rel=1e-11)
    vals = rng.normal(size=(m.nnode, 3))
    close(
        interpolate(m.conn, elem[inside], xi[inside], vals),
        interpolate_numpy(m.conn, elem[inside], xi[inside], vals),
    )
    # spread is interpolate's transpose: <spread(F), u> = <F, interpolate(u)>, totals kept
    F = rng.normal(size=(int(inside.sum()), 3))
    nodal = spread(m.conn, elem[inside], xi[inside], F, m.nnode)
    close(nodal.sum(axis=0), F.sum(axis=0))
    assert np.sum(nodal * vals) == pytest.approx(
        np.sum(F * interpolate(m.conn, elem[inside], xi[inside], vals)), rel=1e-12
    )


def _table_models():
    jh = JH2Params(
        density=2650.0,
        shear_modulus=30e9,
        a=0.9,
        n=0.6,
        tensile_strength=10e6,
        hel=5e9,
        p_hel=2e9,
        k1=50e9,
        b=0.3,
        m=0.6,
        c=0.005,
        d1=0.005,
        d2=0.7,
    )
    eos = LinearEOS(rho0=2650.0, K=40e9)
    models = [
        Elastic(shear_modulus=10e9),
        VonMises(shear_modulus=10e9, yield_stress=50e6, hardening_modulus=1e9),
        DruckerPrager(shear_modulus=10e9, friction_angle_deg=30.0, cohesion=10e6),
        SoilAndFoamParams(G=10e9, K_unload=20e9, a0=1e14, a1=1e6, a2=0.3, p_cut=-1e6),
    ]
    mats = [
        get_material("el_aljibe_rock"),
        get_material("el_aljibe_emulsion"),
        SolverMaterial("jh2", LinearEOS(rho0=2650.0, K=50e9), jh),
        SolverMaterial(
            "tensile", eos, Elastic(shear_modulus=10e9), failure=TensileFailure(10e6, 1e-3)
        ),
    ]
    mats += [SolverMaterial(f"m{k}", eos, model) for k, model in enumerate(models)]
    return MaterialTable(mats)


@pytest.mark.parametrize("row", range(8))
def test_material_point_update_matches_twin(row):
    """Random strain paths through every strength model (RHT, JWL with burn, JH-2,
    elastic, von Mises, Drucker–Prager, soil and foam): compiled and NumPy agree, to 1e-12
    except RHT, whose own twin agrees to ~1e-9 per step (tests/test_rht.py)."""
    t = _table_models()
    m = row % t.nmat
    tol = 1e-8 if m == 0 else 1e-12
    rng = np.random.default_rng(row)
    S = np.zeros(6)
    sv = np.zeros(max(t.nsv, 1))
    rho0 = t.props[m, RHO0]
    rho, e, p, eps_p, dmg, burn = rho0, 0.0, 0.0, 0.0, 0.0, 0.0
    pr = t.props[m]
    for step in range(40):
        rate = rng.normal(size=6) * 20.0 * (1 if step < 20 else -1)
        spin = rng.normal(size=3) * 5.0
        dt = 1e-5
        rho_new = rho * np.exp(-dt * rate[:3].sum())
        args = (dt, (step + 1) * dt, rate, spin, rho_new, 0.5 * (rho + rho_new), 1e3)
        tail = (
            e,
            p,
            eps_p,
            dmg,
            burn,
            0.0,
            0.01,
            t.eos_id[m],
            t.eos_par[m],
            t.strength_id[m],
            t.strength_par[m],
            t.failure_id[m],
            t.failure_par[m],
            pr[P_MIN],
            pr[BURN_BETA],
            pr[BURN_D],
            pr[BURN_1MVCJ],
            pr[RHO0],
        )
        S1, sv1 = S.copy(), sv.copy()
        got = material_point_update(*args, S1, sv1, *tail)
        sv2 = sv.copy()
        want = material_point_update_numpy(*args, S.copy(), sv2, *tail)
        close(S1, want[0], rel=tol, scale=1e6)
        close(sv1, sv2, rel=tol, scale=1e-3)
        for g, w in zip(got, want[1:], strict=True):
            assert g == pytest.approx(w, rel=tol, abs=1e-9)
        e, p, _c, burn, dmg, dep, _w = got
        eps_p += dep
        S, sv, rho = S1, sv1, rho_new
        if dmg >= 1.0:  # a failed point carries nothing more to compare
            break


def test_nodal_and_element_passes_match_twins():
    """kick_drift, kick, p_wave_speed, bad_elements and the constitutive element loop
    (Drucker–Prager and elastic elements under random rates from random states, with bulk
    viscosity) against their twins; the RHT point update has its own twin test above
    (its twin approximates the damage integral, so random, inconsistent RHT states are
    not a fair comparison)."""
    rng = np.random.default_rng(11)
    n = 50
    x, v, acc = rng.normal(size=(3, n, 2))
    fixed = rng.uniform(size=(n, 2)) < 0.2
    vf = rng.normal(size=(n, 2))
    xt, vt = K.kick_drift_numpy(1e-3, x, v, acc, fixed, vf)
    K.kick_drift(1e-3, x, v, acc, fixed, vf)
    close(x, xt)
    close(v, vt)
    vt = K.kick_numpy(1e-3, v, acc, fixed, vf)
    K.kick(1e-3, v, acc, fixed, vf)
    close(v, vt)
    t = MaterialTable(
        [
            SolverMaterial(
                "dp",
                LinearEOS(rho0=2600.0, K=30e9),
                DruckerPrager(shear_modulus=10e9, friction_angle_deg=30.0, cohesion=1e6),
            ),
            SolverMaterial("lin", LinearEOS(rho0=2000.0, K=1e9), Elastic(shear_modulus=1e9)),
        ]
    )
    ne = 30
    mat = rng.integers(0, 2, ne).astype(np.int32)
    rho = t.props[mat, RHO0] * (1 + 1e-3 * rng.normal(size=ne))
    c = 3000 + rng.uniform(size=ne) * 100
    dmg = rng.uniform(size=ne) * 0.5
    cp = np.zeros(ne)
    K.p_wave_speed(rho, c, dmg, mat, t.props, cp)
    close(cp, K.p_wave_speed_numpy(rho, c, dmg, mat, t.props))
    state = {
        "rho": rho,
        "e": np.zeros(ne),
        "S": rng.normal(size=(ne, 6)) * 1e6,
        "p": rng.normal(size=ne) * 1e6,
        "q": np.abs(rng.normal(size=ne)) * 1e5,
        "c": c,
        "eps_p": np.zeros(ne),
        "sv": np.zeros((ne, t.nsv)),
        "damage": dmg,
        "burn": np.zeros(ne),
        "t_light": np.full(ne, np.inf),
        "length": np.full(ne, 0.1),
        "w_plastic": np.zeros(ne),
    }
    rate = rng.normal(size=(ne, 6)) * 50.0
    spin = rng.normal(size=(ne, 3)) * 10.0
    vol_mid = np.full(ne, 0.01)
    vol_new = vol_mid * (1 + 1e-5 * rate[:, :3].sum(axis=1))
    emass = rho * vol_mid
    lmid = np.full(ne, 0.1)
    alive = rng.uniform(size=ne) > 0.1
    want, sig_t = K.constitutive_numpy(
        lmid, 1e-5, 1e-5, rate, spin, vol_new, vol_mid, emass, state, mat, alive, t, 1.5, 0.06
    )
    got = {k: np.array(v, copy=True) for k, v in state.items()}
    sig = np.zeros((ne, 6))
    K.constitutive(
        lmid,
        1e-5,
        1e-5,
        rate,
        spin,
        vol_new,
        vol_mid,
        emass,
        got["rho"],
        got["e"],
        got["S"],
        got["p"],
        got["q"],
        got["c"],
        got["eps_p"],
        got["sv"],
        got["damage"],
        got["burn"],
        got["t_light"],
        got["length"],
        mat,
        alive,
        t.eos_id,
        t.eos_par,
        t.strength_id,
        t.strength_par,
        t.failure_id,
        t.failure_par,
        t.props,
        1.5,
        0.06,
        got["w_plastic"],
        sig,
    )
    for k in ("rho", "e", "S", "p", "q", "c", "eps_p", "sv", "damage", "w_plastic"):
        close(got[k], want[k], rel=1e-12, scale=1e-3)
    close(sig[alive], sig_t[alive], rel=1e-12, scale=1e6)
    assert np.any(got["eps_p"] > 0)  # some elements yielded
    bad_v = rng.normal(size=(20, 2))
    bad_v[3, 1] = np.nan
    m = box_quad((0, 0), (1, 1), (4, 4))
    vol = np.ones(m.nelem)
    vol[5] = -1.0
    args = (
        m.x[:20].repeat(2, axis=0)[: m.nnode],
        np.resize(bad_v, (m.nnode, 2)),
        m.conn,
        vol,
        np.ones(m.nelem),
        np.zeros(m.nelem),
        np.zeros(m.nelem),
        np.zeros((m.nelem, 6)),
        np.ones(m.nelem, bool),
    )
    code = K.bad_elements(*args)
    np.testing.assert_array_equal(code, K.bad_elements_numpy(*args))
    assert set(np.unique(code)) == {0, 1, 2}
