"""``rockblast check DESIGN.toml``: validate a design and print its derived quantities."""

from __future__ import annotations

import click

from rockblast.cli.common import emit, handle_errors, json_option

# (json key, label, factor to the shown unit, format) in the order printed.
_ROWS = [
    ("diameter_m", "hole diameter [mm]", 1e3, ".1f"),
    ("length_m", "hole length [m]", 1.0, ".2f"),
    ("inclination_deg", "inclination from vertical [deg]", 1.0, ".1f"),
    ("subdrill_m", "subdrill [m]", 1.0, ".2f"),
    ("burden_toe_m", "burden at toe (horizontal) [m]", 1.0, ".2f"),
    ("burden_m", "burden to earlier hole [m]", 1.0, ".2f"),
    ("burden_mean_m", "mean burden over bench height [m]", 1.0, ".2f"),
    ("burden_charge_top_m", "burden at charge top [m]", 1.0, ".2f"),
    ("burden_charge_min_m", "min burden along charge [m]", 1.0, ".2f"),
    ("burden_to_diameter", "toe burden / hole diameter [-]", 1.0, ".1f"),
    ("charge_length_m", "charge length [m]", 1.0, ".2f"),
    ("charge_diameter_m", "charge diameter [mm]", 1e3, ".1f"),
    ("charge_per_metre_kg_m", "charge per metre [kg/m]", 1.0, ".3f"),
    ("charge_mass_kg", "charge mass [kg]", 1.0, ".2f"),
    ("section_charge_kg_per_m", "2D slot charge rho d L [kg/m thick]", 1.0, ".2f"),
    ("section_charge_modelled_kg_per_m", "2D section charge, modelled [kg/m]", 1.0, ".2f"),
    ("row_charge_kg_per_m", "real row's charge Q/S [kg/m]", 1.0, ".2f"),
    ("section_to_row_charge", "modelled / real row's charge [-]", 1.0, ".2f"),
    ("stemming_length_m", "stemming length [m]", 1.0, ".2f"),
    ("stemming_ratio", "stemming / burden at charge top [-]", 1.0, ".2f"),
    ("subdrill_ratio", "subdrill / toe burden [-]", 1.0, ".2f"),
    ("rock_volume_m3", "rock volume broken [m3]", 1.0, ".2f"),
    ("powder_factor_kg_m3", "powder factor [kg/m3]", 1.0, ".3f"),
    ("delay_s", "delay [ms]", 1e3, ".1f"),
]
_SCALING = {
    "slot": "the whole hole's charge in a slot along the row",
    "equivalent_energy": "the slot diluted to the real row's charge",
}
_COLUMNS = 6
_PROFILE_HOLES = 3


def _cell(value, factor: float, fmt: str) -> str:
    if value is None:
        return "-"
    return format(value * factor, fmt)


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:,.1f} h"


