"""The two SPH neighbour passes of a step, each a parallel gather (no atomics).

With V_b = m_b/ρ_b, v_ab = v_a − v_b, g = ∇_a W_ab(h̄), h̄ = (h_a + h_b)/2:

``vol`` holds V = m/ρ per particle (kept by the constitutive pass, saving a division
per pair).

``kinematics`` (at the mid-step geometry x − ½dt·v with the half-step velocity v):

* velocity gradient  L_a = −Σ_b V_b v_ab ⊗ g  → strain rate D = sym L, spin Ω = skw L;
  tr D = ∇·v gives the continuity equation dρ/dt = −ρ∇·v with neighbour volumes, so ρ
  is never smoothed across material interfaces (Colagrossi & Landrini 2003,
  J. Comput. Phys. 191:448);
* Monaghan (1992, ARA&A 30:543) viscosity Π_ab = (−α c̄ μ + β μ²)/ρ̄ for v_ab·r_ab < 0,
  μ = h̄ v_ab·r_ab/(r² + 0.01h̄²): acceleration −Σ_b m_b Π_ab g and heating
  ½ Σ_b m_b Π_ab v_ab·g (α, β: pair means of the material values; c̄, ρ̄ arithmetic);
* XSPH (Monaghan 1989, J. Comput. Phys. 82:1) δv_a = ε Σ_b (m_b/ρ̄) (v_b − v_a) W_ab,
  same material only.

``stress_forces`` (at the end-of-step geometry and stress σ = S − pI):

* dv_a/dt = (1/ρ_a) Σ_b V_b [σ_a + σ_b + f_ab^n (R_a + R_b)]·g, the volume-weighted
  form (Hu & Adams 2006, J. Comput. Phys. 213:844) of the Gray, Monaghan & Swift
  (2001, CMAME 190:6641) solid momentum equation; for one material it is
  Σ m_b(σ_a/ρ_a² + σ_b/ρ_b²)·g to first order, and it stays consistent across the
  2000:1 density jumps of blasting (docs/sph.md). R is the artificial stress,
  f_ab = w(q)/w(Δp/h̄);
* the work of the artificial stress, −(1/2ρ_a) Σ_b V_b f^n v_ab·(R_a + R_b)·g, which
  goes into e so that total energy is conserved.

One-sided interfaces: for a pair of different materials whose densities differ by more
than ``one_sided`` (default 10), the pair stress is 2σ of the lighter particle and only
the lighter particle counts the pair in its velocity gradient (with weight 2V_b, like a
mirror image at a wall); the heavier particle's density and stress then respond only to
its own material's motion. With the symmetric coupling the light particle would feel the
heavy material's stiffness through its own tiny inertia (an effective wave speed
c_heavy·√(ρ_heavy/ρ_light), 45 × c_rock for air on rock), which no CFL step survives.
Momentum and energy stay exactly conserved: the pair work goes into the lighter particle.
With ``ring`` (axisymmetric, rockblast.sph.axisymmetric: σ holds the fluxes r·σ) the
one-sided pair stress is (r_a + r_b)σ of the lighter particle, its stress carried to
both rings: 2r_lightσ would leave the light side's Σ A_b (r_a + r_b)·∇W without the
heavy neighbours' radii, and a gas at uniform pressure by the wall out of equilibrium
with its hoop force (49 % of p/(ρr) measured, 52 % on the rock side; docs/sph.md).
Momentum stays exact (the pair is still symmetric); energy to O(Δr/r) at the interface
only (L keeps 2V_b).

Neighbour entries ≥ N are mirror images through symmetry planes (neighbours.py). The
dimension D is ``dimtag.ndim``, a compile-time constant, so each dimension compiles to
its own loop with the unused components removed.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from rockblast.sph.kernels import shape

AV_EPS = 0.01  # the 0.01 h² guard in Monaghan's μ
# The pair loops may contract multiply-adds and reassociate their sums (~10 % faster on the
# 200k-particle plate). Results differ from strict IEEE order by round-off only (the NumPy
# reference test holds to 1e-10) and stay bit-for-bit reproducible for a given build and
# thread count, since each particle's sum is still taken by one thread in list order.
FAST = {"contract", "reassoc", "nsz", "arcp"}


@njit(cache=True, inline="always", error_model="numpy")
def _comp3(arr, a, D):
    """Row ``a`` of an (n, D) array as three components, zero beyond D (dimension-generic
    loops carry x, y, z scalars whatever D is)."""
    return arr[a, 0], arr[a, 1] if D >= 2 else 0.0, arr[a, 2] if D == 3 else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _decode(braw, n):
    if braw >= n:
        m = braw // n
        return braw - m * n, m
    return braw, 0


@njit(cache=True, inline="always", error_model="numpy")
def _mirror(D, m, sym_c, xb, yb, zb, vxb, vyb, vzb):
    if m & 3:
        xb = 2.0 * sym_c[0, (m & 3) - 1] - xb
        vxb = -vxb
    if D >= 2 and m & 12:
        yb = 2.0 * sym_c[1, ((m >> 2) & 3) - 1] - yb
        vyb = -vyb
    if D == 3 and m & 48:
        zb = 2.0 * sym_c[2, ((m >> 4) & 3) - 1] - zb
        vzb = -vzb
    return xb, yb, zb, vxb, vyb, vzb


@njit(cache=True, inline="always", error_model="numpy")
def _pair_kernel(kernel_id, D, sigma_d, xa, ya, za, xb, yb, zb, ha, hb_own):
    """(inside, dx, dy, dz, r², w, σ_d/h^D, ∇W/r) of the pair a–b with the mean h of the
    two: w the unnormalised kernel shape (W = σ_d/h^D · w), ∇_a W = (∇W/r)·(x_a − x_b).
    Components beyond D are zero."""
    dx = xa - xb
    dy = ya - yb if D >= 2 else 0.0
    dz = za - zb if D == 3 else 0.0
    r2 = dx * dx + dy * dy + dz * dz
    hb = 0.5 * (ha + hb_own)
    if r2 >= 4.0 * hb * hb or r2 == 0.0:
        return False, dx, dy, dz, r2, 0.0, 0.0, 0.0
    r = np.sqrt(r2)
    ih = 1.0 / hb
    w, dwq = shape(kernel_id, D, r * ih)
    norm = sigma_d * ih
    if D >= 2:
        norm *= ih
    if D == 3:
        norm *= ih
    return True, dx, dy, dz, r2, w, norm, norm * dwq * ih / r


@njit(parallel=True, cache=True, fastmath=FAST, error_model="numpy")
def kinematics(
    dimtag,
    hd,
    x,
    v,
    acc,
    mass,
    rho,
    vol,
    c,
    h,
    mat,
    offsets,
    idx,
    sym_c,
    kernel_id,
    sigma_d,
    av,
    xsph_eps,
    one_sided,
    strain_rate,
    spin,
    acc_av,
    de_av,
    xsph,
    vpred,
):
    """Strain rate, spin, viscous acceleration and heating, XSPH (module docstring).

    Positions are taken at x − hd·v (hd = dt/2: the mid-step geometry; 0 at start-up).
    The viscous force acts through the kicks around the end of the step, so its heating
    uses the end-of-step velocity predicted as v + hd·a (``vpred``, also written out for
    the artificial-stress heating); with v½ it would leave an O(dt) energy error.
    """
    D = dimtag.ndim
    n = x.shape[0]
    for a in prange(n):
        vxa, vya, vza = _comp3(v, a, D)
        axa, aya, aza = _comp3(acc, a, D)
        vpred[a, 0] = vxa + hd * axa
        if D >= 2:
            vpred[a, 1] = vya + hd * aya
        if D == 3:
            vpred[a, 2] = vza + hd * aza
        xa = x[a, 0] - hd * vxa
        ya = x[a, 1] - hd * vya if D >= 2 else 0.0
        za = x[a, 2] - hd * vza if D == 3 else 0.0
        rhoa = rho[a]
        ha = h[a]
        ca = c[a]
        ma = mat[a]
        alpha_a = av[ma, 0]
        beta_a = av[ma, 1]
        vx = vy = vz = 0.0
        xsx = xsy = xsz = 0.0
        heat = 0.0
        l00 = l01 = l02 = l10 = l11 = l12 = l20 = l21 = l22 = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            b, m = _decode(idx[k], n)
            vxb, vyb, vzb = _comp3(v, b, D)
            xb = x[b, 0] - hd * vxb
            yb = x[b, 1] - hd * vyb if D >= 2 else 0.0
            zb = x[b, 2] - hd * vzb if D == 3 else 0.0
            if m != 0:
                xb, yb, zb, vxb, vyb, vzb = _mirror(D, m, sym_c, xb, yb, zb, vxb, vyb, vzb)
            inside, dx, dy, dz, r2, w, norm, fac = _pair_kernel(
                kernel_id, D, sigma_d, xa, ya, za, xb, yb, zb, ha, h[b]
            )
            if not inside:
                continue
            hb = 0.5 * (ha + h[b])
            gx = fac * dx
            gy = fac * dy
            gz = fac * dz
            rhob = rho[b]
            mbb = mat[b]
            vb = vol[b]
            if mbb != ma and (rhoa > one_sided * rhob or rhob > one_sided * rhoa):
                vb = 0.0 if rhoa > rhob else 2.0 * vb  # one-sided interface pair
            dvx = vxa - vxb
            dvy = vya - vyb
            dvz = vza - vzb
            l00 -= vb * dvx * gx
            if D >= 2:
                l01 -= vb * dvx * gy
                l10 -= vb * dvy * gx
                l11 -= vb * dvy * gy
            if D == 3:
                l02 -= vb * dvx * gz
                l12 -= vb * dvy * gz
                l20 -= vb * dvz * gx
                l21 -= vb * dvz * gy
                l22 -= vb * dvz * gz
            vr = dvx * dx
            if D >= 2:
                vr += dvy * dy
            if D == 3:
                vr += dvz * dz
            if vr < 0.0:
                mu = hb * vr / (r2 + AV_EPS * hb * hb)
                al = 0.5 * (alpha_a + av[mbb, 0])
                be = 0.5 * (beta_a + av[mbb, 1])
                mpi = (
                    mass[b] * (-al * 0.5 * (ca + c[b]) * mu + be * mu * mu) / (0.5 * (rhoa + rhob))
                )
                axb, ayb, azb = _comp3(acc, b, D)
                if m != 0:
                    _x, _y, _z, axb, ayb, azb = _mirror(D, m, sym_c, 0.0, 0.0, 0.0, axb, ayb, azb)
                vx -= mpi * gx
                vdg = (dvx + hd * (axa - axb)) * gx
                if D >= 2:
                    vy -= mpi * gy
                    vdg += (dvy + hd * (aya - ayb)) * gy
                if D == 3:
                    vz -= mpi * gz
                    vdg += (dvz + hd * (aza - azb)) * gz
                heat += 0.5 * mpi * vdg
            if xsph_eps > 0.0 and mbb == ma:
                wx = xsph_eps * mass[b] / (0.5 * (rhoa + rhob)) * norm * w
                xsx -= wx * dvx
                if D >= 2:
                    xsy -= wx * dvy
                if D == 3:
                    xsz -= wx * dvz
        acc_av[a, 0] = vx
        xsph[a, 0] = xsx
        if D >= 2:
            acc_av[a, 1] = vy
            xsph[a, 1] = xsy
        if D == 3:
            acc_av[a, 2] = vz
            xsph[a, 2] = xsz
        de_av[a] = heat
        strain_rate[a, 0] = l00
        strain_rate[a, 1] = l11
        strain_rate[a, 2] = l22
        strain_rate[a, 3] = 0.5 * (l01 + l10)
        strain_rate[a, 4] = 0.5 * (l12 + l21)
        strain_rate[a, 5] = 0.5 * (l20 + l02)
        spin[a, 0] = 0.5 * (l01 - l10)
        spin[a, 1] = 0.5 * (l12 - l21)
        spin[a, 2] = 0.5 * (l20 - l02)


@njit(parallel=True, cache=True, fastmath=FAST, error_model="numpy")
def stress_forces(
    dimtag,
    x,
    v,
    vol,
    rho,
    h,
    mat,
    sig,
    rstress,
    acc_av,
    offsets,
    idx,
    sym_c,
    sym_sgn,
    kernel_id,
    sigma_d,
    as_on,
    as_n,
    as_winv,
    one_sided,
    acc,
    de_as,
    ring=False,
):
    """acc = stress (+ artificial stress) acceleration + ``acc_av``; de_as its heating,
    with ``v`` the predicted end-of-step velocity (see :func:`kinematics`)."""
    D = dimtag.ndim
    n = x.shape[0]
    for a in prange(n):
        xa, ya, za = _comp3(x, a, D)
        vxa, vya, vza = _comp3(v, a, D)
        ha = h[a]
        sa0, sa1, sa2 = sig[a, 0], sig[a, 1], sig[a, 2]
        sa3, sa4, sa5 = sig[a, 3], sig[a, 4], sig[a, 5]
        ra0 = ra1 = ra2 = ra3 = ra4 = ra5 = 0.0
        if as_on:
            ra0, ra1, ra2 = rstress[a, 0], rstress[a, 1], rstress[a, 2]
            ra3, ra4, ra5 = rstress[a, 3], rstress[a, 4], rstress[a, 5]
        fx = fy = fz = 0.0
        work = 0.0
        ma = mat[a]
        rhoa = rho[a]
        for k in range(offsets[a], offsets[a + 1]):
            b, m = _decode(idx[k], n)
            xb, yb, zb = _comp3(x, b, D)
            vxb = vyb = vzb = 0.0
            if as_on:
                vxb, vyb, vzb = _comp3(v, b, D)
            sg3 = sg4 = sg5 = 1.0
            if m != 0:
                xb, yb, zb, vxb, vyb, vzb = _mirror(D, m, sym_c, xb, yb, zb, vxb, vyb, vzb)
                sg3, sg4, sg5 = sym_sgn[m, 3], sym_sgn[m, 4], sym_sgn[m, 5]
            inside, dx, dy, dz, _r2, w, _norm, fac = _pair_kernel(
                kernel_id, D, sigma_d, xa, ya, za, xb, yb, zb, ha, h[b]
            )
            if not inside:
                continue
            fac *= vol[b]
            gx = fac * dx
            gy = fac * dy
            gz = fac * dz
            # pair stress σ_a + σ_b; across a one-sided interface 2σ of the lighter side
            ca_ = cb_ = 1.0
            ra_ = rb_ = 1.0
            if mat[b] != ma:
                rhob = rho[b]
                if rhoa > one_sided * rhob:
                    ca_, cb_ = 0.0, 2.0
                    if ring:  # fluxes r·σ: the lighter σ at both rings (r_a + r_b) σ_b
                        cb_ = 1.0 + abs(xa) / abs(xb)
                elif rhob > one_sided * rhoa:
                    ca_, cb_ = 2.0, 0.0
                    if ring:
                        ca_ = 1.0 + abs(xb) / abs(xa)
                ra_, rb_ = ca_, cb_
            s0 = ca_ * sa0 + cb_ * sig[b, 0]
            s1 = s2 = s3 = s4 = s5 = 0.0
            if D >= 2:
                s1 = ca_ * sa1 + cb_ * sig[b, 1]
                s3 = ca_ * sa3 + cb_ * sig[b, 3] * sg3
            if D == 3:
                s2 = ca_ * sa2 + cb_ * sig[b, 2]
                s4 = ca_ * sa4 + cb_ * sig[b, 4] * sg4
                s5 = ca_ * sa5 + cb_ * sig[b, 5] * sg5
            if as_on:
                fw = w * as_winv
                f2 = fw * fw
                fn = f2 * f2 if as_n == 4 else fw**as_n
                t0 = fn * (ra_ * ra0 + rb_ * rstress[b, 0])
                t1 = t2 = t3 = t4 = t5 = 0.0
                if D >= 2:
                    t1 = fn * (ra_ * ra1 + rb_ * rstress[b, 1])
                    t3 = fn * (ra_ * ra3 + rb_ * rstress[b, 3] * sg3)
                if D == 3:
                    t2 = fn * (ra_ * ra2 + rb_ * rstress[b, 2])
                    t4 = fn * (ra_ * ra4 + rb_ * rstress[b, 4] * sg4)
                    t5 = fn * (ra_ * ra5 + rb_ * rstress[b, 5] * sg5)
                s0 += t0
                s1 += t1
                s2 += t2
                s3 += t3
                s4 += t4
                s5 += t5
                if D == 1:
                    wr = (vxa - vxb) * t0 * gx
                elif D == 2:
                    wr = (vxa - vxb) * (t0 * gx + t3 * gy) + (vya - vyb) * (t3 * gx + t1 * gy)
                else:
                    wr = (vxa - vxb) * (t0 * gx + t3 * gy + t5 * gz)
                    wr += (vya - vyb) * (t3 * gx + t1 * gy + t4 * gz)
                    wr += (vza - vzb) * (t5 * gx + t4 * gy + t2 * gz)
                work -= 0.5 * wr
            if D == 1:
                fx += s0 * gx
            elif D == 2:
                fx += s0 * gx + s3 * gy
                fy += s3 * gx + s1 * gy
            else:
                fx += s0 * gx + s3 * gy + s5 * gz
                fy += s3 * gx + s1 * gy + s4 * gz
                fz += s5 * gx + s4 * gy + s2 * gz
        ira = 1.0 / rho[a]
        acc[a, 0] = fx * ira + acc_av[a, 0]
        if D >= 2:
            acc[a, 1] = fy * ira + acc_av[a, 1]
        if D == 3:
            acc[a, 2] = fz * ira + acc_av[a, 2]
        de_as[a] = work * ira
