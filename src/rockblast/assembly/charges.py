"""Explosive charges: lighting times along the columns and the plane-strain charge scaling.

Lighting time. The detonation runs inside the charge column, so a point of the charge at
depth u along its hole is reached from a primer at depth u_p, fired at t_p, at

    t_l(u) = min over the primers of its column of  t_p + |τ(u) − τ(u_p)|,
    τ(u) = ∫ du'/D(u')  (travel time along the column; u/D for one explosive),

the programmed-burn lighting time (LS-DYNA *MAT_HIGH_EXPLOSIVE_BURN: distance / D plus the
detonator's delay, the earliest arrival over all primers) with the distance measured along
the hole axis rather than straight through the rock. Decks that touch form one column;
a deck separated from every primer by an inert deck is never lit (reported).

Charge scaling in 2D plane strain (docs/assembly.md). ``"slot"`` (stated in the design,
the paper's choice): the section's slot of width d holds ρ·d per metre of thickness.
``"equivalent_energy"`` (the 2D default): the explosive is diluted by f = πd/(4S) (S the
hole spacing along the row) so that the section holds the real charge per unit
thickness, ρπd²/(4S): ρ0, A, B, C, E0 and P_CJ are multiplied by f, D is kept. Then the
products' pressure at every relative volume V = ρ0/ρ is f times the original, sound speeds
and the VOD are unchanged and 1 − V_CJ = P_CJ/(ρ0D²) is unchanged.

``"equivalent_cavity"`` (3D, borehole-pressure loading): a hole narrower than the lattice
spacing s becomes a cavity one cell wide (s × s in section, rockblast.assembly.boreholes)
that holds the real charge's energy: the products' pressure at relative volume V of the
cavity is k⁻¹ times the isentrope's, k = s²/(πd²/4) the section ratio, the same dilution
as ``equivalent_energy`` over the cell instead of the row (rockblast.assembly.loads).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rockblast.design.scaling import dilution_factor  # noqa: F401  (re-exported)
from rockblast.errors import InputError

CHARGE_SCALINGS = ("slot", "equivalent_energy", "equivalent_cavity")


def columns(segments) -> list[list[int]]:
    """Groups of indices of explosive segments (sorted by depth) that touch end to end."""
    exp = [k for k, s in enumerate(segments) if s.kind == "explosive"]
    out: list[list[int]] = []
    for k in exp:
        if out and abs(segments[out[-1][-1]].bottom_depth - segments[k].top_depth) < 1e-9:
            out[-1].append(k)
        else:
            out.append([k])
    return out


def travel_time(segments, column: list[int], speeds: dict[int, float], u) -> np.ndarray:
    """τ(u) = ∫ from the column top to u of du'/D, D per segment (``speeds``)."""
    u = np.asarray(u, dtype=float)
    tau = np.zeros(u.shape)
    for k in column:
        s = segments[k]
        inside = np.clip(u, s.top_depth, s.bottom_depth) - s.top_depth
        tau += inside / speeds[k]
    return tau


def column_lighting(segments, speeds, depth, primer_depths, primer_times) -> tuple:
    """Lighting times of charge particles at ``depth`` of one hole (inf: never lit) and the
    indices of columns without a primer."""
    depth = np.asarray(depth, dtype=float)
    t = np.full(depth.shape, np.inf)
    unlit = []
    for c, col in enumerate(columns(segments)):
        top, bottom = segments[col[0]].top_depth, segments[col[-1]].bottom_depth
        on = (depth >= top) & (depth <= bottom)
        here = [
            (d, tp)
            for d, tp in zip(primer_depths, primer_times, strict=True)
            if top - 1e-9 <= d <= bottom + 1e-9
        ]
        if not here:
            unlit.append(c)
            continue
        tau = travel_time(segments, col, speeds, depth[on])
        best = np.full(tau.shape, np.inf)
        for d, tp in here:
            tau_p = travel_time(segments, col, speeds, np.array([d]))[0]
            best = np.minimum(best, tp + np.abs(tau - tau_p))
        t[on] = best
    return t, unlit


def explosive_variant(material, density: float | None = None, factor: float = 1.0, label: str = ""):
    """A copy of an explosive Material at the design's ``density`` and then diluted by
    ``factor`` (see the module docstring). A density override is the same explosive at
    another density with the same specific energy: ρ0, E0, A, B, C and P_CJ all scale by
    k = ρ/ρ_lib, so the explosion pressure grows as ρ (ideal-gas-like products at fixed
    specific energy) and the CJ point stays where the JWL fit put it (the Rayleigh line
    ρ0 D² (1 − V) and the isentrope both scale by k: D is unchanged). Give a library entry
    for a truly different product."""
    if density is not None:
        factor *= density / material.density
    if density is None and factor == 1.0:
        return material
    if material.kind != "explosive":
        raise InputError("charge.explosive", material.name, "is not an explosive")
    eos = material.eos
    rho0 = material.density * factor
    upd = {"rho0": rho0, "A": eos.A * factor, "B": eos.B * factor, "E0": eos.E0 * factor}
    if eos.C is not None:
        upd["C"] = eos.C * factor
    if eos.PCJ is not None:
        upd["PCJ"] = eos.PCJ * factor
    burn = dataclasses.replace(material.burn, P_CJ=material.burn.P_CJ * factor)
    tag = [f"rho={density:g}"] if density is not None else []
    dilution = factor if density is None else factor * material.density / density
    tag += [f"{label or 'x'}{dilution:.6g}"] if abs(dilution - 1.0) > 1e-12 else []
    return dataclasses.replace(
        material,
        name=f"{material.name}[{','.join(tag)}]",
        density=rho0,
        eos=dataclasses.replace(eos, **upd),
        burn=burn,
        notes=(material.notes + " Builder variant: " + ", ".join(tag)),
    )


def initial_energy(material) -> float:
    """Specific internal energy at build (J/kg): E0/ρ0 for JWL products (the detonation
    energy released by the burn), e0 of an ideal gas, 0 otherwise."""
    eos = material.eos
    if material.kind == "explosive":
        return float(eos.E0 / eos.rho0)
    return float(getattr(eos, "e0", 0.0) or 0.0)