def _human(r: dict) -> None:
    echo = click.echo
    names = r["hole_names"]
    echo(f"Design '{r['design']}': {r['dimension']}D {r['kind']}, {len(names)} hole(s)")
    face = f", face {r['face_angle_deg']:.1f} deg" if r["face_angle_deg"] is not None else ""
    echo(
        f"  height {r['bench_height_m']:.2f} m{face}, spacing {r['spacing_m']:.2f} m"
        + (" (assumed)" if r["spacing_assumed"] else "")
    )
    if r.get("charge_scaling"):
        echo(f"  2D charge scaling: {r['charge_scaling']} ({_SCALING[r['charge_scaling']]})")
    width = max(len(lbl) for _, lbl, _, _ in _ROWS) + 2
    for start in range(0, len(names), _COLUMNS):
        block = names[start : start + _COLUMNS]
        echo("")
        echo("".ljust(width) + "".join(f"{n:>11}" for n in block))
        for key, label, factor, fmt in _ROWS:
            values = r.get(key)
            if values is None or all(v is None for v in values):
                continue
            cells = values[start : start + _COLUMNS]
            echo(label.ljust(width) + "".join(f"{_cell(v, factor, fmt):>11}" for v in cells))
    for name, prof in list(zip(names, r["burden_profile"], strict=False))[:_PROFILE_HOLES]:
        echo("")
        echo(f"Burden along the charge of {name} (shortest distance to the face):")
        echo(f"{'depth [m]':>12}{'elevation [m]':>15}{'burden [m]':>12}{'horizontal [m]':>16}")
        for k in range(0, len(prof["depth_m"]), 5):
            echo(
                f"{prof['depth_m'][k]:12.2f}{prof['elevation_m'][k]:15.2f}"
                f"{prof['burden_m'][k]:12.2f}{prof['burden_horizontal_m'][k]:16.2f}"
            )
    if len(r["burden_profile"]) > _PROFILE_HOLES:
        echo("(burden profiles of the other holes: --json)")
    echo("")
    echo(
        f"total charge {r['total_charge_mass_kg']:.2f} kg, rock volume "
        f"{r['total_rock_volume_m3']:.2f} m3, powder factor "
        f"{r['powder_factor_total_kg_m3']:.3f} kg/m3"
    )
    refine = (
        f", {r['refinement_spacing_m'] * 1e3:.0f} mm near charges"
        if r["refinement_spacing_m"]
        else ""
    )
    echo(
        f"resolution '{r['resolution_preset']}': {r['particle_spacing_m'] * 1e3:.1f} mm"
        f"{refine}, about {r['particle_count_estimate']:,} rock particles; end time "
        f"{r['end_time_s'] * 1e3:.1f} ms"
    )
    have = r["machine_memory_bytes"]
    echo(
        f"estimate: {r['memory_estimate_bytes'] / 2**30:.2f} GiB of memory"
        + (f" (this machine {have / 2**30:.0f} GiB)" if have else "")
        + f", {r['step_count_estimate']:,} steps of {r['time_step_estimate_s'] * 1e6:.2g} us, "
        f"about {_duration(r['run_time_estimate_s'])} on {r['cores']} core(s)"
    )
    for note in r["notes"]:
        echo(f"note: {note}")
    for w in r["warnings"]:
        echo(f"warning: {w}")


@click.command("check")
@click.argument("design", type=click.Path(dir_okay=False))
@click.option("--preset", default=None, help="Named resolution preset (e.g. quick).")
@json_option
@handle_errors
def check(design: str, preset: str | None, as_json: bool) -> None:
    """Validate DESIGN.toml and print its derived blast quantities (writes no file)."""
    from rockblast.design import blast_summary, load_design
    from rockblast.design.resources import require_fits

    d = load_design(design, preset=preset)
    from rockblast.design.section import SectionDesign, section_summary

    if isinstance(d, SectionDesign):  # a bonded-particle section: its own short summary
        emit(section_summary(d), as_json, _human_section)
        return
    if preset is None:  # a preset was checked by load_design (Design.at_resolution)
        require_fits(d)
    emit(with_section_charge(d, blast_summary(d, preset=preset or "default")), as_json, _human)


def _human_section(r: dict) -> None:
    echo = click.echo
    echo(
        f"Design '{r['design']}': bonded-particle section {r['width_m']:g} m x "
        f"{r['height_m']:g} m (scale {r['scale']:g}), preset '{r['resolution_preset']}'"
    )
    for lay in r["layers"]:
        band = f"y {lay['bottom_m']:g}-{lay['top_m']:g} m"
        echo(f"  layer {lay['name'] or '-'}: {lay['material']}, {band}")
    for h in r["holes"]:
        c = ", ".join(f"{v:g}" for v in h["center_m"])
        echo(
            f"  hole {h['name'] or '-'}: ({c}) m, radius {h['radius_m'] * 1e3:.0f} mm, delay "
            f"{h['delay_s'] * 1e3:g} ms, "
            + (
                f"peak {h['peak_Pa'] / 1e6:g} MPa"
                if h["peak_Pa"] is not None
                else "peak from its charge (at build)"
            )
        )
    echo(f"about {r['disc_count_estimate']:,} discs; end time {r['end_time_s'] * 1e3:g} ms")


def with_section_charge(design, summary: dict) -> dict:
    """The summary with the 2D charge scaling, the modelled section charge and the real
    row's (design.checks.section_charge); its warnings join the summary's."""
    from rockblast.design.scaling import section_charge

    extra = section_charge(design, summary)
    warns = extra.pop("warnings", [])
    out = {**summary, **extra}
    out["warnings"] = list(summary["warnings"]) + warns
    return out


def register(group: click.Group) -> None:
    group.add_command(check)
