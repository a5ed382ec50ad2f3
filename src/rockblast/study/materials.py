"""Changed material-library entries for study variants.

A variant changes material parameters by writing the changed library entries, under their
own names, to a user library file that its design lists last in ``materials.library``
(later files override built-in entries; docs/materials.md), so the run folder records
exactly what ran. Named changes:

- ``explosive_energy``: factor k on A, B, C and E0 of the JWL of every explosive the holes
  use; R1, R2, ω, the density and the programmed burn (VOD, P_CJ) are kept. With R1, R2
  and ω fixed, p(V, e) = A(1 − ω/(R1V))e^{−R1V} + B(1 − ω/(R2V))e^{−R2V} + ωe/V is
  multiplied by k at every relative volume V when e is (e0 = E0 scales with k, and so the
  isentrope's C term), so the pressure along the expansion and the work done to any volume
  both scale by k (JWL form: Lee, Hornig & Kury 1968, UCRL-50422).
- ``rock_tensile_strength``: the RHT ft* (= ft/fc) of the background rock
  (``rock.material``; Riedel, Thoma, Hiermaier & Schmolinske 1999).
- ``material.ENTRY.TABLE.KEY``: any parameter of a library entry.
"""

from __future__ import annotations

import copy
from pathlib import Path

import tomli_w

from rockblast.errors import InputError
from rockblast.units import parse_quantity

ENERGY = "explosive_energy"
TENSILE = "rock_tensile_strength"
#: JWL coefficients scaled by ``explosive_energy``.
JWL_SCALED = ("A", "B", "C", "E0")


def _library(design):
    from rockblast.materials.library import load_library

    return load_library(tuple(design.materials.library))


def _key(table: dict, *names) -> str:
    """The key of ``table`` spelling one of ``names`` (case-insensitive); else names[0]."""
    low = {n.lower() for n in names}
    return next((k for k in table if k.lower() in low), names[0])


def change_material(entries: dict, design, parameter: str, value) -> dict:
    """``entries`` (changed library entries by name) with ``parameter`` applied."""
    from rockblast.materials.library import parse_value

    lib, out = _library(design), copy.deepcopy(entries)

    def entry(name):
        if name not in out:
            out[name] = lib.entry(name)
        return out[name]

    if parameter == ENERGY:
        k = parse_quantity(value, "dimensionless", ENERGY)
        if not k > 0:
            raise InputError(ENERGY, value, "the energy factor must be positive")
        for name in sorted({s.material for _, s in design.charge_segments()}):
            eos = entry(name).get("eos", {})
            if str(eos.get("model", "")).lower() != "jwl":
                raise InputError(ENERGY, value, f"explosive '{name}' has no JWL EOS")
            for c in JWL_SCALED:
                key = _key(eos, c)
                if key in eos:
                    eos[key] = k * parse_value(eos[key], "pressure", f"{name}.eos.{key}")
    elif parameter == TENSILE:
        name = design.rock.material
        st = entry(name).get("strength", {})
        if str(st.get("model", "")).lower() != "rht":
            raise InputError(TENSILE, value, f"rock '{name}' is not an RHT material")
        st[_key(st, "FT*", "ft_star")] = parse_quantity(value, "dimensionless", TENSILE)
    else:
        parts = parameter.split(".")
        if len(parts) < 3 or parts[0] != "material":
            raise InputError(parameter, value, "use material.ENTRY.TABLE.KEY or material.ENTRY.KEY")
        node = entry(parts[1])
        for p in parts[2:-1]:
            if not isinstance(node.get(p), dict):
                raise InputError(parameter, value, f"entry '{parts[1]}' has no table '{p}'")
            node = node[p]
        node[_key(node, parts[-1])] = value
    return out


def toml_tables(entries: dict) -> str:
    """TOML text of nested tables of scalars and lists (the library format, by tomli-w)."""
    return tomli_w.dumps(entries)


def with_materials(raw: dict, entries: dict, path: Path) -> dict:
    """Write ``entries`` to the library file ``path`` and list it last in the design."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        "# Changed library entries of a rockblast study variant.\n" + toml_tables(entries)
    )
    out = copy.deepcopy(raw)
    mats = out.setdefault("materials", {})
    mats["library"] = [*mats.get("library", []), str(path.resolve())]
    return out
