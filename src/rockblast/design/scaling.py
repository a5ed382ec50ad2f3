"""The 2D section's charge against the real row's, for ``rockblast check``: a plane-strain
section stands for a row of holes S apart, and its charge scaling decides how much
explosive it holds (assembly.charges, docs/assembly.md)."""

from __future__ import annotations

import math

#: `rockblast check` warns when the 2D section's charge and the real row's differ by more.
SECTION_CHARGE_RATIO = 2.0


def dilution_factor(diameter: float, spacing: float) -> float:
    """f = πd/(4S): the real row's charge per unit thickness ρπd²/(4S) over the slot's ρd
    (a 2D section standing for a row of holes of charge diameter d, S apart)."""
    return math.pi * diameter / (4.0 * spacing)


def section_charge(design, summary: dict) -> dict:
    """The 2D section's charge per metre of thickness as modelled, next to the real row's.

    Row: a hole of charge Q every S along the row, Q/S = ρπd²L/(4S) per metre of row.
    Section: "slot" holds ρ·d·L per metre of thickness, 4S/(πd) times the row's;
    "equivalent_energy" dilutes the slot by f = πd/(4S) (assembly.charges), which gives the
    row's charge. d is the charge diameter, L the charge length.
    Returns the keys ``charge_scaling``, ``section_charge_modelled_kg_per_m``,
    ``row_charge_kg_per_m`` (None without bench.spacing), ``section_to_row_charge`` and
    ``warnings``; {} for a 3D design."""
    if design.dimension != 2:
        return {}
    mode, S = design.bench.charge_scaling, design.bench.spacing
    slot = summary["section_charge_kg_per_m"]
    dia = summary["charge_diameter_m"]
    if mode == "equivalent_energy":
        modelled = [q * dilution_factor(d, S) for q, d in zip(slot, dia, strict=True)]
    else:
        modelled = list(slot)
    row = [None if S is None else q / S for q in summary["charge_mass_kg"]]
    ratio = [None if r is None or r <= 0 else m / r for m, r in zip(modelled, row, strict=True)]
    warnings = []
    names = summary["hole_names"]
    for name, k, m, r in zip(names, ratio, modelled, row, strict=True):
        if k is not None and not 1 / SECTION_CHARGE_RATIO <= k <= SECTION_CHARGE_RATIO:
            warnings.append(
                f"{name}: the 2D section holds {m:.3g} kg per metre of thickness "
                f"(charge_scaling = '{mode}'), {k:.1f} x the real row's {r:.3g} kg/m "
                f"(a hole every {S:g} m); set bench.charge_scaling = 'equivalent_energy' "
                "for the row's charge"
            )
    if S is None:
        warnings.append(
            "no bench.spacing: the 2D section's charge (charge_scaling = 'slot') cannot be "
            "compared with a real row of holes"
        )
    return {
        "charge_scaling": mode,
        "section_charge_modelled_kg_per_m": modelled,
        "row_charge_kg_per_m": row,
        "section_to_row_charge": ratio,
        "warnings": warnings,
    }
