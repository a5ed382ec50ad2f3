"""What every output dataset means: its unit and a one-line description.

The writers (snapshots, meshes, monitors, flight, energy) attach ``units`` (and, for the
material ids, ``material_names``) as HDF5 attributes from these tables, so a file read
without rockblast still says what its numbers are; docs/output.md lists the same names
(tests/test_output_docs.py keeps the two in step).

Units are SI strings as written in the docs (``kg/m^3``, ``m/s``); ``1`` is dimensionless
(a ratio, an index, a flag). In 2D plane strain every extensive quantity is per unit
thickness (mass kg/m, energy J/m, element area instead of volume), hence ``dim``.
"""

from __future__ import annotations

# name -> (unit in 3D, unit in 2D, description)
SNAPSHOT_FIELDS: dict[str, tuple[str, str, str]] = {
    "x": ("m", "m", "position (z = 0 in 2D)"),
    "v": ("m/s", "m/s", "velocity"),
    "rho": ("kg/m^3", "kg/m^3", "density"),
    "p": ("Pa", "Pa", "pressure (positive in compression)"),
    "stress": ("Pa", "Pa", "Cauchy stress S - pI, Voigt order xx, yy, zz, xy, yz, zx"),
    "S": ("Pa", "Pa", "deviatoric stress, Voigt order"),
    "damage": ("1", "1", "damage, 0 (intact) ... 1 (fully damaged)"),
    "material": ("1", "1", "material index (names: attribute material_names)"),
    "mass": ("kg", "kg/m", "particle mass (per unit thickness in 2D)"),
    "e": ("J/kg", "J/kg", "specific internal energy"),
    "id": ("1", "1", "stable particle id (survives re-sorting)"),
    "eps_p": ("1", "1", "equivalent plastic strain"),
    "burn": ("1", "1", "burn fraction of an explosive (0 unburnt ... 1 burnt)"),
    "c": ("m/s", "m/s", "sound speed"),
    "h": ("m", "m", "smoothing length (kernel support 2h)"),
}
# element systems (meshes.h5) besides the fields above
MESH_FIELDS: dict[str, tuple[str, str, str]] = {
    "acc": ("m/s^2", "m/s^2", "nodal acceleration"),
    "q": ("Pa", "Pa", "artificial bulk viscosity pressure"),
    "volume": ("m^3", "m^2", "element volume (area in 2D)"),
    "alive": ("1", "1", "1: element present, 0: eroded"),
    "conn": ("1", "1", "element node indices"),
}
# flight.h5 follows a 2D section's fragments (positions (n, 2)): masses per unit thickness
FLIGHT_UNITS: dict[str, str] = {
    "t_handoff": "s",
    "start": "m",
    "velocity": "m/s",
    "k": "1/m",
    "time_of_flight": "s",
    "landed": "1",
    "end": "m",
    "mass": "kg/m",
    "size": "m",
    "pile_x": "m",
    "pile_height": "m",
    "pile_ground": "m",
    "ground": "m",
    "roof": "m",
    "index": "1",
    "fragment_size": "m",
    "fragment_mass": "kg/m",
    "fragment_label": "1",
    "fragment_in_situ": "1",
    "start_3d": "m",
    "velocity_3d": "m/s",
    "end_z": "m",
}
# suffixes of monitor and energy column names (docs/output.md, Monitors) -> unit
_SUFFIX = (
    ("_m_s", "m/s"),
    ("_kg_m3", "kg/m^3"),
    ("_J_kg", "J/kg"),
    ("_Pa", "Pa"),
    ("_kg", "kg"),
    ("_J", "J"),
    ("_m", "m"),
    ("_s", "s"),
)


def field_unit(name: str, dim: int = 3) -> str:
    """Unit of a snapshot or mesh field ('' for a field this table does not know)."""
    row = SNAPSHOT_FIELDS.get(name) or MESH_FIELDS.get(name)
    if row is None:
        return ""
    return row[1] if dim < 3 else row[0]


def column_unit(column: str) -> str:
    """Unit of a history column from its name: ``time_s`` → s, ``v_x_m_s`` → m/s,
    ``p_Pa[3]`` → Pa, ``kinetic_J`` → J; ``step`` and unknown names → 1."""
    base = column.split("[")[0]
    for suffix, unit in _SUFFIX:
        if base.endswith(suffix) or base == suffix[1:]:
            return unit
    return "1"
