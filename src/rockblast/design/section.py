"""A plane section of bonded-particle rock blasted from holes normal to it: the design of
the bonded-particle DEM (docs/dem.md, "The double-hole case"; the Cui, Liu, Xie & Qian
2023 PFC2D model of cases.md §4).

A design file with a ``[section]`` table is a :class:`SectionDesign` (design/load.py picks
it): a ``width`` × ``height`` rectangle (x right, y up, origin at its lower left corner)
normal to the holes, horizontal rock ``layers`` listed from the top down with their
``thickness`` (soft over hard: the first layer's thickness is H_S), each a bonded material
of the library (kind "bonded") whose micro-parameters a ``[section.layers.bonded]`` table
may override; the holes as circles in the plane with their pressure history and delay; the
in-situ stress installed by servo walls. ``[packing]`` sets the specimen genesis,
``[resolution]`` the disc radii (and a geometric ``scale`` for quick presets), ``[run]``
the blast's duration and outputs.

ASSUMED, ``pressure_scale`` (a preset's, default 1): every hole's peak pressure times it. A
section shrunk with holes of the design's size takes (1/scale)² more blast energy per area
of rock than the design; the paper's 4 GPa throws a 3 m × 2 m block apart (every bond
broken by 1 ms, discs at 500 m/s, measured), so a quick preset lowers the pressure too.

ASSUMED, ``scale`` (a preset's, default 1): every length of the section but the holes'
radii (width, height, layer thicknesses, hole centres) and every time (pulse periods,
delays, run times) multiplied by it, the pressures kept: the wave crossing the block in
the same fraction of the pulse as at full size (c ΔT/L kept), the holes as big as the
design's against coarser discs. It is how tests/test_dem_blast_model.py shrinks the
paper's 10 m block to 1.2 m; a scaled run is a quick look, not the design's answer.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BeforeValidator, Field, model_validator

from rockblast.design.quantities import (
    ExplosiveDensity,
    Fraction,
    Length,
    Model,
    PositiveLength,
    PositiveTime,
    Time,
    quantity,
    unknown_preset,
)
from rockblast.design.schema import MaterialsConfig
from rockblast.errors import InputError, InputErrors, did_you_mean

Pressure = quantity("pressure")
PositivePressure = quantity("pressure", lambda x: _check(x > 0.0, x, "must be positive"))
PositiveSpeed = quantity("velocity", lambda x: _check(x > 0.0, x, "must be positive"))
Angle = quantity("angle")
PositiveNumber = quantity("dimensionless", lambda x: _check(x > 0.0, x, "must be positive"))
NonNegNumber = quantity("dimensionless", lambda x: _check(x >= 0.0, x, "must not be negative"))

# Bond parameter bounds refused outside (docs/design-format.md): a radius multiplier λ̄
# above 1 makes a bond wider than the smaller disc (P&C 2004 use 1), a friction angle of
# 90° or more is no Coulomb law, local damping ≥ 1 reverses the force.
RADIUS_MULTIPLIER = (1e-3, 1.0)


def _check(ok: bool, x: float, why: str) -> float:
    from rockblast.design.quantities import fail

    if not ok:
        raise fail(why)
    return x


def _dimension(v):
    return {"2d": 2, "3d": 3}.get(v.lower(), v) if isinstance(v, str) else v


class BondOverrides(Model):
    """Micro-parameters replacing the library material's (rockblast.materials.bonded
    names; each optional), and the bond radius multiplier λ̄."""

    effective_modulus: PositivePressure | None = None
    stiffness_ratio: PositiveNumber | None = None
    friction: NonNegNumber | None = None
    bond_modulus: PositivePressure | None = None
    bond_stiffness_ratio: PositiveNumber | None = None
    tensile_strength: PositivePressure | None = None
    cohesion: PositivePressure | None = None
    friction_angle: Angle | None = None
    radius_multiplier: PositiveNumber | None = None

    @model_validator(mode="after")
    def _ranges(self) -> BondOverrides:
        if self.friction_angle is not None and not 0.0 <= self.friction_angle < 90.0:
            raise InputError("friction_angle", self.friction_angle, "must lie in [0°, 90°)")
        lo, hi = RADIUS_MULTIPLIER
        if self.radius_multiplier is not None and not lo <= self.radius_multiplier <= hi:
            raise InputError(
                "radius_multiplier", self.radius_multiplier, f"must lie between {lo:g} and {hi:g}"
            )
        return self


class SectionLayer(Model):
    """A horizontal band of bonded rock. ``thickness`` (m; the last layer may leave it out
    and fill the rest of the section); ``modulus``, ``poisson`` the macroscopic E, ν of
    the bonded assembly (a uniaxial test of the material, docs/dem.md) for its viscous
    boundary's wave speeds."""

    name: str = ""
    material: str
    thickness: PositiveLength | None = None
    modulus: PositivePressure
    poisson: Fraction
    bonded: BondOverrides = BondOverrides()


