"""A plane P-wave crossing an SPH–FEM interface (same rock on both sides), 2D or 3D.

Uniaxial strain: a strip of ``layers`` particles between symmetry planes y = 0 and
y = H (in 3D a square prism, z = 0 and z = H too), SPH for 0 ≤ x ≤ L_s, one-point quads
or hexes (every node held at v_y = v_z = 0, the same uniaxial strain) for
L_s ≤ x ≤ L_s + L_f, tied by the ghost layer of
:mod:`rockblast.simulation.ghosts`; dashpots close the far end. A smooth velocity bump
v_x = v0 cos²(π(x − x0)/2w) for |x − x0| < w, the rock at rest and unstressed, splits
into two pulses of v0/2 running both ways at c_p = √((K + 4G/3)/ρ). The right-going one
crosses the interface: what comes back is the interface's reflection (zero for a
perfect tie), what arrives in the FEM should arrive as in homogeneous rock.

``coupling="contact"`` joins the two by the penalty contact of
:mod:`rockblast.simulation.contact` instead (no ghosts: the particles end at the mesh's
face x = L_s): a compressive pulse crosses it as it crosses a linear spring-and-dashpot
interface, whose closed-form transmission :func:`spring_interface_pulse` gives.

``homogeneous=True`` builds the same strip all in SPH (the reference run). The probes
sit at x_r (between the bump and the interface: incident, then the reflection) and x_t
(in the FEM: transmitted); their windows end before the left-going pulse, reflected at
the free end x = 0, comes back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rockblast.fem.mesh import box_hex, box_quad
from rockblast.fem.system import FEMConfig, FEMSystem
from rockblast.run.step import march
from rockblast.simulation import Simulation
from rockblast.simulation.contact import PenaltyContact
from rockblast.simulation.ghosts import GhostTie
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.sph.state import GHOST
from rockblast.verification.setups import (
    H_FACTOR,
    elastic_material,
    lattice,
    make_state,
    p_wave_speed,
)

GHOST_LAYERS = 4  # ≥ the kernel support 2h = 2.6 dx, plus a cell of margin


@dataclass
class InterfaceWave:
    sim: Simulation
    c_p: float
    v0: float
    x0: float
    x_r: float  # reflection probe (SPH)
    x_t: float  # transmission probe (FEM, or SPH in the homogeneous run)
    t_end: float
    meta: dict = field(default_factory=dict)

    def probe_velocity(self, x_probe: float) -> float:
        """v_x at x_probe on the strip's mid-line: the nearest free SPH particle, or the
        FEM nodes interpolated where x_probe lies in the mesh."""
        sph = self.sim.system("sph")
        st = sph.state
        if "fem" in [s.name for s in self.sim.systems] and x_probe > self.meta["L_s"]:
            fem = self.sim.system("fem")
            pt = np.array([[x_probe] + [0.5 * self.meta["H"]] * (st.dim - 1)])
            elem, xi = fem.locate(pt)
            return float(fem.interpolate(elem, xi, fem.v)[0, 0])
        free = (st.flags & GHOST) == 0
        d2 = (st.x[:, 0] - x_probe) ** 2 + ((st.x[:, 1:] - 0.5 * self.meta["H"]) ** 2).sum(1)
        d2[~free] = np.inf
        return float(st.v[int(np.argmin(d2)), 0])

    def momentum(self) -> np.ndarray:
        """Linear momentum of the free SPH particles plus the FEM nodes (kg·m/s per m)."""
        p = self.sim.system("sph").energies()["momentum"].copy()
        if "fem" in [s.name for s in self.sim.systems]:
            fem = self.sim.system("fem")
            p += (fem.mass[:, None] * fem.v).sum(axis=0)
        return p


def interface_wave(
    dx: float = 0.01,
    L_s: float = 2.0,
    L_f: float = 1.5,
    layers: int = 6,
    E: float = 50e9,
    nu: float = 0.25,
    rho: float = 2700.0,
    v0: float = 0.1,
    half_width: float = 0.1,
    homogeneous: bool = False,
    dim: int = 2,
    coupling: str = "tie",
    penalty_scale: float = 1.0,
    damping_ratio: float = 0.0,
) -> InterfaceWave:
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, not {dim}")
    if coupling not in ("tie", "contact"):
        raise ValueError(f"coupling must be 'tie' or 'contact', not {coupling!r}")
    tie = coupling == "tie"
    H = layers * dx
    x0 = 0.5 * L_s
    mat = elastic_material(E, nu, rho)
    c_p = p_wave_speed(E, nu, rho)
    x_sph_end = L_s + L_f if homogeneous else L_s + (GHOST_LAYERS * dx if tie else 0.0)
    x = lattice([0.0] * dim, [x_sph_end] + [H] * (dim - 1), dx)
    v = np.zeros_like(x)
    s = (x[:, 0] - x0) / half_width
    inside = np.abs(s) < 1.0
    v[inside, 0] = v0 * np.cos(0.5 * math.pi * s[inside]) ** 2
    st = make_state(x, dx, rho, v=v, h_factor=H_FACTOR)
    if not homogeneous:
        st.flags[x[:, 0] > L_s] |= GHOST
        st.v[x[:, 0] > L_s] = 0.0
    mirrors = [(axis, c) for axis in range(1, dim) for c in (0.0, H)]
    sph = SPHSolver(st, [mat], SPHConfig(symmetry=mirrors))
    systems, couplings = [sph], []
    if not homogeneous:
        nx = int(round(L_f / dx))
        if dim == 2:
            mesh = box_quad((L_s, 0.0), (L_s + L_f, H), (nx, layers))
        else:
            mesh = box_hex((L_s, 0.0, 0.0), (L_s + L_f, H, H), (nx, layers, layers))
        fem = FEMSystem(mesh, [mat], FEMConfig())
        # uniaxial strain, as the mirrors
        fem.fix(np.arange(mesh.nnode), components=list(range(1, dim)))
        fem.add_dashpots("xmax")
        systems.append(fem)
        if tie:
            couplings.append(GhostTie(sph, fem))
        else:
            faces = fem_faces_at(fem, 0, L_s)
            couplings.append(PenaltyContact(sph, fem, faces, 0.0, penalty_scale, damping_ratio))
    x_r, x_t = 0.5 * (x0 + L_s), L_s + 0.5 * L_f
    # the left-going pulse, reflected at x = 0, reaches x_r at (x0 + x_r)/c: stop before
    t_end = 0.95 * (x0 + x_r - half_width) / c_p
    return InterfaceWave(
        Simulation(systems, couplings),
        c_p,
        v0,
        x0,
        x_r,
        x_t,
        t_end,
        meta={"L_s": L_s, "L_f": L_f, "H": H, "dx": dx, "half_width": half_width},
    )


def fem_faces_at(fem, axis: int, value: float) -> np.ndarray:
    """The mesh's boundary faces (node lists) lying in the plane x_axis = value."""
    from rockblast.fem.mesh import boundary_faces, faces_on_planes

    faces = boundary_faces(fem.conn)[0]
    return faces[faces_on_planes(fem.x, faces, [(axis, value)])]


