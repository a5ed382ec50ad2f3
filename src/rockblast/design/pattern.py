"""A drilling pattern: rows of holes from burden, spacing and the first collar.

``[pattern]`` replaces the ``[[holes]]`` list (the two are mutually exclusive). Row ``r``
(0 = the front row, nearest the face) lies ``r·burden`` behind the first row (towards −x,
into the rock) at the same collar height; in 3D hole ``k`` of a row lies ``k·spacing``
along z from the first, and with ``stagger`` every second row is shifted by half a
spacing (the staggered pattern of Konya & Walter, Surface Blast Design, 1990, ch. 8).
Every hole is ``[pattern.hole]`` (a hole table without collar and name) and fires at
``delay + r·row_delay + k·hole_delay``. In 2D the section holds one hole per row and
``spacing`` is the out-of-plane hole spacing, so it fills ``bench.spacing``.
"""

from __future__ import annotations

from typing import Any

from pydantic import Field

from rockblast.design.quantities import Model, Point, PositiveLength, Time
from rockblast.errors import InputError, InputErrors

MAX_HOLES = 10_000  # a pattern of more holes is a typing error, not a blast


class Pattern(Model):
    """Burden × spacing × rows of identical holes (see the module docstring)."""

    burden: PositiveLength
    spacing: PositiveLength
    rows: int = Field(default=1, ge=1)
    holes_per_row: int = Field(default=1, ge=1)
    stagger: bool = False
    first_collar: Point
    row_delay: Time = 0.0
    hole_delay: Time = 0.0
    hole: dict[str, Any]

    def collars(self) -> list[list[float]]:
        """Collar of every hole, row by row (front row first), each row along +z."""
        x0, y0, *z = self.first_collar
        out = []
        for r in range(self.rows):
            shift = 0.5 * self.spacing if self.stagger and r % 2 == 1 else 0.0
            for k in range(self.holes_per_row):
                c = [x0 - r * self.burden, y0]
                if z:
                    c.append(z[0] + shift + k * self.spacing)
                # 12 digits: -4.744 - 2.6 is -7.344, not -7.343999999999999
                out.append([float(f"{v:.12g}") for v in c])
        return out

    def names(self) -> list[str]:
        if self.holes_per_row == 1:
            return [f"R{r + 1}" for r in range(self.rows)]
        return [f"R{r + 1}H{k + 1}" for r in range(self.rows) for k in range(self.holes_per_row)]

    def delays(self, base: float) -> list[float]:
        return [
            base + r * self.row_delay + k * self.hole_delay
            for r in range(self.rows)
            for k in range(self.holes_per_row)
        ]


def _prefixed(exc: InputError | InputErrors, prefix: str) -> InputErrors:
    errs = exc.errors if isinstance(exc, InputErrors) else [exc]
    return InputErrors(
        [InputError(f"{prefix}.{e.field}" if e.field else prefix, e.value, e.reason) for e in errs]
    )


def expand(data: dict, dimension: int) -> dict:
    """``data`` (a raw design) with ``holes`` generated from its ``pattern``; InputErrors
    naming ``pattern.*`` fields when the pattern or its hole template is wrong."""
    from rockblast.design.holes import Hole

    raw = data["pattern"]
    if "holes" in data:
        raise InputError(
            "pattern",
            "[pattern] and [[holes]]",
            "give either a [pattern] (holes generated from burden and spacing) or the "
            "[[holes]] one by one, not both",
        )
    if isinstance(raw, Pattern):
        p = raw
    else:
        try:
            p = Pattern.model_validate(raw)
        except (InputError, InputErrors) as exc:
            raise _prefixed(exc, "pattern") from None
    errors = []
    if dimension not in (2, 3):  # the design's own `dimension` error names it
        dimension = len(p.first_collar)
    if len(p.first_collar) != dimension:
        errors.append(
            InputError(
                "pattern.first_collar",
                p.first_collar,
                f"expected {dimension} coordinates for a {dimension}D design",
            )
        )
    if dimension == 2 and p.holes_per_row > 1:
        errors.append(
            InputError(
                "pattern.holes_per_row",
                p.holes_per_row,
                "a 2D section holds one hole per row (spacing is the out-of-plane distance)",
            )
        )
    if dimension == 2 and p.stagger:
        errors.append(
            InputError("pattern.stagger", p.stagger, "staggering shifts holes along z: 3D only")
        )
    if p.rows * p.holes_per_row > MAX_HOLES:
        errors.append(
            InputError("pattern.rows", p.rows * p.holes_per_row, f"more than {MAX_HOLES:,} holes")
        )
    for key in ("collar", "name"):
        if key in p.hole:
            errors.append(
                InputError(f"pattern.hole.{key}", p.hole[key], "the pattern sets each hole's")
            )
    if errors:
        raise InputErrors(errors)
    try:  # the template once, so that its errors are named once, under pattern.hole
        template = Hole.model_validate({**p.hole, "collar": p.first_collar})
    except (InputError, InputErrors) as exc:
        raise _prefixed(exc, "pattern.hole") from None
    holes = [
        {**p.hole, "name": n, "collar": c, "delay": t}
        for n, c, t in zip(p.names(), p.collars(), p.delays(template.delay), strict=True)
    ]
    out = {k: v for k, v in data.items() if k != "pattern"}
    out["holes"] = holes
    bench = data.get("bench")
    if dimension == 2 and isinstance(bench, dict):
        out["bench"] = _with_spacing(bench, p.spacing)
    return out


def _with_spacing(bench: dict, spacing: float) -> dict:
    """The 2D section's out-of-plane spacing is the pattern's (given twice, they agree)."""
    if "spacing" not in bench:
        return {**bench, "spacing": spacing}
    from rockblast.units import parse_quantity

    try:
        given = parse_quantity(bench["spacing"], "length", "bench.spacing")
    except InputError:
        return bench  # the bench's own validation names it
    if abs(given - spacing) > 1e-9 * max(1.0, spacing):
        raise InputError(
            "bench.spacing",
            bench["spacing"],
            f"disagrees with pattern.spacing ({spacing:g} m); give it once, in [pattern]",
        )
    return bench