class HoleCharge(Model):
    """The explosive in a hole, for a peak pressure from Cui et al.'s (2023) formulas:
    ``density`` ρ0, ``vod`` D, ``charge_radius`` (default: the hole's: a coupled charge)
    and ``n`` (the pressure rise as decoupled products strike the wall, 8–11 in the paper;
    ASSUMED default 10, the middle of that range)."""

    density: ExplosiveDensity
    vod: PositiveSpeed
    charge_radius: PositiveLength | None = None
    n: Annotated[float, Field(ge=8.0, le=11.0)] = 10.0


class HolePressure(Model):
    """The borehole pressure history: ``shape`` "cosine" P(t) = (Pm/2)(1 − cos 2πt/ΔT)
    over 0 ≤ t ≤ ΔT (Cui et al. 2023), ``period`` ΔT, and either the ``peak`` Pm or the
    hole's ``charge`` (HoleCharge), from which the assembly takes Pm: coupled
    P = (ρ0D²/4)·2/(1 + ρ0D/(ρ_r c_p)) with the hole's layer's bulk density and P-wave
    speed, decoupled P = (1/8)ρ0D²(V_c/V_b)³ n with V_c/V_b = (r_c/r_b)²
    (rockblast.empirical.borehole)."""

    shape: Literal["cosine"] = "cosine"
    peak: PositivePressure | None = None
    charge: HoleCharge | None = None
    period: PositiveTime

    @model_validator(mode="after")
    def _one_peak(self) -> HolePressure:
        if (self.peak is None) == (self.charge is None):
            raise InputError(
                "peak",
                self.peak,
                "give the peak pressure or the hole's charge (density, vod) to derive it, "
                "one of the two",
            )
        return self


class SectionHole(Model):
    """A blast hole normal to the section: ``center`` (x, y) in the section, ``radius``,
    ``delay`` (its pressure is P(t − delay)), ``loading`` "expansion" (matched particle
    expansion) or "pressure" (boundary discs), its ``pressure`` history."""

    name: str = ""
    center: list[Length] = Field(min_length=2, max_length=2)
    radius: PositiveLength
    delay: Time = 0.0
    loading: Literal["expansion", "pressure"] = "expansion"
    pressure: HolePressure


class Section(Model):
    """The plane section (module docstring): ``in_situ_stress`` one value (σ_h = σ_v) or
    [σ_h, σ_v], compression positive; ``thickness`` the discs' out-of-plane thickness."""

    width: PositiveLength
    height: PositiveLength
    thickness: PositiveLength = 1.0
    in_situ_stress: Pressure | list[Pressure] = 0.0
    layers: list[SectionLayer] = Field(min_length=1)
    holes: list[SectionHole] = Field(min_length=1)

    def stress_pair(self) -> tuple[float, float]:
        s = self.in_situ_stress
        return (float(s), float(s)) if not isinstance(s, list) else (float(s[0]), float(s[1]))


class Packing(Model):
    """Specimen genesis (rockblast.dem.specimen): target ``porosity``, ``seed``,
    ``locked_stress`` the contacts' mean stress the radii are relaxed to before bonding
    (P&C's σ0), ``blast_damping`` the local damping during the blast (ASSUMED 0: the
    dashpots take the waves), ``xi``, ``eta`` the dashpots' correction factors."""

    porosity: Annotated[float, Field(ge=0.1, lt=0.6)] = 0.16
    seed: int = 0
    locked_stress: PositivePressure = 1e6
    blast_damping: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.0
    xi: NonNegNumber = 1.0
    eta: NonNegNumber = 1.0