def spring_interface_pulse(t, v_inc, Z: float, kappa: float, eta: float = 0.0):
    """The velocity pulse transmitted through a linear interface between two identical
    half-spaces of impedance Z = ρc_p, whose traction is σ = κ[u] + η[u̇] (specific
    stiffness κ in Pa/m, viscosity η in Pa·s/m), for the incident pulse ``v_inc``
    sampled uniformly at ``t``. Per frequency (time factor e^{iωt}) the transmission
    coefficient is T(ω) = 1/(1 + iωZ/(2(κ + iωη))): the displacement-discontinuity model
    of a fracture (Schoenberg 1980, J. Acoust. Soc. Am. 68:1516–1521; Pyrak-Nolte, Myer &
    Cook 1990, J. Geophys. Res. 95(B7):11345–11358, eq. 2 with η = 0). The pulse is
    padded to four times its length so that the filter's tail does not wrap around."""
    v = np.asarray(v_inc, float)
    n = 4 * v.size
    dt = float(t[1] - t[0])
    omega = 2.0 * np.pi * np.fft.rfftfreq(n, dt)
    k_c = kappa + 1j * omega * eta
    T = 1.0 / (1.0 + 1j * omega * Z / (2.0 * k_c))
    return np.fft.irfft(np.fft.rfft(v, n) * T, n)[: v.size]


def _peak_time(t, v) -> float:
    """Time of the signal's maximum, from the parabola through the largest sample and its
    neighbours: the arrival of the pulse's centre, which moves at the wave speed even as
    the pulse spreads and loses height."""
    k = int(np.argmax(v))
    if k == 0 or k == v.size - 1:
        return float(t[k])
    y0, y1, y2 = v[k - 1], v[k], v[k + 1]
    shift = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2)
    return float(t[k] + shift * 0.5 * (t[k + 1] - t[k - 1]))


def run_interface_wave(case: InterfaceWave) -> dict:
    """Step to t_end recording the probes; returns the incident and reflected peaks at
    x_r, the transmitted pulse's peak and peak arrival time at x_t, and the largest
    momentum change (absolute, kg·m/s per m)."""
    sim = case.sim
    p0 = case.momentum()
    ts, vr, vt, dp = [], [], [], [0.0]

    def after_step(sim, k):
        ts.append(sim.time)
        vr.append(case.probe_velocity(case.x_r))
        vt.append(case.probe_velocity(case.x_t))
        dp[0] = max(dp[0], float(np.abs(case.momentum() - p0).max()))

    march(sim, case.t_end, after_step)
    dp = dp[0]
    ts, vr, vt = np.array(ts), np.array(vr), np.array(vt)
    c, hw = case.c_p, case.meta["half_width"]
    L_s = case.meta["L_s"]
    t_inc = (case.x_r - case.x0) / c
    inc = vr[ts < t_inc + 1.5 * hw / c]
    # the reflection reaches x_r at (2 L_s − x0 − x_r)/c (± the pulse's half width)
    t_ref = (2.0 * L_s - case.x0 - case.x_r) / c
    win = (ts > t_ref - 1.5 * hw / c) & (ts < t_ref + 1.5 * hw / c)
    arrival = _peak_time(ts, vt)
    return {
        "incident_peak": float(inc.max()),
        "reflected_peak": float(np.abs(vr[win]).max()),
        "transmitted_peak": float(vt.max()),
        "arrival_s": arrival,
        "arrival_exact_s": (case.x_t - case.x0) / c,
        "momentum_change": dp,
        "momentum_scale": float(np.abs(p0).max()),
        "steps": sim.step_count,
        "times_s": ts,
        "transmitted": vt,
    }
