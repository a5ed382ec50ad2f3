"""A bonded-particle DEM case from a section design (rockblast.design.section): the design's
layers, holes and in-situ stress handed to rockblast.dem.blast_model.build, the one set-up
the DEM's own tests use (docs/dem.md, "The double-hole case").

What is taken from where:

- each layer's micro-parameters and density: its library material's [bonded] table with
  the layer's overrides (design.section.layer_micro), at the disc thickness of the section;
  the packing is made once with the hardest layer's (the largest effective modulus) and the
  first layer's local damping 0.7 for the genesis and servo stages (ASSUMED, as in
  rockblast.dem.blast_model);
- the layers' bands, the hole centres and every time at the preset's ``scale``
  (design.section: the holes keep their radii);
- each hole's history: rockblast.dem.expansion.CosinePulse(peak·pressure_scale,
  period·scale), its delay
  ·scale, its loading ("expansion": matched particle expansion; "pressure": boundary discs).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rockblast.dem.blast_model import BlastModel, Hole, Layer, build
from rockblast.dem.bonded import BondParams
from rockblast.dem.expansion import CosinePulse
from rockblast.dem.viscous import wave_speeds
from rockblast.design.section import SectionDesign, layer_micro
from rockblast.empirical.borehole import coupled_wall_pressure, decoupled_wall_pressure
from rockblast.simulation.simulation import Simulation


@dataclass
class SectionCase:
    """The built model (``model``: rockblast.dem.blast_model.BlastModel, its system
    carrying the boundary and hole loads), the design at its preset, the discs' centres
    before the blast (``x0``) and facts for the summary (``meta``)."""

    design: SectionDesign
    model: BlastModel
    x0: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def system(self):
        return self.model.system

    def simulation(self) -> Simulation:
        """The one system of the case (its loads inside it), for the run loop."""
        return Simulation([self.model.system])

    def describe(self) -> dict:
        return dict(self.meta)


def layer_params(design: SectionDesign) -> list[tuple[BondParams, float]]:
    """(BondParams, density) of each layer, in the file's order (top down)."""
    out = []
    t = float(design.section.thickness)
    for i in range(len(design.section.layers)):
        m = layer_micro(design, i)
        rho = m.pop("density")
        out.append((BondParams(**m, thickness=t), rho))
    return out


def charge_peak(design: SectionDesign, i: int, layers) -> float | None:
    """Hole ``i``'s peak pressure from its charge (None when the design gives the peak):
    Cui et al.'s coupled or decoupled wall pressure (rockblast.empirical.borehole), the
    rock being the hole's layer: its bulk density ρ_disc(1 − n) at the packing's target
    porosity (ASSUMED: the packed one is within a few % of it, and ρ_r enters only the
    small impedance ratio) and the P-wave speed of its macroscopic E, ν
    (rockblast.dem.viscous.wave_speeds, the speeds of its viscous boundary)."""
    h = design.section.holes[i]
    ch = h.pressure.charge
    if ch is None:
        return None
    rc = float(h.radius) if ch.charge_radius is None else float(ch.charge_radius)
    if rc >= float(h.radius) * (1.0 - 1e-12):
        lay = layers[design.hole_layer(i)]
        bulk = lay.density * (1.0 - float(design.packing.porosity))
        cp = wave_speeds(lay.modulus, lay.poisson, bulk)[0]
        return float(coupled_wall_pressure(ch.density, ch.vod, bulk, cp))
    ratio = (rc / float(h.radius)) ** 2  # V_c/V_b of a cylindrical charge in its hole
    return float(decoupled_wall_pressure(ch.density, ch.vod, ratio, 1.0, ch.n))


def build_section_case(design: SectionDesign, preset: str | None = None) -> SectionCase:
    """The case of ``design`` at ``preset`` (module docstring)."""
    d = design if preset is None else design.at_resolution(preset)
    sec, s = d.section, d.scale
    width, height = d.box()
    params = layer_params(d)
    layers = [
        Layer(b, t, p, rho, float(lay.modulus), float(lay.poisson))
        for (b, t), (p, rho), lay in zip(d.layer_bands(), params, sec.layers, strict=True)
    ]
    hardest = max(params, key=lambda pr: pr[0].effective_modulus)[0]
    peaks = [d.peak(i, charge_peak(d, i, layers)) for i in range(len(sec.holes))]
    holes = [
        Hole(
            c,
            float(h.radius),
            CosinePulse(peaks[i], float(h.pressure.period) * s),
            delay=float(h.delay) * s,
            method=h.loading,
        )
        for i, (c, h) in enumerate(zip(d.hole_centres(), sec.holes, strict=True))
    ]
    res, pk = d.resolution, d.packing
    model = build(
        width,
        height,
        hardest,
        params[0][1],
        float(res.r_min),
        float(res.r_max),
        holes,
        layers[0].modulus,
        layers[0].poisson,
        in_situ=d.section.stress_pair(),
        porosity=float(pk.porosity),
        seed=int(pk.seed),
        sigma0=float(pk.locked_stress),
        blast_damping=float(pk.blast_damping),
        xi=float(pk.xi),
        eta=float(pk.eta),
        layers=layers,
    )
    st = model.system.state
    meta = {
        "width_m": width,
        "height_m": height,
        "scale": s,
        "discs": int(st.n),
        "bonds": int(model.system.bonds.n),
        "servo_steps": int(model.servo_steps),
        "in_situ_Pa": [float(v) for v in model.in_situ],
        "layers": [
            {
                "name": lay.name or f"layer{i}",
                "material": lay.material,
                "bottom_m": b,
                "top_m": t,
                "discs": int(np.sum(st.group == i)),
                "p_wave_m_s": float(np.atleast_1d(model.cp)[i]),
            }
            for i, (lay, (b, t)) in enumerate(zip(sec.layers, d.layer_bands(), strict=True))
        ],
        "holes": [
            {
                "name": h.name or f"hole{i}",
                "center_m": list(c),
                "radius_m": float(h.radius),
                "delay_s": float(h.delay) * s,
                "loading": h.loading,
                "peak_Pa": peaks[i],
                "peak_from": "charge" if h.pressure.charge is not None else "given",
                "period_s": float(h.pressure.period) * s,
            }
            for i, (h, c) in enumerate(zip(sec.holes, d.hole_centres(), strict=True))
        ],
    }
    return SectionCase(d, model, st.x.copy(), meta)


__all__ = ["SectionCase", "build_section_case", "layer_params"]
