"""Rules across fields: dimensions agree, holes lie in the rock, decks fit in their hole and
do not overlap, primers sit in explosive, materials exist and suit their slot."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rockblast.design.geometry import polygon_boundary_distance
from rockblast.errors import InputError, InputErrors

# Material kinds each slot accepts (kinds of rockblast.materials.library.material_kind).
EXPLOSIVE = ("explosive",)
# "bonded" (bonded-particle DEM micro-parameters) is no SPH or FEM material: it has no EOS
# nor strength there, so a bench design refuses it (a [section] design takes it).
ROCK = ("rock", "concrete", "soil")
STEMMING = ("stemming", "soil")
AIR = ("air",)
INFILL = ("rock", "soil", "stemming", "concrete", "air")

_EPS = 1e-6  # m: touching intervals are fine, overlaps by more than this are not
_AXIS_SAMPLES = 201


def semantic_errors(design) -> list[InputError]:
    errors = _dimensions(design)
    if errors:  # the geometric rules below need consistent coordinates
        return errors + _materials(design)
    for check in (_holes, _symmetry, _monitors, _materials):
        errors.extend(check(design))
    return errors


def _fmt(p) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in np.atleast_1d(p)) + ") m"


def _dimensions(d) -> list[InputError]:
    errs, dim = [], d.dimension
    if dim == 3 and d.bench.width is None:
        errs.append(InputError("bench.width", None, "a 3D domain needs its width along z"))
    if dim == 2 and d.bench.width is not None:
        errs.append(
            InputError(
                "bench.width",
                d.bench.width,
                "a 2D section has no width; use bench.spacing for the out-of-plane hole spacing",
            )
        )

    errs += _charge_scaling(d)

    def need(path, point):
        if point is not None and len(point) != dim:
            errs.append(InputError(path, point, f"expected {dim} coordinates for a {dim}D design"))

    for i, h in enumerate(d.holes):
        need(f"holes[{i}].collar", h.collar)
        if dim == 2 and not np.isclose(np.sin(np.radians(h.azimuth)), 0.0, atol=1e-9):
            errs.append(
                InputError(
                    f"holes[{i}].azimuth",
                    h.azimuth,
                    "a 2D section holds holes in its x-y plane: azimuth must "
                    "be 0 (towards the face) or 180 (into the rock)",
                )
            )
    for i, j in enumerate(d.rock.joints):
        need(f"rock.joints[{i}].point", j.point)
        if dim == 2 and not np.isclose(np.sin(np.radians(j.dip_direction)), 0.0, atol=1e-9):
            errs.append(
                InputError(
                    f"rock.joints[{i}].dip_direction",
                    j.dip_direction,
                    "in 2D a joint dips towards 0 (the face) or 180",
                )
            )
    for i, inc in enumerate(d.rock.inclusions):
        if dim == 2 and inc.z_range is not None:
            errs.append(
                InputError(
                    f"rock.inclusions[{i}].z_range", inc.z_range, "z_range is for 3D designs"
                )
            )
    for i, m in enumerate(d.monitors):
        for key in ("position", "start", "end"):
            need(f"monitors[{i}].{key}", getattr(m, key, None))
    return errs


def _charge_scaling(d) -> list[InputError]:
    """A 2D section stands for a row of holes: by default its charge is the row's real one,
    ρπd²/(4S) per metre of thickness, which needs the hole spacing S."""
    b = d.bench
    if d.dimension == 2 and b.charge_scaling is None and b.spacing is None:
        return [
            InputError(
                "bench.charge_scaling",
                None,
                "a 2D section stands for a row of holes: give bench.spacing (the hole "
                "spacing along the row; the section then holds the row's real charge, "
                "charge_scaling = 'equivalent_energy', the default) or state "
                "charge_scaling = 'slot' (the whole hole's charge in a slot along the row, "
                "about 4S/(πd) times the row's charge)",
            )
        ]
    wrong = _SCALING_ELSEWHERE.get((d.dimension, b.charge_scaling))
    return [] if wrong is None else [InputError("bench.charge_scaling", b.charge_scaling, wrong)]


# a charge scaling of the other dimension: why it does not apply
_SCALING_ELSEWHERE = {
    (2, "equivalent_cavity"): "applies to 3D designs (a 2D section dilutes its charge with "
    "'equivalent_energy')",
    (3, "equivalent_energy"): "applies to 2D plane-strain sections (a 3D design models the "
    "holes themselves)",
}


def _holes(d) -> list[InputError]:
    errs: list[InputError] = []
    names = [h.name for h in d.holes if h.name]
    for i, h in enumerate(d.holes):
        p = f"holes[{i}]"
        if h.name and names.count(h.name) > 1:
            errs.append(InputError(f"{p}.name", h.name, "hole names must be unique"))
        if len(h.collar) != d.dimension:
            continue
        errs += _hole_in_rock(d, h, p)
        errs += _hole_fill(h, p)
        if h.charge.diameter is not None and h.charge.diameter > h.diameter:
            errs.append(
                InputError(
                    f"{p}.charge.diameter",
                    h.charge.diameter,
                    f"wider than the hole ({h.diameter:g} m)",
                )
            )
    return errs


def _hole_in_rock(d, h, p: str) -> list[InputError]:
    if d.dimension == 3 and not (-_EPS <= h.collar[2] <= float(d.bench.width) + _EPS):
        return [
            InputError(
                f"{p}.collar",
                h.collar,
                f"z = {h.collar[2]:.3f} m is outside the domain's width "
                f"0 to {float(d.bench.width):.3f} m (bench.width)",
            )
        ]
    if not d.in_rock(h.collar)[0]:
        dist = float(polygon_boundary_distance([h.collar[:2]], d.bench.outline)[0])
        return [
            InputError(
                f"{p}.collar",
                h.collar,
                f"the collar {_fmt(h.collar)} is outside the rock "
                f"({dist:.3f} m from its surface in the x-y section)",
            )
        ]
    s = np.linspace(0.0, h.length, _AXIS_SAMPLES)
    out = ~d.in_rock(h.point_at(s))
    if not out.any():
        return []
    k = int(np.argmax(out))
    if out[-1] and out[k:].all():
        return [
            InputError(
                f"{p}.length",
                h.length,
                f"the hole leaves the rock at depth {s[k]:.2f} m, point "
                f"{_fmt(h.point_at(s[k])[0])}: too long or wrongly inclined",
            )
        ]
    last = k + int(np.argmax(~out[k:]))
    return [
        InputError(
            f"{p}.inclination",
            h.inclination,
            f"the hole runs through open air between depths {s[k]:.2f} m and "
            f"{s[last]:.2f} m (it crosses the free face)",
        )
    ]


def symmetry_planes(d) -> list[float]:
    """z of the 3D domain's mirror planes: side_min (z = 0) and side_max (z = width)."""
    b = d.boundaries
    planes = [0.0] if b.side_min.kind == "symmetry" else []
    return planes + ([float(d.bench.width)] if b.side_max.kind == "symmetry" else [])


