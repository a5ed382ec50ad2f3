"""The table of derived quantities that ``rockblast check`` prints (keys carry units)."""

from __future__ import annotations

import numpy as np

from rockblast.design import derived as dv
from rockblast.design import resources
from rockblast.design.geometry import polygon_boundary_distance

# Rule-of-thumb ranges for warnings (sources in rockblast.design.derived).
BURDEN_DIAMETERS = (25.0, 40.0)
MIN_STEMMING_RATIO = 0.7
SUBDRILL_RATIO = (0.2, 0.5)
MIN_CHARGE_BURDEN_DIAMETERS = 10.0
# Plausibility (warnings): blast-hole drilling spans about 25-450 mm; a density override
# far from the library's is outside what its JWL fit (made at the library density) covers.
TYPICAL_HOLE_DIAMETER_M = (0.025, 0.45)
DENSITY_OVERRIDE_RATIO = (0.7, 1.3)


def _charge(design, h) -> tuple[float, float, float, float]:
    """(charge length, mean charge diameter, mass, 2D section mass per thickness)."""
    files, dia = design.materials.library, h.charge.diameter or h.diameter
    length = mass = section = 0.0
    for t, b, name in h.explosive_intervals():
        rho = dv.explosive_density(name, files, h.charge.density)
        length += b - t
        mass += dv.charge_mass(rho, dia, b - t)
        section += dv.section_charge_per_thickness(rho, dia, b - t)
    return length, dia, mass, section


def _heading_burden(design, i: int) -> float | None:
    """Collar distance to the nearest hole fired earlier (the relief it breaks towards)."""
    h, c = design.holes[i], np.asarray(design.holes[i].collar)
    earlier = [np.linalg.norm(np.asarray(o.collar) - c) for o in design.holes if o.delay < h.delay]
    return float(min(earlier)) if earlier else None


def blast_summary(design, preset: str = "default") -> dict:
    """Derived quantities of ``design``: per-hole lists and totals, SI, keys with units."""
    bench, dim = design.bench, design.dimension
    S, assumed = dv.spacing(design)
    rows: dict[str, list] = {}
    warnings: list[str] = []
    notes: list[str] = []
    profiles = []
    total_mass = 0.0
    volumes = []

    def put(key, value):
        rows.setdefault(key, []).append(value)

    for i, h in enumerate(design.holes):
        tag = h.name or f"holes[{i}]"
        L_c, dia, Q, Q2 = _charge(design, h)
        total_mass += Q
        stem = h.stemming.length if h.stemming else 0.0
        top = min(t for t, _, _ in h.explosive_intervals())
        filled = sum(s.length for s in h.segments())
        for key, value in (
            ("diameter_m", h.diameter),
            ("length_m", h.length),
            ("inclination_deg", h.inclination),
            ("azimuth_deg", h.azimuth),
            ("subdrill_m", h.subdrill),
            ("charge_length_m", L_c),
            ("charge_diameter_m", dia),
            ("charge_per_metre_kg_m", Q / L_c if L_c else 0.0),
            ("charge_mass_kg", Q),
            ("stemming_length_m", stem),
            ("unfilled_length_m", max(h.length - filled, 0.0)),
            ("delay_s", h.delay),
        ):
            put(key, value)
        if dim == 2:
            put("section_charge_kg_per_m", Q2)
        put("primer_depths_m", [p.depth for p in h.primer_points()])
        if bench.kind == "heading":
            B = _heading_burden(design, i)
            for key, value in (
                ("burden_m", B),
                ("burden_toe_m", None),
                ("subdrill_ratio", None),
                ("rock_volume_m3", None),
                ("powder_factor_kg_m3", None),
            ):
                put(key, value)
            put("stemming_ratio", _safe(dv.stemming_ratio, stem, B) if stem else None)
            continue
        prof = dv.burden_profile(design, i)
        profiles.append({k + "_m": v for k, v in prof.items()})
        b_toe, b_mean = dv.burden_toe(design, i), dv.mean_burden(design, i)
        b_top = float(dv.burden_at_depths(design, i, [top])["burden"][0])
        V = dv.bench_rock_volume(b_mean, S, bench.height)
        volumes.append(V)
        for key, value in (
            ("burden_toe_m", b_toe),
            ("burden_mean_m", b_mean),
            ("burden_charge_top_m", b_top),
            ("burden_charge_min_m", float(prof["burden"].min())),
            ("burden_charge_max_m", float(prof["burden"].max())),
            ("burden_to_diameter", _safe(lambda b, d: b / d, b_toe, h.diameter)),
            ("stemming_ratio", _safe(dv.stemming_ratio, stem, b_top)),
            ("subdrill_ratio", _safe(dv.subdrill_ratio, h.subdrill, b_toe)),
            ("rock_volume_m3", V),
            ("powder_factor_kg_m3", _safe(dv.powder_factor, Q, V)),
        ):
            put(key, value)
        warnings += _hole_warnings(tag, h, b_toe, b_top, float(prof["burden"].min()), stem)
        depth_in = float(polygon_boundary_distance([h.collar[:2]], bench.outline)[0])
        if depth_in > 0.01:
            warnings.append(
                f"{tag}: the collar is {depth_in:.2f} m inside the rock, not on its surface"
            )
        if h.length - filled > 0.01:
            warnings.append(
                f"{tag}: {h.length - filled:.2f} m of the hole is neither "
                "charged nor stemmed (it is left as air)"
            )

    if bench.kind == "heading":
        advance = max(abs(h.bottom_point()[0] - h.collar[0]) for h in design.holes)
        volumes = [bench.height * advance * (S if dim == 2 else float(bench.width))]
        notes.append(
            f"heading: broken volume = height x advance ({advance:.2f} m, deepest "
            "horizontal reach) x " + ("spacing" if dim == 2 else "width")
        )
    if assumed:
        notes.append(
            "no bench.spacing given: "
            + (
                "powder factors are per 1 m of thickness of the 2D section"
                if dim == 2
                else f"spacing taken as the width {S:g} m"
            )
        )
    if dim == 2:
        notes.append(
            "2D plane strain: section_charge_kg_per_m = rho d L is the explosive of a "
            "slot per metre of thickness; charge_scaling = 'equivalent_energy' dilutes it "
            "to the real row's charge Q/S"
        )
    res = design.resolution
    est = resources.estimate(design)
    warnings += resources.warnings(est) + resources.hole_warnings(design)
    warnings += _plausibility(design)
    out = {
        "design": design.name,
        "dimension": dim,
        "kind": bench.kind,
        "bench_height_m": bench.height,
        "face_angle_deg": bench.face_angle,
        "spacing_m": S,
        "spacing_assumed": assumed,
        "hole_names": [h.name or f"holes[{i}]" for i, h in enumerate(design.holes)],
        **rows,
        "total_charge_mass_kg": total_mass,
        "total_rock_volume_m3": float(sum(volumes)),
        "powder_factor_total_kg_m3": _safe(dv.powder_factor, total_mass, sum(volumes)),
        "burden_profile": profiles,
        "resolution_preset": preset,
        "particle_spacing_m": res.spacing,
        "refinement_spacing_m": res.refinement.spacing if res.refinement else None,
        "particle_count_estimate": est["particles"],
        "memory_estimate_bytes": est["memory_bytes"],
        "machine_memory_bytes": est["machine_memory_bytes"],
        "time_step_estimate_s": est["time_step_s"],
        "step_count_estimate": est["steps"],
        "run_time_estimate_s": est["run_time_s"],
        "cores": est["cores"],
        "end_time_s": design.run.end_time,
        "output_interval_s": design.run.output_interval,
        "detonator_scatter_s": design.timing.scatter,
        "notes": notes,
        "warnings": warnings,
    }
    return out


