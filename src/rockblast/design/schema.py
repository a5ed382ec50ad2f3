"""Bench (or underground face) geometry, rock mass and material-library settings."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import field_validator, model_validator

from rockblast.design import geometry as geo
from rockblast.design.quantities import (
    BASE_DIR,
    Azimuth,
    Dip,
    FaceAngle,
    Length,
    Model,
    NonNegLength,
    Point,
    Point2,
    PositiveLength,
    fail,
)
from rockblast.errors import InputError


class Bench(Model):
    """The free face and the rock around it, in the vertical x–y section.

    The toe is the origin. ``kind = "bench"``: open pit bench, air above the bench top and in
    front of the face. ``kind = "heading"``: underground face; the opening of ``height`` in
    front of the face has ``rock_above`` of roof rock over it.
    """

    kind: Literal["bench", "heading"] = "bench"
    height: PositiveLength
    face_angle: FaceAngle | None = None
    face_profile: list[Point2] | None = None
    floor_in_front: NonNegLength
    rock_behind: PositiveLength
    rock_below: PositiveLength
    rock_above: NonNegLength = 0.0
    width: PositiveLength | None = None
    spacing: PositiveLength | None = None
    # How a 2D plane-strain section stands for a row of holes ``spacing`` apart: "slot"
    # keeps the section's full slot charge ρ·d per unit thickness; "equivalent_energy"
    # dilutes it to the row's real charge ρπd²/(4S) (docs/assembly.md). Not given: the
    # row's real charge in 2D (bench.spacing then required: design/checks.py), none in 3D.
    # "equivalent_cavity" (3D, borehole-pressure loading): a hole narrower than the lattice
    # becomes a cavity one cell wide holding the real charge's energy (docs/assembly.md).
    charge_scaling: Literal["slot", "equivalent_energy", "equivalent_cavity"] | None = None
    # Borehole-pressure loading: "collar" lets each hole's products blow down through the
    # collar once a rigid, frictionless stemming plug has been pushed out (sph/borehole.py:
    # the earliest venting); "none" keeps them in (the latest). The two bracket the real
    # hole; "none" is the default the validation cases were run with (docs/assembly.md).
    venting: Literal["none", "collar"] = "none"
    # What a 2D section holds above the charge: "slot" a slot of stemming through the whole
    # thickness (the stemmed hole taken literally); "row" rock, as along a real row of
    # holes S apart the stretch above the charge is intact rock but for the holes'
    # d/S (1.8 % at El Aljibe). ASSUMED for "row": the holes' d/S weakening is neglected,
    # and the stemming's part, holding the gas in, is kept by the borehole load's venting
    # "none" (docs/assembly.md).
    stemming_section: Literal["slot", "row"] = "slot"
    # Borehole-pressure loading: "uniform" gives each hole one pressure (the default);
    # "column" makes its gas a column of cells along the hole with a stemming plug held by
    # wall friction and venting where damage reaches the free face (sph/column_load.py;
    # it has its own venting, so `venting` applies to "uniform" only).
    borehole_gas: Literal["uniform", "column"] = "uniform"

    @model_validator(mode="after")
    def _face(self) -> Bench:
        if (self.face_angle is None) == (self.face_profile is None):
            raise InputError(
                "face_angle",
                self.face_angle,
                "give exactly one of face_angle (planar face) or face_profile",
            )
        if self.charge_scaling == "equivalent_energy" and self.spacing is None:
            raise InputError(
                "charge_scaling",
                self.charge_scaling,
                "equivalent_energy needs bench.spacing (the hole spacing S)",
            )
        if self.stemming_section == "row" and self.venting != "none":
            raise InputError(
                "stemming_section",
                self.stemming_section,
                "'row' (rock above the charge) leaves no stemming plug to vent through; "
                "use venting = 'none'",
            )
        if self.kind == "bench" and self.rock_above > 0.0:
            raise InputError(
                "rock_above",
                self.rock_above,
                "rock_above is for kind = "
                "'heading' (roof rock over an opening); a bench has air above",
            )
        if self.face_profile is not None:
            f = np.asarray(self.face_profile, dtype=float)
            if len(f) < 2 or np.hypot(*f[0]) > 1e-9 or abs(f[-1, 1] - self.height) > 1e-9:
                raise InputError(
                    "face_profile",
                    self.face_profile,
                    "must run from the toe [0, 0] to the crest at y = height",
                )
            if np.any(np.diff(f[:, 1]) <= 0.0):
                raise InputError(
                    "face_profile", self.face_profile, "heights must increase from toe to crest"
                )
        return self

    @property
    def face(self) -> np.ndarray:
        """Face polyline from toe (0, 0) to crest, shape (n, 2)."""
        if self.face_profile is not None:
            return np.asarray(self.face_profile, dtype=float)
        setback = self.height / math.tan(math.radians(self.face_angle))
        return np.array([[0.0, 0.0], [-setback, self.height]])

    @property
    def crest(self) -> np.ndarray:
        return self.face[-1]

    @property
    def x_back(self) -> float:
        return float(min(self.face[:, 0].min(), 0.0) - self.rock_behind)

    @property
    def x_front(self) -> float:
        return float(self.floor_in_front)

    @property
    def y_bottom(self) -> float:
        return -float(self.rock_below)

    @property
    def y_top(self) -> float:
        return float(self.height + self.rock_above)

    @property
    def outline(self) -> np.ndarray:
        """Closed rock outline in the section (see :func:`geometry.rock_outline`)."""
        return geo.rock_outline(
            self.face,
            self.x_back,
            self.x_front,
            self.y_bottom,
            self.height,
            self.rock_above,
            self.kind == "heading",
        )

    def face_x_at(self, y) -> np.ndarray:
        return geo.face_x_at(self.face, y)


class Layer(Model):
    """A horizontal layer of the rock mass between two elevations (y)."""

    material: str
    bottom: Length
    top: Length

    @model_validator(mode="after")
    def _order(self) -> Layer:
        if not self.top > self.bottom:
            raise InputError("top", self.top, f"must be above bottom ({self.bottom:g} m)")
        return self


class Inclusion(Model):
    """A region of another material: a polygon in the x–y section (extruded in 3D over
    ``z_range``, or the whole width when it is not given)."""

    material: str
    polygon: list[Point2]
    z_range: list[Length] | None = None

    @field_validator("polygon")
    @classmethod
    def _enough(cls, v):
        if len(v) < 3:
            raise fail("a polygon needs at least 3 points")
        if abs(geo.polygon_area(v)) <= 0.0:
            raise fail("the polygon has zero area")
        return v

    @field_validator("z_range")
    @classmethod
    def _zr(cls, v):
        if v is not None and (len(v) != 2 or not v[1] > v[0]):
            raise fail("z_range must be [z_min, z_max] with z_max > z_min")
        return v


class JointSet(Model):
    """A joint plane, or a set of parallel planes ``spacing`` apart, filled with ``material``
    over its ``aperture``. ``dip`` from horizontal towards ``dip_direction`` (azimuth from
    +x turning to +z; in 2D 0 = dipping towards the face, 180 = dipping into the rock)."""

    point: Point
    dip: Dip
    dip_direction: Azimuth = 0.0
    spacing: PositiveLength | None = None
    aperture: PositiveLength
    material: str


class RockMass(Model):
    """Rock mass: a background material, then layers, inclusions and joints; where regions
    overlap, the later entry wins (layers < inclusions < joints, each in file order)."""

    material: str
    layers: list[Layer] = []
    inclusions: list[Inclusion] = []
    joints: list[JointSet] = []


class MaterialsConfig(Model):
    """Extra material-library files (paths relative to the design file)."""

    library: list[str] = []

    @field_validator("library")
    @classmethod
    def _resolve(cls, v: list[str]) -> list[str]:
        base = Path(BASE_DIR.get() or ".")
        return [str((base / p).resolve()) for p in v]