def _symmetry(d) -> list[InputError]:
    """A 3D slice between mirror planes stands for the row its mirrors make.

    * A plane may hold a hole's axis (the slice then models half of that hole) or stay
      clear of the hole; one that cuts a hole off its axis would mirror a lopsided charge
      into a wider, wrong one.
    * With both sides mirrors the holes repeat along z with period 2·width (a hole at z
      has images at ±z + 2k·width); where ``bench.spacing`` is given, every row of holes
      (holes with one collar x, y) and its images must be evenly spaced at it.
    """
    if d.dimension != 3 or d.bench.width is None:
        return []
    planes, errs = symmetry_planes(d), []
    for i, h in enumerate(d.holes):
        if len(h.collar) != 3 or h.length is None:
            continue
        z = h.axis_points(_AXIS_SAMPLES)[:, 2]
        a = 0.5 * h.diameter
        for zp in planes:
            gap = np.abs(z - zp)
            if gap.min() < a - _EPS and gap.max() > _EPS:
                errs.append(
                    InputError(
                        f"holes[{i}].collar",
                        h.collar,
                        f"the symmetry plane z = {zp:g} m cuts the hole off its axis (the "
                        f"axis is {gap.min():.3f}–{gap.max():.3f} m from it, the hole's "
                        f"radius {a:.3f} m): put the axis on the plane (the slice then "
                        f"holds half the hole) or move the hole clear of it",
                    )
                )
    S = d.bench.spacing
    if S is None or len(planes) < 2 or errs:
        return errs
    period = 2.0 * float(d.bench.width)
    rows: dict[tuple, list[float]] = {}
    for h in d.holes:
        if len(h.collar) == 3:
            rows.setdefault((round(h.collar[0], 6), round(h.collar[1], 6)), []).append(h.collar[2])
    for zs in rows.values():
        images = np.concatenate([np.mod(zs, period), np.mod(-np.asarray(zs), period)])
        images = np.unique(np.round(images, 6) % round(period, 6))
        gaps = np.diff(np.concatenate([images, [images[0] + period]]))
        if np.ptp(gaps) > 1e-6 * period or abs(gaps[0] - float(S)) > 1e-6 * float(S):
            spacing = ", ".join(f"{g:.3f}" for g in gaps)
            errs.append(
                InputError(
                    "bench.spacing",
                    S,
                    f"the symmetry planes z = 0 and z = {float(d.bench.width):g} m repeat "
                    f"the holes at z = {', '.join(f'{v:g}' for v in zs)} m with spacings "
                    f"{spacing} m along the row, not {float(S):g} m: make the width half "
                    f"the spacing with the holes on a plane, or the spacing with them "
                    f"midway",
                )
            )
    return errs