class SectionPreset(Model):
    """Disc radii uniform in [``r_min``, ``r_max``], the geometric ``scale`` and the factor
    ``pressure_scale`` on every hole's peak pressure (module docstring)."""

    r_min: PositiveLength
    r_max: PositiveLength
    scale: PositiveNumber = 1.0
    pressure_scale: PositiveNumber = 1.0

    @model_validator(mode="after")
    def _order(self) -> SectionPreset:
        if self.r_max < self.r_min:
            raise InputError("r_max", self.r_max, f"must be ≥ r_min ({self.r_min:g} m)")
        if self.scale > 1.0:
            raise InputError("scale", self.scale, "a preset shrinks the section (scale ≤ 1)")
        if self.pressure_scale > 1.0:
            raise InputError(
                "pressure_scale", self.pressure_scale, "a preset lowers the pressure (≤ 1)"
            )
        return self


class SectionResolution(SectionPreset):
    """The default radii and scale, and named presets (``[resolution.presets.quick]``)."""

    presets: dict[str, SectionPreset] = {}

    @model_validator(mode="after")
    def _names(self) -> SectionResolution:
        if "default" in self.presets:
            raise InputError(
                "presets.default", "default", "'default' is the base resolution; rename it"
            )
        return self

    def names(self) -> list[str]:
        return ["default", *self.presets]

    @property
    def loading(self) -> str:
        """The run identity's loading (io.runfolder.run_identity): each hole sets its own."""
        return "section"

    def preset(self, name: str = "default") -> SectionPreset:
        if name == "default":
            return SectionPreset(
                r_min=self.r_min,
                r_max=self.r_max,
                scale=self.scale,
                pressure_scale=self.pressure_scale,
            )
        if name not in self.presets:
            raise unknown_preset(name, self.names())
        return self.presets[name]


class SectionRun(Model):
    """The blast's ``end_time`` (from the first hole's t = 0) and ``output_interval``
    (snapshots and the energy books' rows)."""

    end_time: PositiveTime
    output_interval: PositiveTime


class SectionDesign(Model):
    """A blasted plane section of bonded-particle rock (module docstring)."""

    name: str = "section"
    description: str = ""
    dimension: Annotated[Literal[2], BeforeValidator(_dimension)] = 2
    section: Section
    packing: Packing = Packing()
    resolution: SectionResolution
    run: SectionRun
    materials: MaterialsConfig = MaterialsConfig()
    preset_name: str = Field(default="default", exclude=True)

    @model_validator(mode="after")
    def _geometry(self) -> SectionDesign:
        errors = section_errors(self) + layer_material_errors(self)
        if errors:
            raise InputErrors(errors)
        return self

    # -- what the DEM assembly reads ---------------------------------------------------
    @property
    def scale(self) -> float:
        return float(self.resolution.scale)

    def peak(self, i: int, derived: float | None = None) -> float | None:
        """Hole ``i``'s peak pressure at the preset (× its ``pressure_scale``): the given
        peak, else ``derived`` (the assembly's, from the hole's charge and its layer), else
        None (a charge's peak is known once the case is built)."""
        given = self.section.holes[i].pressure.peak
        pm = float(given) if given is not None else derived
        return None if pm is None else pm * float(self.resolution.pressure_scale)

    def hole_layer(self, i: int) -> int:
        """Index of the layer whose band holds hole ``i``'s centre (model coordinates)."""
        y = self.hole_centres()[i][1]
        bands = self.layer_bands()
        return next((k for k, (b, t) in enumerate(bands) if b <= y <= t), len(bands) - 1)

    def layer_bands(self) -> list[tuple[float, float]]:
        """(bottom, top) of each layer in model coordinates (y up, 0 at the bottom), in the
        file's order (top down), at the design's scale; the last fills the rest."""
        s, top, out = self.scale, self.section.height * self.scale, []
        for lay in self.section.layers:
            bottom = 0.0 if lay.thickness is None else top - lay.thickness * s
            out.append((max(bottom, 0.0), top))
            top = bottom
        if out:
            out[-1] = (0.0, out[-1][1])
        return out

    def hole_centres(self) -> list[tuple[float, float]]:
        s = self.scale
        return [(h.center[0] * s, h.center[1] * s) for h in self.section.holes]

    def box(self) -> tuple[float, float]:
        return self.section.width * self.scale, self.section.height * self.scale

    def firing_times(self, seed=None):
        import numpy as np

        return np.array([h.delay * self.scale for h in self.section.holes])

    def at_resolution(self, preset: str) -> SectionDesign:
        """The same design at a named preset (its radii and scale)."""
        p = self.resolution.preset(preset)  # unknown names: InputError, did you mean
        res = self.resolution.model_copy(
            update={
                "r_min": p.r_min,
                "r_max": p.r_max,
                "scale": p.scale,
                "pressure_scale": p.pressure_scale,
            }
        )
        out = self.model_copy(update={"resolution": res, "preset_name": preset})
        errors = section_errors(out, f"resolution.presets.{preset}" if preset != "default" else "")
        if errors:
            raise InputErrors(errors)
        return out

    def to_dict(self) -> dict:
        return self.model_dump(mode="json", by_alias=True, exclude_none=True)


