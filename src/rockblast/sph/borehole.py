"""Borehole-pressure loading for coarse models: the products push on the hole wall.

Instead of detonation products as particles (which need ≥ 3 particles across the hole
and a time step set by them), the charge is an empty cavity whose wall particles feel the
products' pressure as a traction ``p·n·A`` (2D: A per unit thickness). The pressure
follows the JWL isentrope through the constant-volume explosion state (V = 1, E = E0):
every JWL isentrope has the form p_s(V) = A e^(−R1 V) + B e^(−R2 V) + C V^(−(1+ω)) with
E_s(V) = (A/R1) e^(−R1 V) + (B/R2) e^(−R2 V) + C/(ω V^ω) (Lee, Hornig & Kury 1968;
LS-DYNA *EOS_JWL), so E_s(1) = E0 fixes C = ω(E0 − (A/R1)e^(−R1) − (B/R2)e^(−R2)).
For the El Aljibe emulsion this gives p_s(1) = 2.0 GPa, its explosion pressure
(docs/materials.md).

The relative volume is that of the lit part of the hole: V = V_cav,lit / V_charge,lit, so a
decoupled charge (cavity larger than the charge) starts below its explosion pressure, as
(V_c/V_h)^γ scaling says. A wall face takes the pressure once the detonation has passed it
(its lighting time from the primers along the column), ramped over the time the front
needs to cross 1.5 particle spacings — the F1 term of programmed burn. The gas is treated
as one uniform volume per hole (its sound speed crosses a 10 m column in ~3 ms). With
``vent_area`` the hole vents once its stemming has been pushed out, and the products then
blow down through the open collar as choked isentropic outflow (:func:`choked_mass_flux`),
the pressure falling along the isentrope at the remaining gas's specific volume. When the
stemming is out is decided by a rigid, frictionless plug of the stemming's length L_s and
density ρ_s driven by the hole's full (undiluted) pressure, ü = p/(ρ_s L_s) from the
moment the top of the charge is lit, not by the section's stemming particles: in a 2D
slot whose pressure is diluted to the row's real charge those barely move (El Aljibe quick:
0.17 m in 27 ms), while the real hole's stemming meets the full pressure. No friction, the
at-rest pressure on a moving plug, no gas expansion into the plug's place and steady
nozzle outflow from the start all make the venting earlier or faster than the real hole's:
an earliest bound. Venting through cracks and leakage through the stemming before it is
out are not modelled. With
``bench.charge_scaling = "equivalent_energy"`` the pressure (and so the work
on the wall) is scaled by πd/(4S), the row's real charge per unit thickness over the
slot's (d: the charge's diameter). ``history`` replaces the isentrope by a given p(t)
(e.g. the half-sine of ``empirical.stresses.half_sine_pressure``), started at each face's
lighting time.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rockblast.materials.eos.jwl import (  # noqa: F401  (the load's isentrope, re-exported)
    explosion_isentrope_C,
    isentrope_exponent,
    isentrope_pressure,
)


def choked_mass_flux(p, rho, gamma):
    """Mass flux (kg/(m² s)) of a gas at rest at (p, ρ) through a choked orifice:
    ṁ/A = Γ ρ c, c = √(γp/ρ), Γ = (2/(γ + 1))^((γ+1)/(2(γ−1))) (isentropic nozzle flow,
    e.g. Anderson, Modern Compressible Flow, §5.4; Γ = 0.579 for γ = 1.4)."""
    gamma = np.asarray(gamma, float)
    big = (2.0 / (gamma + 1.0)) ** ((gamma + 1.0) / (2.0 * (gamma - 1.0)))
    return big * np.sqrt(gamma * np.asarray(p, float) * np.asarray(rho, float))


class BoreholeLoad:
    """Traction of the products on the wall faces of :class:`rockblast.assembly.BoreholeWall`.

    ``explosives``: per hole, the explosive's JWL parameter row (layout of
    materials/layout.py) and its detonation velocity D; None with a ``history``.
    ``history``: optional p(t) used instead of the isentrope. ``vent_area``: per hole, the
    collar's open section (2D: the hole's width, per unit thickness; 3D: its area); None:
    the hole never vents. Without venting the pressure depends only on the wall's positions
    and the time; the venting state (products left, vented flags) goes into checkpoints
    through get_state/set_state.
    """

    def __init__(
        self,
        wall,
        explosives: list[tuple[np.ndarray, float]] | None,
        x0,
        spacing,
        history: Callable[[np.ndarray], np.ndarray] | None = None,
        factor=1.0,
        vent_area=None,
        plug_density=None,
    ):
        self.particle = np.asarray(wall.particle, np.int64)  # stable ids
        self.normal = np.asarray(wall.normal, float)
        self.area = np.asarray(wall.area, float)
        self.t_light = np.asarray(wall.t_light, float)
        self.hole = np.asarray(wall.hole, np.int64)
        self.cavity_volume = np.asarray(wall.cavity_volume, float)
        self.charge_volume = np.asarray(wall.charge_volume, float)
        self.x0 = np.asarray(x0, float)[: self.particle.size].reshape(self.particle.size, -1)
        self.spacing = np.broadcast_to(np.asarray(spacing, float), self.particle.shape)
        self.history = history
        nh = self.cavity_volume.size
        # Per-hole pressure factor: the 2D equivalent-energy dilution πd/(4S) (or 1).
        self.factor = np.broadcast_to(np.asarray(factor, float), (nh,)).copy()
        self.par = np.zeros((nh, 16))
        self.C = np.zeros(nh)
        self.D = np.zeros(nh)
        if explosives is None:
            # A prescribed p(t) needs no products: each face takes it at its lighting time,
            # without the burn's ramp (D = ∞).
            if history is None:
                raise ValueError("BoreholeLoad needs the explosives or a pressure history")
            self.D[:] = np.inf
            explosives = []
        for k, (par, D) in enumerate(explosives):
            par = np.asarray(par, float)
            self.par[k, : par.size] = par
            self.C[k] = explosion_isentrope_C(par)
            self.D[k] = float(D)
        self._wall_area = np.bincount(self.hole, self.area, minlength=nh)
        # Venting (module docstring): the collar-facing faces are each hole's shallowest,
        # the base of its stemming, whose depth is the plug's length.
        self.vent_area = (
            None
            if vent_area is None
            else np.broadcast_to(np.asarray(vent_area, float), (nh,)).copy()
        )
        if self.vent_area is not None and plug_density is None:
            raise ValueError("venting needs the stemming's density (plug_density)")
        self.plug_density = (
            None
            if plug_density is None
            else np.broadcast_to(np.asarray(plug_density, float), (nh,)).copy()
        )
        depth = getattr(wall, "depth", None)  # a wall without depths cannot vent
        depth = np.full(self.particle.size, np.inf) if depth is None else np.asarray(depth, float)
        top = np.full(nh, np.inf)
        np.minimum.at(top, self.hole, depth)
        self._collar = depth <= top[self.hole] + 0.25 * self.spacing
        self._plug_length = top
        self.lost = np.zeros(nh)  # products vented, as a fraction of the whole charge's
        self.vented = np.zeros(nh, dtype=bool)
        self.plug = np.zeros((nh, 2))  # the stemming plug's travel and speed
        self._t_last = None

    def ramp(self, time: float) -> np.ndarray:
        """0 before the detonation reaches a face, rising to 1 over 1.5 spacings of travel
        (a step at the lighting time for a prescribed history without explosives)."""
        dt = time - self.t_light
        D = self.D[self.hole]
        step = np.isinf(D)
        ramp = np.clip(dt * np.where(step, 0.0, D) / (1.5 * self.spacing), 0.0, 1.0)
        return np.where(step, (dt >= 0.0).astype(float), ramp)

    def relative_volume(self, f: np.ndarray, x_wall: np.ndarray):
        """Per hole: the lit fraction of the wall and the relative volume V of its lit
        cavity (current lit cavity over the lit charge's own volume); ``f`` the faces'
        :meth:`ramp`."""
        nh = self.cavity_volume.size
        lit = f > 0.0
        opening = self.area * np.einsum("ij,ij->i", x_wall - self.x0, self.normal)
        lit_area = np.bincount(self.hole, self.area * lit, minlength=nh)
        frac = np.divide(lit_area, self._wall_area, out=np.zeros(nh), where=self._wall_area > 0)
        dv = np.bincount(self.hole, opening * lit, minlength=nh)
        v_charge = self.charge_volume * frac
        V = np.divide(self.cavity_volume * frac + dv, v_charge, out=np.ones(nh), where=v_charge > 0)
        return frac, np.maximum(V, 0.5)  # a closing cavity: bounded by the products' stiffness

    def remaining(self, frac) -> np.ndarray:
        """Per hole, the share of the lit products still in the hole, m = (f − lost)/f
        (f: the lit fraction of the charge; products lit after the hole vented come in
        whole, only those already burnt have been losing mass)."""
        frac = np.asarray(frac, float)
        return np.divide(
            np.maximum(frac - self.lost, 1e-12), frac, out=np.ones_like(frac), where=frac > 0
        )

    def hole_pressure(self, V, frac) -> np.ndarray:
        """Products' pressure per hole on the isentrope at the remaining gas's specific
        volume V/m (:meth:`remaining`; m = 1 until the hole vents)."""
        m = self.remaining(frac)
        return np.array(
            [isentrope_pressure(self.par[k], self.C[k], V[k] / m[k]) for k in range(V.size)]
        )

    def pressure(self, time: float, x_wall: np.ndarray) -> np.ndarray:
        """Pressure on every wall face (Pa) for wall-particle positions ``x_wall``."""
        return self._step(time, x_wall, advance=False)

    def _step(self, time: float, x_wall: np.ndarray, advance: bool) -> np.ndarray:
        """Face pressures at ``time``; with ``advance`` the venting is first moved on to
        ``time`` (:meth:`vent`). Ramp, volume and hole pressure are evaluated once."""
        f = self.ramp(time)
        if self.history is not None:
            p = np.asarray(self.history(np.maximum(time - self.t_light, 0.0)), float)
            return f * self.factor[self.hole] * p
        frac, V = self.relative_volume(f, x_wall)
        p_hole = self.hole_pressure(V, frac)
        if advance and self._advance_vent(time, f, frac, V, p_hole):
            p_hole = self.hole_pressure(V, frac)  # products have left
        return f * (self.factor * p_hole)[self.hole]

    def vent(self, time: float, x_wall: np.ndarray) -> None:
        """Advance the venting to ``time`` (what :meth:`apply` does before it pushes)."""
        if self.history is not None:  # a prescribed pressure does not vent
            return
        f = self.ramp(time)
        frac, V = self.relative_volume(f, x_wall)
        self._advance_vent(time, f, frac, V, self.hole_pressure(V, frac))

    def _advance_vent(self, time, f, frac, V, p_hole) -> bool:
        """Move the venting on over the time since the last call. Before a hole opens its
        stemming plug moves as u̇ = p/(ρ_s L_s), ṡ = u (semi-implicit Euler; p the hole's
        undiluted pressure, from the time its collar faces are lit); the hole opens for
        good when s ≥ L_s. An open hole loses products at the choked rate: the mass in
        the hole M = (f − lost) ρ0 V_charge drains as dM/dt = −ṁ w, ṁ the choked flux of
        the gas at (p_s(V/m), ρ0 m/V) and w the vent area (the collar section), i.e.
        d ln M/dt = −Γ c w / V_cav, integrated exactly over the step (M stays positive).
        ``p_hole``: the holes' pressures before the step. Returns whether products left."""
        dt = 0.0 if self._t_last is None else max(time - self._t_last, 0.0)
        self._t_last = time
        if self.vent_area is None or dt == 0.0:
            return False
        nh = self.cavity_volume.size
        lit = np.bincount(self.hole, (f > 0.0) & self._collar, minlength=nh) > 0
        push = lit & ~self.vented
        if push.any():
            length = np.maximum(self._plug_length[push], 1e-9)  # no stemming: out at once
            self.plug[push, 1] += dt * p_hole[push] / (self.plug_density[push] * length)
            self.plug[push, 0] += dt * self.plug[push, 1]
            self.vented |= push & (self.plug[:, 0] >= self._plug_length)
        m = self.remaining(frac)
        open_ = np.nonzero(self.vented & (frac > 0))[0]
        for k in open_:
            Ve = V[k] / m[k]
            rho = self.par[k, 0] / Ve
            flux = choked_mass_flux(p_hole[k], rho, isentrope_exponent(self.par[k], self.C[k], Ve))
            # ṁ w / M with M = ρ V_cav (per unit thickness in 2D)
            rate = flux * self.vent_area[k] / (rho * V[k] * self.charge_volume[k] * frac[k])
            held = frac[k] - self.lost[k]
            self.lost[k] += held * (1.0 - float(np.exp(-rate * dt)))
        return open_.size > 0

    def get_state(self) -> dict:
        """The venting state (the rest of the load is fixed at build)."""
        return {
            "lost": self.lost.copy(),
            "vented": self.vented.astype(np.int8),
            "plug": self.plug.copy(),
            "t_last": np.nan if self._t_last is None else float(self._t_last),
        }

    def set_state(self, state: dict) -> None:
        self.lost = np.array(state["lost"], float)
        self.vented = np.array(state["vented"]).astype(bool)
        self.plug = np.array(state["plug"], float)
        t = float(state["t_last"])
        self._t_last = None if np.isnan(t) else t

    def apply(self, state, time: float, acc: np.ndarray) -> None:
        """Add p·n·A/m to the accelerations of the wall particles."""
        inv = np.empty(int(state.id.max()) + 1, np.int64)  # ids may be sparse (a far field
        inv[state.id] = np.arange(state.n)  # took the particles between)
        rows = inv[self.particle]
        p = self._step(time, state.x[rows], advance=True)
        force = (p * self.area)[:, None] * self.normal
        np.add.at(acc, rows, force / state.mass[rows, None])