def _hole_fill(h, p: str) -> list[InputError]:
    errs: list[InputError] = []
    c, L = h.charge, h.length
    stem = h.stemming.length if h.stemming else 0.0
    if c.length is not None and c.length + stem > L + _EPS:
        what = (
            f"charge ({c.length:g} m) plus stemming ({stem:g} m) = {c.length + stem:g} m"
            if stem
            else f"charge ({c.length:g} m)"
        )
        return [
            InputError(f"{p}.charge.length", c.length, f"{what} is longer than the hole ({L:g} m)")
        ]
    parts = [
        (f"{p}.charge.decks[{k}]", dk.top, dk.bottom_depth, "explosive deck")
        for k, dk in enumerate(c.decks)
    ]
    if c.length is not None:
        parts.append((f"{p}.charge.length", L - c.length, L, "charge"))
    if h.stemming is not None:
        parts.append((f"{p}.stemming.length", 0.0, stem, "stemming"))
    parts += [
        (f"{p}.air_decks[{k}]", a.top, a.bottom_depth, "air deck")
        for k, a in enumerate(h.air_decks)
    ]
    parts += [
        (f"{p}.stemming_decks[{k}]", a.top, a.bottom_depth, "stemming deck")
        for k, a in enumerate(h.stemming_decks)
    ]
    for path, _top, bot, what in parts:
        if bot > L + _EPS:
            errs.append(
                InputError(
                    path, bot, f"{what} reaches depth {bot:g} m, below the hole bottom ({L:g} m)"
                )
            )
    parts.sort(key=lambda q: q[1])
    for a, b in zip(parts, parts[1:], strict=False):
        if b[1] < a[2] - _EPS:
            errs.append(
                InputError(
                    b[0],
                    [b[1], b[2]],
                    f"{b[3]} {b[1]:g}-{b[2]:g} m overlaps {a[3]} {a[1]:g}-{a[2]:g} m ({a[0]})",
                )
            )
    errs += _primers(h, p)
    return errs


def _primers(h, p: str) -> list[InputError]:
    errs = []
    decks = h.explosive_intervals()
    listing = ", ".join(f"{t:g}-{b:g} m" for t, b, _ in decks)
    for j, pr in enumerate(h.primers):
        if pr.deck is not None and pr.deck >= len(decks):
            errs.append(
                InputError(
                    f"{p}.primers[{j}].deck",
                    pr.deck,
                    f"the hole has {len(decks)} explosive deck(s)",
                )
            )
        elif pr.depth is not None and not any(
            t - _EPS <= pr.depth <= b + _EPS for t, b, _ in decks
        ):
            errs.append(
                InputError(
                    f"{p}.primers[{j}].depth",
                    pr.depth,
                    f"primer is not inside an explosive deck ({listing})",
                )
            )
    return errs