def section_errors(d: SectionDesign, where: str = "") -> list[InputError]:
    """Rules across the section's fields (each error naming its field): the layers fit
    in the section, the holes lie inside it, inside one layer's reach and apart, the radii
    leave discs in each hole."""
    sec, res, errs = d.section, d.resolution, []
    given = [lay.thickness for lay in sec.layers if lay.thickness is not None]
    total = 0.0
    for i, lay in enumerate(sec.layers):
        if lay.thickness is None and i != len(sec.layers) - 1:
            errs.append(InputError(f"section.layers[{i}].thickness", None,
                                   "only the last layer may leave its thickness out"))  # fmt: skip
        if lay.thickness is not None:
            total += lay.thickness
            if total > sec.height * (1 + 1e-9):
                errs.append(
                    InputError(
                        f"section.layers[{i}].thickness",
                        lay.thickness,
                        f"the layers down to this one are {total:g} m thick, more than the "
                        f"section's height {sec.height:g} m",
                    )
                )
                break
    if len(given) == len(sec.layers) and total < sec.height * (1 - 1e-9) and not errs:
        why = f"the layers are {total:g} m thick, less than the section's height "
        why += f"{sec.height:g} m (leave the last one's out to fill it)"
        last = len(sec.layers) - 1
        errs.append(InputError(f"section.layers[{last}].thickness", total, why))
    for i, h in enumerate(sec.holes):
        cx, cy = h.center
        a = h.radius
        ch = h.pressure.charge
        if ch is not None and ch.charge_radius is not None and ch.charge_radius > a:
            errs.append(
                InputError(
                    f"section.holes[{i}].pressure.charge.charge_radius",
                    ch.charge_radius,
                    f"wider than the hole (radius {a:g} m)",
                )
            )
        if not (a < cx < sec.width - a and a < cy < sec.height - a):
            errs.append(
                InputError(
                    f"section.holes[{i}].center",
                    h.center,
                    f"the hole (radius {a:g} m) must lie inside the section "
                    f"0-{sec.width:g} m × 0-{sec.height:g} m",
                )
            )
        for j in range(i):
            o = sec.holes[j]
            gap = math.hypot(cx - o.center[0], cy - o.center[1]) - a - o.radius
            if gap <= 0.0:
                errs.append(
                    InputError(
                        f"section.holes[{i}].center",
                        h.center,
                        f"overlaps hole {o.name or j} (centres "
                        f"{math.hypot(cx - o.center[0], cy - o.center[1]):g} m apart, radii "
                        f"{a:g} + {o.radius:g} m)",
                    )
                )
    s = d.scale
    field = f"{where}.r_max" if where else "resolution.r_max"
    w, hgt = sec.width * s, sec.height * s
    at = f" at scale {s:g}" if s != 1.0 else ""
    for i, h in enumerate(sec.holes):  # the holes keep their radii at a preset's scale
        if not at:
            break
        cx, cy, a = h.center[0] * s, h.center[1] * s, h.radius
        inside = a < cx < w - a and a < cy < hgt - a
        apart = all(
            math.hypot(cx - o.center[0] * s, cy - o.center[1] * s) > a + o.radius
            for o in sec.holes[:i]
        )
        if not (inside and apart):
            why = "overlaps another hole" if inside else f"does not fit in {w:g} × {hgt:g} m"
            name = f"{where}.scale" if where else "resolution.scale"
            errs.append(InputError(name, s, f"hole {h.name or i} (radius {a:g} m){at} {why}"))
            break
    if min(w, hgt) < 6 * res.r_max:
        errs.append(InputError(field, res.r_max,
                               f"the section at scale {s:g} ({w:g} × {hgt:g} m) needs at least "
                               "6 discs across"))  # fmt: skip
    for i, h in enumerate(sec.holes):
        if h.radius < res.r_min:
            errs.append(
                InputError(
                    field.replace("r_max", "r_min"),
                    res.r_min,
                    f"larger than hole {h.name or i}'s radius {h.radius:g} m: no disc "
                    "would be inside it to load it",
                )
            )
    return errs


