"""The blast design: every input a case builder needs, validated and in SI units."""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BeforeValidator, Field, model_validator

from rockblast.design import geometry as geo
from rockblast.design.control import (
    Boundaries,
    FarField,
    Monitor,
    Resolution,
    RunControl,
    Timing,
)
from rockblast.design.errors import _MISSING_HINT
from rockblast.design.holes import Hole, Segment
from rockblast.design.pattern import Pattern, expand
from rockblast.design.quantities import Model
from rockblast.design.schema import Bench, MaterialsConfig, RockMass
from rockblast.errors import InputError, InputErrors

# Collars and monitors may sit on the rock surface; this much numerical slack is allowed.
SURFACE_TOL_M = 1e-3
# |given subdrill - subdrill implied by length, inclination and bench height| allowed.
SUBDRILL_TOL_M = 0.05
_HOLE_FIELD = re.compile(r"^holes\[(\d+)\](.*)$")


def _dimension(v: Any) -> Any:
    return {"2d": 2, "3d": 3}.get(v.lower(), v) if isinstance(v, str) else v


class Design(Model):
    """A blast design. Build it from TOML (:func:`load_design`), a dict
    (:func:`design_from_dict`) or in code; all three validate the same way."""

    name: str = "design"
    description: str = ""
    dimension: Annotated[Literal[2, 3], BeforeValidator(_dimension)] = 2
    bench: Bench
    rock: RockMass
    holes: list[Hole] = Field(min_length=1)
    # The pattern the holes were generated from (design/pattern.py); to_dict writes the
    # holes, so it is left out there.
    pattern: Pattern | None = Field(default=None, exclude=True)
    timing: Timing = Timing()
    resolution: Resolution
    boundaries: Boundaries = Boundaries()
    far_field: FarField = FarField()
    run: RunControl
    monitors: list[Monitor] = []
    materials: MaterialsConfig = MaterialsConfig()

    @model_validator(mode="before")
    @classmethod
    def _holes_from_pattern(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        if data.get("pattern") is None:
            return data
        try:
            out = expand(data, _dimension(data.get("dimension", 2)))
        except (InputError, InputErrors) as exc:
            # the other sections do not depend on the pattern: their errors come too
            errs = exc.errors if isinstance(exc, InputErrors) else [exc]
            raise InputErrors(errs + _section_errors(data)) from None
        return {**out, "pattern": data["pattern"]}

    @model_validator(mode="after")
    def _complete(self) -> Design:
        from rockblast.design.checks import semantic_errors

        errors: list[InputError] = []
        holes = [self._resolve_length(i, h, errors) for i, h in enumerate(self.holes)]
        if errors:
            raise InputErrors(self._named(errors))
        # Completing derived fields of a frozen model in its own validator.
        self.__dict__["holes"] = holes
        errors = semantic_errors(self)
        if errors:
            raise InputErrors(self._named(errors))
        if self.bench.charge_scaling is None:  # the default: the row's real charge in 2D
            scaling = "equivalent_energy" if self.dimension == 2 else "slot"
            self.__dict__["bench"] = self.bench.model_copy(update={"charge_scaling": scaling})
        return self

    def _named(self, errors: list[InputError]) -> list[InputError]:
        """Errors of generated holes named after the pattern field that made them (once,
        listing the holes), not after a ``holes[i]`` that the file does not have."""
        if self.pattern is None:
            return errors
        merged: dict[tuple, tuple[InputError, list[str]]] = {}
        for e in errors:
            m = _HOLE_FIELD.match(e.field)
            if m is None:
                merged[(e.field, e.reason, id(e))] = (e, [])
                continue
            rest = m.group(2)
            field = "pattern" if rest in ("", ".collar") else f"pattern.hole{rest}"
            first, names = merged.setdefault((field, e.reason), (e, []))
            names.append(self.holes[int(m.group(1))].name or m.group(1))
        return [
            InputError(k[0], e.value, f"{e.reason} (hole {', '.join(names)})") if names else e
            for k, (e, names) in merged.items()
        ]

    def _resolve_length(self, i: int, h: Hole, errors: list[InputError]) -> Hole:
        """Fill ``length`` from ``subdrill`` or vice versa: vertical depth L cos i equals the
        collar height above the floor (y = 0) plus the subdrill."""
        cos_i = math.cos(math.radians(h.inclination))
        downward = cos_i > 1e-6 and self.bench.kind == "bench" and len(h.collar) >= 2
        y_c = h.collar[1]
        if h.length is None:
            if h.subdrill is None or not downward:
                why = (
                    "give the hole length"
                    if downward or h.subdrill is None
                    else "subdrill only defines the length of a downward bench hole; give length"
                )
                errors.append(InputError(f"holes[{i}].length", None, why))
                return h
            length = (y_c + h.subdrill) / cos_i
            if length <= 0.0:
                errors.append(
                    InputError(f"holes[{i}].subdrill", h.subdrill, "gives a hole of no length")
                )
                return h
            return h.model_copy(update={"length": length})
        if not downward:
            return h
        implied = h.length * cos_i - y_c
        if h.subdrill is not None and abs(implied - h.subdrill) > SUBDRILL_TOL_M:
            errors.append(
                InputError(
                    f"holes[{i}].subdrill",
                    h.subdrill,
                    f"disagrees with length, inclination and collar height, which give a "
                    f"subdrill of {implied:.3f} m (tolerance {SUBDRILL_TOL_M} m)",
                )
            )
            return h
        return h.model_copy(update={"subdrill": implied})

    # -- geometry for the case builder ------------------------------------------------
    def domain_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the modelled domain (x, y[, z])."""
        b = self.bench
        lo, hi = [b.x_back, b.y_bottom], [b.x_front, b.y_top]
        if self.dimension == 3:
            lo, hi = lo + [0.0], hi + [float(b.width)]
        return np.array(lo), np.array(hi)

    def rock_outline(self) -> np.ndarray:
        """Closed rock outline in the x–y section (extruded over the width in 3D)."""
        return self.bench.outline

    def in_rock(self, points, tol: float = SURFACE_TOL_M) -> np.ndarray:
        return geo.in_solid(points, self.bench.outline, self.bench.width, tol)

    def rock_material_at(self, points) -> np.ndarray:
        """Rock-mass material name at each point ("" outside the rock); later regions win:
        background, layers, inclusions, joints."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        out = np.full(len(p), "", dtype=object)
        inside = self.in_rock(p, tol=0.0)
        out[inside] = self.rock.material
        for layer in self.rock.layers:
            out[inside & (p[:, 1] >= layer.bottom) & (p[:, 1] < layer.top)] = layer.material
        for inc in self.rock.inclusions:
            sel = inside & geo.inside_polygon(p[:, :2], inc.polygon)
            if p.shape[1] == 3 and inc.z_range is not None:
                sel &= (p[:, 2] >= inc.z_range[0]) & (p[:, 2] <= inc.z_range[1])
            out[sel] = inc.material
        for j in self.rock.joints:
            n = geo.joint_normal(j.dip, j.dip_direction, p.shape[1])
            out[inside & geo.in_joint(p, j.point, n, j.aperture, j.spacing)] = j.material
        return out

    def charge_segments(self) -> list[tuple[int, Segment]]:
        """(hole index, explosive segment) over all holes."""
        return [(i, s) for i, h in enumerate(self.holes) for s in h.charge_segments()]

    def primer_positions(self) -> dict[str, np.ndarray]:
        """All primers: ``hole`` index, ``position`` (n, dim), ``depth`` and nominal
        ``delay`` (s), ``deck`` index."""
        rows = [(i, p) for i, h in enumerate(self.holes) for p in h.primer_points()]
        return {
            "hole": np.array([i for i, _ in rows], dtype=int),
            "position": np.array([p.position for _, p in rows]),
            "depth": np.array([p.depth for _, p in rows]),
            "delay": np.array([p.delay for _, p in rows]),
            "deck": np.array([p.deck for _, p in rows], dtype=int),
        }

    def firing_times(self, seed: int | None = None) -> np.ndarray:
        """Primer firing times with detonator scatter, in the order of primer_positions."""
        return self.timing.firing_times(self.primer_positions()["delay"], seed)

    def monitor_points(self) -> dict[str, np.ndarray]:
        """Monitor name -> point (dim,) for points and cluster centres, (count, dim) lines."""
        out = {}
        for m in self.monitors:
            if m.kind == "line":
                out[m.name] = m.points()
            elif m.kind == "cluster" and m.face_height is not None:
                x = float(self.bench.face_x_at(m.face_height))
                c = [x, m.face_height]
                if self.dimension == 3:
                    c.append(m.z if m.z is not None else 0.5 * float(self.bench.width))
                out[m.name] = np.array(c)
            else:
                out[m.name] = np.asarray(m.position, dtype=float)
        return out

    def at_resolution(self, preset: str) -> Design:
        """The same design with the base resolution replaced by a named preset."""
        p = self.resolution.preset(preset)  # unknown names: InputError, did you mean
        res = self.resolution.model_copy(
            update={"spacing": p.spacing, "refinement": p.refinement, "loading": p.loading}
        )
        out = self.model_copy(update={"resolution": res})
        from rockblast.design.resources import require_fits

        # Refused here, before a run folder or a particle exists (design/resources.py).
        require_fits(
            out,
            "resolution.spacing" if preset == "default" else f"resolution.presets.{preset}.spacing",
        )
        return out

    def to_dict(self) -> dict:
        """Plain SI dict (TOML/JSON-ready) that :func:`design_from_dict` reads back."""
        return self.model_dump(mode="json", by_alias=True, exclude_none=True)


_MISSING_HINT[(Design, "holes")] = ": give the [[holes]] one by one, or a [pattern]"


def _section_errors(data: dict) -> list[InputError]:
    """Errors of the design's table sections (bench, rock, run, ...) validated on their own."""
    out: list[InputError] = []
    for name, info in Design.model_fields.items():
        model = info.annotation
        if not (isinstance(model, type) and issubclass(model, Model)) or name == "pattern":
            continue
        if not isinstance(data.get(name), dict):
            continue
        try:
            model.model_validate(data[name])
        except (InputError, InputErrors) as exc:
            for e in exc.errors if isinstance(exc, InputErrors) else [exc]:
                out.append(InputError(f"{name}.{e.field}" if e.field else name, e.value, e.reason))
    return out
