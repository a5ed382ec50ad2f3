"""A ready-to-run SPH case from a blast design: :func:`build_case` → :class:`BlastCase`.

The particles come from :mod:`rockblast.assembly.assemble` (lattices), materials from the
library in material-id order, explosive lighting times from every primer along its
column (:mod:`rockblast.assembly.charges`), boundary layers from the design's [boundaries]
(:mod:`rockblast.assembly.boundary_layers`) and monitor particle sets
(:mod:`rockblast.assembly.monitors`). Per particle: mass = ρ × cell area (2D, per metre of
thickness) or volume (3D); h = h0 = ``h_factor`` × the band's nominal spacing;
dx0 = (m/ρ)^(1/dim), the cell size (equal to the spacing for square cells).

In-situ stress: the design format has no in-situ stress field, so the rock starts
unstressed (gravity is in the suggested config).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from rockblast.assembly.assemble import Assembly, build_particles
from rockblast.assembly.boreholes import segment_at
from rockblast.assembly.boundary_layers import EdgeLayer, GroundSpec, apply_boundaries
from rockblast.assembly.charges import (
    CHARGE_SCALINGS,
    column_lighting,
    dilution_factor,
    explosive_variant,
    initial_energy,
)
from rockblast.assembly.far_field import renumber_ids, split_far_field
from rockblast.assembly.loads import borehole_load
from rockblast.assembly.monitors import MonitorSet, resolve_monitors
from rockblast.assembly.particles import EXPLOSIVE, ROLE_NAMES
from rockblast.assembly.report import describe_case
from rockblast.assembly.wall import BoreholeWall, build_wall
from rockblast.errors import InputError
from rockblast.materials.library import get_material
from rockblast.simulation.case import Case
from rockblast.sph.solver import SPHConfig
from rockblast.sph.state import ParticleState

G = 9.81  # m/s², standard gravity


@dataclass(kw_only=True)
class BlastCase(Case):
    """A case built from a blast design: a :class:`rockblast.simulation.case.Case` (state
    with ids = rows at build, materials in material-id order, the suggested config, the
    borehole loads, the FEM far field) plus the design's bookkeeping: ``monitors`` (name
    → MonitorSet), ``edges`` (edge name → EdgeLayer), ``grounds`` (GroundSpec list),
    ``wall`` (BoreholeWall for borehole-pressure loading, else None), and per particle
    ``role`` (0 rock, 1 explosive, 2 stemming, 3 air), ``hole`` (−1: none), ``depth``
    along the hole (NaN outside the hole lattices) and ``band`` (−1: bench lattice)."""

    design: object
    monitors: dict[str, MonitorSet]
    edges: dict[str, EdgeLayer]
    grounds: list[GroundSpec]
    wall: BoreholeWall | None
    role: np.ndarray
    hole: np.ndarray
    depth: np.ndarray
    band: np.ndarray
    options: dict
    spacings: list[float]
    base_spacing: float
    warnings: list[str] = field(default_factory=list)

    def describe(self) -> dict:
        """Particle counts per material and role, bands, masses, memory estimate."""
        return describe_case(self)


def _options(loading, charge_scaling, h_factor, air_layer, layers, fixed_layers) -> dict:
    if charge_scaling not in CHARGE_SCALINGS:
        raise InputError(
            "charge_scaling", charge_scaling, f"must be one of {', '.join(CHARGE_SCALINGS)}"
        )
    if not (np.isfinite(h_factor) and h_factor > 0.0):
        raise InputError("h_factor", h_factor, "must be a positive number (h / spacing)")
    if not air_layer >= 0.0:
        raise InputError("air_layer", air_layer, "must be a length >= 0")
    if int(layers) < 1:
        raise InputError("layers_per_band", layers, "must be a whole number >= 1")
    fixed = int(math.ceil(2.0 * h_factor)) if fixed_layers is None else int(fixed_layers)
    return {
        "loading": loading,
        "charge_scaling": charge_scaling,
        "h_factor": float(h_factor),
        "air_layer_m": float(air_layer),
        "layers_per_band": int(layers),
        "fixed_layers": fixed,
    }


def _explosive_materials(design, asm: Assembly, scaling: str, lib) -> dict:
    """Replace explosive names by their builder variants (density override, dilution);
    return {variant name: Material}."""
    ps = asm.particles
    out = {}
    spacing = float(design.bench.spacing or 1.0)
    if scaling == "equivalent_energy" and design.dimension != 2:
        raise InputError("charge_scaling", scaling, "applies to 2D plane-strain sections")
    for lay in asm.layouts:
        on = (ps.role == EXPLOSIVE) & (ps.hole == lay.index)
        seg = segment_at(lay, ps.depth)
        for k, s in enumerate(lay.segments):
            sel = on & (seg == k)
            if s.kind != "explosive" or not sel.any():
                continue
            f = dilution_factor(s.diameter, spacing) if scaling == "equivalent_energy" else 1.0
            m = explosive_variant(get_material(s.material, lib), s.density, f, "energy x")
            out[m.name] = m
            ps.material[sel] = m.name
    return out


def _lighting(design, asm: Assembly, lib):
    """Lighting-time function (hole, depths) → times and the unlit-column warnings."""
    prim = design.primer_positions()
    fire = design.firing_times()
    warn = []
    speeds = {}
    for lay in asm.layouts:
        speeds[lay.index] = {
            k: get_material(s.material, lib).burn.D
            for k, s in enumerate(lay.segments)
            if s.kind == "explosive"
        }

    def light(hole: int, depth):
        lay = asm.layouts[hole]
        mine = prim["hole"] == hole
        t, unlit = column_lighting(
            lay.segments, speeds[hole], depth, prim["depth"][mine], fire[mine]
        )
        for c in unlit:
            msg = f"hole {lay.name}: charge column {c} has no primer and is never lit"
            if msg not in warn:
                warn.append(msg)
        return t

    return light, warn


def build_case(
    design,
    preset: str | None = None,
    extra_library=(),
    *,
    loading: str = "explicit",
    charge_scaling: str | None = None,
    h_factor: float = 1.3,
    air_layer: float = 0.0,
    layers_per_band: int = 1,
    fixed_layers: int | None = None,
) -> BlastCase:
    """Particles, materials, lighting times, boundary layers and monitors of ``design``.

    ``preset``: a resolution preset of the design (None: the design as given).
    ``extra_library``: material-library files added to the design's own.
    ``loading``: "explicit" (detonation products as particles) or "borehole_pressure"
    (explosive stretches left empty, walls tagged in ``case.wall``).
    ``charge_scaling``: "slot" or "equivalent_energy" (2D), "equivalent_cavity" (3D
    borehole pressure; docs/assembly.md); None: the design's ``bench.charge_scaling``.
    ``air_layer``: thickness of air in front of the face (0: free surface).
    """
    if charge_scaling is None:
        charge_scaling = design.bench.charge_scaling
    opts = _options(loading, charge_scaling, h_factor, air_layer, layers_per_band, fixed_layers)
    opts["venting"] = design.bench.venting
    where = "resolution.refinement.spacing"
    if preset is not None and preset != "default":
        where = f"resolution.presets.{preset}.refinement.spacing"
    # at_resolution refuses a resolution that cannot fit in memory (design/resources.py)
    design = design.at_resolution(preset or "default")
    lib = tuple(design.materials.library) + tuple(str(p) for p in extra_library)
    cavity = charge_scaling == "equivalent_cavity"
    if cavity and (design.dimension != 3 or loading != "borehole_pressure"):
        raise InputError(
            "charge_scaling",
            charge_scaling,
            "applies to 3D designs with loading = 'borehole_pressure' (a hole one lattice "
            "cell wide holding the real charge's energy)",
        )
    asm = build_particles(design, loading, air_layer, layers_per_band, where, widen=cavity)
    ps = asm.particles
    variants = _explosive_materials(design, asm, charge_scaling, lib)
    uniq, inverse = np.unique(ps.material.astype(str), return_inverse=True)
    first = np.full(len(uniq), len(ps))
    np.minimum.at(first, inverse, np.arange(len(ps)))
    order = sorted(range(len(uniq)), key=lambda i: (int(ps.role[first[i]]), first[i]))
    names = [str(uniq[i]) for i in order]
    remap = np.empty(len(uniq), dtype=np.int32)
    remap[order] = np.arange(len(uniq), dtype=np.int32)
    mat = remap[inverse]
    materials = [variants[n] if n in variants else get_material(n, lib) for n in names]
    dim = design.dimension
    rho = np.array([m.density for m in materials])[mat]
    e = np.array([initial_energy(m) for m in materials])[mat]
    nsv = max(int(getattr(m.strength, "NSV", 0)) for m in materials)
    state = ParticleState.from_arrays(
        dim,
        ps.x,
        rho * ps.vol,
        rho,
        opts["h_factor"] * ps.spacing,
        mat,
        e=e,
        nsv=nsv,
        dx0=ps.vol ** (1 / dim),
    )
    light, warn = _lighting(design, asm, lib)
    for lay in asm.layouts:
        sel = np.nonzero((ps.role == EXPLOSIVE) & (ps.hole == lay.index))[0]
        if sel.size:
            state.t_light[sel] = light(lay.index, ps.depth[sel])
    edges, symmetry, cfg_ground, grounds = apply_boundaries(
        design, ps, state.flags, state.bnormal, state.barea, opts["fixed_layers"]
    )
    wall = build_wall(asm.layouts, ps.key, light) if loading == "borehole_pressure" else None
    gravity = (0.0, -G) if dim == 2 else (0.0, -G, 0.0)
    config = SPHConfig(gravity=gravity, symmetry=symmetry, ground=cfg_ground)
    warnings = list(asm.warnings) + warn
    if any(g.x_from > -math.inf for g in grounds):
        warnings.append(
            "front ground (floor beyond the model) is in case.grounds only: "
            "the SPH Ground acts at every x"
        )
    opts["preset"] = preset or "as given"
    opts["roles"] = dict(ROLE_NAMES)
    monitors = resolve_monitors(design, ps)
    far = None
    per_id = [ps.role.copy(), ps.hole.copy(), ps.depth.copy(), ps.band.copy()]
    if design.far_field.method == "fem":
        state, far, keep = split_far_field(design, state, ps.role, materials, monitors, wall)
        monitors, edges, wall, per_id = _renumbered(keep, monitors, edges, wall, per_id)
    opts["far_field"] = design.far_field.method
    case = BlastCase(
        state=state,
        materials=materials,
        config=config,
        far_field=far,
        design=design,
        monitors=monitors,
        edges=edges,
        grounds=grounds,
        wall=wall,
        role=per_id[0],
        hole=per_id[1],
        depth=per_id[2],
        band=per_id[3],
        options=opts,
        spacings=asm.spacings,
        base_spacing=asm.base,
        warnings=warnings,
    )
    if wall is not None:  # the case carries its loads: the borehole pressure of every hole
        case.loads.append(borehole_load(case))
    return case


def _renumbered(keep, monitors, edges, wall, per_id):
    """Everything that names particles by id, after the far field took some (ids stay the
    rows of the state, 0 … n − 1, as every consumer of a case expects)."""
    new = renumber_ids(keep)
    monitors = {k: replace(m, ids=new[m.ids]) for k, m in monitors.items()}
    out_edges = {}
    for k, e in edges.items():
        kept = new[e.particles] >= 0
        out_edges[k] = replace(e, particles=new[e.particles][kept], length=e.length[kept])
    if wall is not None:
        wall = replace(wall, particle=new[wall.particle])
    return monitors, out_edges, wall, [a[keep] for a in per_id]