def _monitors(d) -> list[InputError]:
    errs = []
    lo, hi = d.domain_box()
    names = [m.name for m in d.monitors]
    for i, m in enumerate(d.monitors):
        if names.count(m.name) > 1:
            errs.append(InputError(f"monitors[{i}].name", m.name, "monitor names must be unique"))
        if getattr(m, "face_height", None) is not None and not 0 <= m.face_height <= d.bench.height:
            errs.append(
                InputError(
                    f"monitors[{i}].face_height",
                    m.face_height,
                    f"must lie on the face, between 0 and {d.bench.height:g} m",
                )
            )
        for key in ("position", "start", "end"):
            pt = getattr(m, key, None)
            if pt is None or len(pt) != d.dimension:
                continue
            if np.any(np.asarray(pt) < lo - 1e-9) or np.any(np.asarray(pt) > hi + 1e-9):
                errs.append(
                    InputError(
                        f"monitors[{i}].{key}", pt, f"outside the domain {_fmt(lo)} to {_fmt(hi)}"
                    )
                )
    return errs


def material_slots(d):
    """(field path, material name, accepted kinds) for every material the design names."""
    yield "rock.material", d.rock.material, ROCK
    for i, x in enumerate(d.rock.layers):
        yield f"rock.layers[{i}].material", x.material, ROCK
    for i, x in enumerate(d.rock.inclusions):
        yield f"rock.inclusions[{i}].material", x.material, ROCK
    for i, x in enumerate(d.rock.joints):
        yield f"rock.joints[{i}].material", x.material, INFILL
    for i, h in enumerate(d.holes):
        p = f"holes[{i}]"
        yield f"{p}.charge.explosive", h.charge.explosive, EXPLOSIVE
        for k, dk in enumerate(h.charge.decks):
            if dk.explosive is not None:
                yield f"{p}.charge.decks[{k}].explosive", dk.explosive, EXPLOSIVE
        if h.stemming is not None:
            yield f"{p}.stemming.material", h.stemming.material, STEMMING
        for k, a in enumerate(h.air_decks):
            yield f"{p}.air_decks[{k}].material", a.material or "air", AIR
        for k, a in enumerate(h.stemming_decks):
            if a.material is None and h.stemming is None:
                yield f"{p}.stemming_decks[{k}].material", None, STEMMING
            else:
                yield (
                    f"{p}.stemming_decks[{k}].material",
                    a.material or h.stemming.material,
                    STEMMING,
                )


def _materials(d) -> list[InputError]:
    from rockblast.materials.library import material_kind, material_names

    errs = []
    files = tuple(d.materials.library)
    for i, f in enumerate(files):
        if not Path(f).is_file():
            errs.append(InputError(f"materials.library[{i}]", f, "no such file"))
    if errs:
        return errs
    try:
        known = set(material_names(files))
    except (InputError, InputErrors) as exc:
        return [InputError("materials.library", list(files), f"cannot read: {exc}")]
    kinds: dict[str, str] = {}
    for path, name, accepted in material_slots(d):
        if name is None:
            errs.append(
                InputError(path, None, "give a material (the hole has no stemming to take it from)")
            )
            continue
        if name not in known:
            errs.append(
                InputError(
                    path,
                    name,
                    "not in the material library (see "
                    "`rockblast materials`)" + _closest(name, known),
                )
            )
            continue
        kind = kinds.setdefault(name, material_kind(name, files))
        if kind == "bonded":
            why = (
                "is a bonded-particle (DEM) material, which an SPH or FEM region cannot "
                "take (no EOS or strength); model it as a [section] design (docs/design-format.md)"
            )
            errs.append(InputError(path, name, why))
        elif kind not in accepted:
            errs.append(
                InputError(
                    path, name, f"is a {kind} material; this slot takes {' or '.join(accepted)}"
                )
            )
    return errs


def _closest(name: str, known) -> str:
    from rockblast.errors import did_you_mean

    return did_you_mean(name, sorted(known))
