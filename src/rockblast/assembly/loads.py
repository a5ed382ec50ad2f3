"""The borehole-pressure load of a case: the design's charges as a :class:`BoreholeLoad`.

The load itself (sph/borehole.py) knows walls, JWL rows and pressures; reading which
explosive each hole holds, its density override, the 2D charge scaling and the stemming
that plugs the collar is the assembly's business, so it lives here.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rockblast.assembly.charges import dilution_factor, explosive_variant
from rockblast.materials.eos.jwl import ID as EOS_JWL
from rockblast.materials.library import get_material
from rockblast.sph.borehole import BoreholeLoad
from rockblast.sph.column_load import GasColumnLoad


def _stemming_density(hole, library) -> float:
    """Density of the hole's stemming (its first stemming segment; a hole without one
    vents as soon as its charge is lit, the plug having no length)."""
    seg = next((s for s in hole.segments() if s.kind == "stemming"), None)
    return 1.0 if seg is None else float(get_material(seg.material, library).density)


def _equivalent_cavity(wall, factor):
    """A hole widened to a lattice cell (equivalent_cavity, assembly.charges): its
    products fill the cell's cavity at the real charge's energy. With k the section ratio
    (modelled over real), the charge volume the isentrope starts from is k times the
    real one (a coupled charge fills the cell; a decoupled one or an air deck keeps its
    real expansion ratio) and the pressure is 1/k of the isentrope's, so that the energy,
    the pressure factor times E0 times the charge volume, is the real charge's."""
    k = getattr(wall, "section_ratio", None)
    if k is None or np.all(np.asarray(k) == 1.0):
        return wall, factor
    k = np.asarray(k, float)
    return replace(wall, charge_volume=np.asarray(wall.charge_volume) * k), list(
        np.asarray(factor, float) / k
    )


def _share(wall) -> np.ndarray:
    """Each hole's part inside the domain (½ for a hole on a 3D mirror: its section and
    wall perimeter are halved with its cavity; assembly.wall)."""
    share = getattr(wall, "share", None)
    return 1.0 if share is None else np.asarray(share, float)


def borehole_load(case, history=None) -> BoreholeLoad:
    """The load of a case built with ``loading="borehole_pressure"``; ``history``: an
    optional prescribed p(t) instead of the isentrope."""
    design = case.design
    lib = tuple(design.materials.library)
    explosives, factor = [], []
    scaled = case.options.get("charge_scaling") == "equivalent_energy"
    for hole in design.holes:
        # The slot's own charge is ρ·d_c per unit thickness with d_c the charge's
        # diameter (a decoupled cartridge is narrower than the hole), as in the
        # explicit loading's scaling (assembly.charges).
        charge = next(s for s in hole.segments() if s.kind == "explosive")
        factor.append(dilution_factor(charge.diameter, design.bench.spacing) if scaled else 1.0)
        name = charge.material
        # the design's density override (same specific energy: assembly.charges)
        mat = explosive_variant(get_material(name, lib), charge.density)
        eos_id, par = mat.flatten()[:2]
        if eos_id != EOS_JWL:
            raise ValueError(f"borehole-pressure loading needs a JWL explosive ({name})")
        explosives.append((par, mat.burn.D))
    wall, factor = _equivalent_cavity(case.wall, factor)
    ids = np.asarray(wall.particle, np.int64)
    order = np.argsort(case.state.id)
    rows = order[np.searchsorted(case.state.id[order], ids)]
    vent = plug = None
    if getattr(design.bench, "borehole_gas", "uniform") == "column":
        return _column_load(case, wall, explosives, factor, rows)
    if case.options.get("venting", "none") == "collar":
        # the collar's open section: the slot's width in 2D, the hole's area in 3D
        d = np.array([hole.diameter for hole in design.holes], float)
        vent = d if design.dimension == 2 else 0.25 * np.pi * d**2 * _share(case.wall)
        plug = [_stemming_density(hole, lib) for hole in design.holes]
    return BoreholeLoad(
        wall,
        explosives,
        case.state.x[rows],
        case.state.dx0[rows],
        history,
        factor=factor,
        vent_area=vent,
        plug_density=plug,
    )


def free_surface(bench) -> np.ndarray:
    """The section's free surface as a polyline: the floor in front, the face, and the
    bench top (a heading: the face and the opening's roof above it)."""
    face = np.asarray(bench.face, float)
    end = (bench.x_front, bench.height) if bench.kind == "heading" else (bench.x_back, bench.height)
    return np.vstack([[bench.x_front, 0.0], face, [end]])


def _column_load(case, wall, explosives, factor, rows) -> GasColumnLoad:
    """The gas-column load (sph/column_load.py): the plug is the stemming (its density; its
    section and the vents' the hole's: 2D the slot's width, 3D πd²/4; its wall perimeter
    2D 2 per unit thickness, 3D πd); rock particles within 1.5 spacings of the free surface
    (x–y section) are where damage venting ends."""
    from rockblast.assembly.particles import ROCK
    from rockblast.design.geometry import polyline_distance

    design = case.design
    lib = tuple(design.materials.library)
    d = np.array([hole.diameter for hole in design.holes], float)
    two = design.dimension == 2
    st = case.state
    rock = st.id[case.role[st.id] == ROCK] if case.role.size else st.id[:0]
    near = polyline_distance(st.x[:, :2], free_surface(design.bench)) <= 1.5 * st.dx0
    free = st.id[near & (case.role[st.id] == ROCK)]
    return GasColumnLoad(
        wall,
        explosives,
        st.x[rows],
        st.dx0[rows],
        factor=factor,
        vent_area=d if two else 0.25 * np.pi * d**2 * _share(case.wall),
        plug_density=[_stemming_density(hole, lib) for hole in design.holes],
        perimeter=np.full(d.size, 2.0) if two else np.pi * d * _share(case.wall),
        damage_vent={"free": free, "rock": rock, "threshold": 0.9, "every": 2e-5},
    )