def layer_micro(d: SectionDesign, i: int) -> dict:
    """Layer ``i``'s micro-parameters: its library material's [bonded] table with the
    layer's overrides, and its density (SI; keys of rockblast.materials.bonded plus
    ``radius_multiplier`` and ``density``)."""
    from rockblast.materials.library import get_material

    lay = d.section.layers[i]
    mat = get_material(lay.material, tuple(d.materials.library))
    b = mat.bonded
    out = {k: float(getattr(b, k)) for k in type(b).UNITS}
    out["radius_multiplier"] = 1.0
    out.update(lay.bonded.model_dump(exclude_none=True))
    out["density"] = float(mat.density)
    return out


def layer_material_errors(d: SectionDesign) -> list[InputError]:
    """Each layer names a library material of kind "bonded" (an SPH or FEM rock has no
    bond micro-parameters for the DEM)."""
    from rockblast.materials.library import material_kind, material_names

    files = tuple(d.materials.library)
    try:
        known = set(material_names(files))
    except (InputError, InputErrors) as exc:
        return [InputError("materials.library", list(files), f"cannot read: {exc}")]
    errs = []
    for i, lay in enumerate(d.section.layers):
        path = f"section.layers[{i}].material"
        if lay.material not in known:
            why = "not in the material library (see `rockblast materials`)"
            errs.append(InputError(path, lay.material, why + did_you_mean(lay.material, known)))
            continue
        kind = material_kind(lay.material, files)
        if kind != "bonded":
            errs.append(InputError(path, lay.material, f"is a {kind} material; a section's "
                                   "layers take bonded-particle rock (kind bonded)"))  # fmt: skip
    return errs


def section_summary(d: SectionDesign) -> dict:
    """What `rockblast check` prints of a section design: the box, layer bands and holes at
    the preset's scale, and the discs a packing of porosity n holds, (1 − n) W H / (π r̄²)
    with r̄² = (r_min² + r_min r_max + r_max²)/3 (radii uniform in [r_min, r_max])."""
    w, h = d.box()
    r0, r1 = float(d.resolution.r_min), float(d.resolution.r_max)
    r2 = (r0 * r0 + r0 * r1 + r1 * r1) / 3.0
    return {
        "design": d.name,
        "kind": "section",
        "resolution_preset": d.preset_name,
        "width_m": w,
        "height_m": h,
        "scale": d.scale,
        "layers": [
            {"name": lay.name, "material": lay.material, "bottom_m": b, "top_m": t}
            for lay, (b, t) in zip(d.section.layers, d.layer_bands(), strict=True)
        ],
        "holes": [
            {
                "name": x.name,
                "center_m": list(c),
                "radius_m": x.radius,
                "delay_s": t0,
                "peak_Pa": d.peak(i),  # None: from the hole's charge, at build
            }
            for i, (x, c, t0) in enumerate(
                zip(d.section.holes, d.hole_centres(), d.firing_times(), strict=True)
            )
        ],  # fmt: skip
        "disc_count_estimate": int((1.0 - d.packing.porosity) * w * h / (math.pi * r2)),
        "end_time_s": float(d.run.end_time) * d.scale,
    }


def looks_like_section(data) -> bool:
    """Whether a raw design (dict) is a section design: it has a ``section`` table."""
    return isinstance(data, dict) and "section" in data


__all__ = [
    "BondOverrides",
    "HolePressure",
    "Packing",
    "Section",
    "SectionDesign",
    "SectionHole",
    "SectionLayer",
    "SectionPreset",
    "SectionResolution",
    "SectionRun",
    "looks_like_section",
    "section_errors",
]