def _plausibility(design) -> list[str]:
    out = []
    lo, hi = TYPICAL_HOLE_DIAMETER_M
    files = design.materials.library
    for i, h in enumerate(design.holes):
        tag = h.name or f"holes[{i}]"
        if not lo <= h.diameter <= hi:
            out.append(
                f"{tag}: hole diameter {h.diameter * 1e3:g} mm is outside the usual "
                f"blast-hole range {lo * 1e3:g}-{hi * 1e3:g} mm"
            )
        if h.charge.density is not None:
            names = {e for _, _, e in h.explosive_intervals()}
            for name in sorted(names):
                ref = dv.explosive_density(name, files)
                r = h.charge.density / ref
                if not DENSITY_OVERRIDE_RATIO[0] <= r <= DENSITY_OVERRIDE_RATIO[1]:
                    out.append(
                        f"{tag}: charge density {h.charge.density:g} kg/m3 is "
                        f"{r:.2f} x the library density of {name} ({ref:g} kg/m3); "
                        "its JWL fit holds near the library density (range "
                        f"{DENSITY_OVERRIDE_RATIO[0]:g}-{DENSITY_OVERRIDE_RATIO[1]:g} x)"
                    )
    return out


def _safe(fn, *args):
    """``fn(*args)`` where every argument is a finite number and the result finite, else
    None (a ratio to a zero or undefined burden is reported as missing, not as inf)."""
    if any(a is None or not np.isfinite(a) for a in args) or (args and args[-1] <= 0.0):
        return None
    with np.errstate(all="ignore"):
        value = float(fn(*args))
    return value if np.isfinite(value) else None


def _hole_warnings(tag, h, b_toe, b_top, b_min, stem) -> list[str]:
    out = []
    if not (b_toe > 0.0 and b_top > 0.0):
        return [
            f"{tag}: no burden in front of the hole (toe {b_toe:.2f} m, charge top {b_top:.2f} m)"
        ]
    lo, hi = BURDEN_DIAMETERS
    if not lo <= b_toe / h.diameter <= hi:
        out.append(
            f"{tag}: burden at the toe is {b_toe / h.diameter:.0f} hole diameters "
            f"(typical {lo:g}-{hi:g})"
        )
    if stem and stem / b_top < MIN_STEMMING_RATIO:
        out.append(
            f"{tag}: stemming is {stem / b_top:.2f} x the burden at the charge top "
            f"(< {MIN_STEMMING_RATIO}: venting and flyrock from the collar likely)"
        )
    if not stem:
        out.append(f"{tag}: no stemming")
    lo, hi = SUBDRILL_RATIO
    if h.subdrill is not None and not lo <= h.subdrill / b_toe <= hi:
        out.append(
            f"{tag}: subdrill is {h.subdrill / b_toe:.2f} x the toe burden (typical {lo:g}-{hi:g})"
        )
    if b_min < MIN_CHARGE_BURDEN_DIAMETERS * h.diameter:
        out.append(
            f"{tag}: the charge comes within {b_min:.2f} m of the face "
            f"(< {MIN_CHARGE_BURDEN_DIAMETERS:g} hole diameters): blow-out and "
            "flyrock likely"
        )
    return out
