"""Timing, resolution, boundaries, run control and monitors."""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BeforeValidator, Field, model_validator

from rockblast.design.quantities import (
    Dimensionless,
    Fraction,
    Friction,
    Length,
    Model,
    Point,
    Point2,
    PositiveLength,
    PositiveTime,
    Spacing,
    Time,
    fail,
    unknown_preset,
)
from rockblast.errors import InputError

# A refinement growing faster than this per layer is no grading; a line monitor of more
# points than this is a field, not a monitor (each point is tracked every sample).
MAX_GROWTH = 10.0
MAX_LINE_POINTS = 10_000


class Timing(Model):
    """Detonator scatter: firing time = nominal delay + N(0, σ²), with
    σ² = scatter² + (scatter_fraction · delay)² (absolute plus delay-proportional scatter,
    the latter typical of pyrotechnic delays), drawn with ``seed``, clipped at 0."""

    scatter: Time = 0.0
    scatter_fraction: Fraction = 0.0
    seed: int = Field(default=0, ge=0)  # numpy's SeedSequence takes non-negative seeds

    def sigma(self, nominal) -> np.ndarray:
        nominal = np.asarray(nominal, dtype=float)
        return np.hypot(self.scatter, self.scatter_fraction * nominal)

    def firing_times(self, nominal, seed: int | None = None) -> np.ndarray:
        """Sampled firing times for nominal delays (same order, reproducible by seed)."""
        nominal = np.asarray(nominal, dtype=float)
        rng = np.random.default_rng(self.seed if seed is None else seed)
        return np.maximum(nominal + self.sigma(nominal) * rng.standard_normal(nominal.shape), 0.0)


class Refinement(Model):
    """Finer particles within ``radius`` of every charge axis; beyond it the spacing grows
    by the factor ``growth`` per layer until it reaches the base spacing."""

    spacing: Spacing
    radius: PositiveLength
    growth: Dimensionless = 1.2

    @model_validator(mode="after")
    def _g(self) -> Refinement:
        if not 1.0 < self.growth <= MAX_GROWTH:
            raise InputError(
                "growth",
                self.growth,
                f"the ratio between successive spacings must be > 1 and at most {MAX_GROWTH:g}",
            )
        return self


def _finer(spacing: float, refinement: Refinement | None) -> None:
    if refinement is not None and not refinement.spacing < spacing:
        raise InputError(
            "refinement.spacing",
            refinement.spacing,
            f"must be finer than the base spacing ({spacing:g} m)",
        )


Loading = Literal["explicit", "borehole_pressure"]


class ResolutionPreset(Model):
    """A named resolution. ``loading``: how the charge acts at this resolution —
    detonation products as particles ("explicit", needs ≥ 3 particles across the hole) or
    a pressure on the hole wall along the JWL isentrope ("borehole_pressure", for coarse
    models). ``handoff_time`` or ``handoff_after_firing``: end of the SPH phase at this
    resolution, replacing the ``run`` table's (see :class:`RunControl`), e.g. a shorter SPH
    phase for a quick look; it must not exceed ``run.end_time`` (:func:`handoff_time`)."""

    spacing: Spacing
    refinement: Refinement | None = None
    loading: Loading = "explicit"
    handoff_time: PositiveTime | None = None
    handoff_after_firing: Time | None = None

    @model_validator(mode="after")
    def _check(self) -> ResolutionPreset:
        _finer(self.spacing, self.refinement)
        _one_handoff(self)
        return self


def _one_handoff(m) -> None:
    if m.handoff_time is not None and m.handoff_after_firing is not None:
        raise InputError(
            "handoff_after_firing",
            m.handoff_after_firing,
            "give either handoff_time or handoff_after_firing, not both",
        )


class Resolution(Model):
    """Base particle spacing (the ``default`` preset) and named alternatives."""

    spacing: Spacing
    refinement: Refinement | None = None
    loading: Loading = "explicit"
    presets: dict[str, ResolutionPreset] = {}

    @model_validator(mode="after")
    def _check(self) -> Resolution:
        if "default" in self.presets:
            raise InputError(
                "presets.default",
                "default",
                "'default' is the base resolution itself; give the preset another name",
            )
        _finer(self.spacing, self.refinement)
        return self

    def names(self) -> list[str]:
        return ["default", *self.presets]

    def preset(self, name: str = "default") -> ResolutionPreset:
        if name == "default":
            return ResolutionPreset(
                spacing=self.spacing, refinement=self.refinement, loading=self.loading
            )
        if name not in self.presets:
            raise unknown_preset(name, self.names())
        return self.presets[name]


BoundaryKind = Literal["non_reflecting", "fixed", "free", "symmetry", "ground"]


def _boundary_shorthand(v: Any) -> Any:
    return {"kind": v} if isinstance(v, str) else v


class Boundary(Model):
    """One domain edge. ``non_reflecting``: viscous (transmitting) edge; ``fixed``: zero
    velocity; ``free``: traction free; ``symmetry``: zero normal velocity; ``ground``: rigid
    surface with Coulomb ``friction`` (fragments land and slide on it)."""

    kind: BoundaryKind
    friction: Friction | None = None

    @model_validator(mode="after")
    def _friction(self) -> Boundary:
        if self.kind == "ground" and self.friction is None:
            raise InputError("friction", None, "a 'ground' boundary needs a friction coefficient")
        if self.kind != "ground" and self.friction is not None:
            raise InputError("friction", self.friction, "applies only to kind = 'ground'")
        return self


Edge = Annotated[Boundary, BeforeValidator(_boundary_shorthand)]


class Boundaries(Model):
    """Domain edges: back (x min, behind the crest), front (x max), bottom (y min), top
    (y max), and in 3D side_min / side_max (z = 0 and z = width)."""

    back: Edge = Boundary(kind="non_reflecting")
    front: Edge = Boundary(kind="free")
    bottom: Edge = Boundary(kind="non_reflecting")
    top: Edge = Boundary(kind="free")
    side_min: Edge = Boundary(kind="symmetry")
    side_max: Edge = Boundary(kind="symmetry")


class FarField(Model):
    """How the rock far from the holes is modelled (docs/design-format.md). ``method``:
    "sph" (particles everywhere, the default) or "fem" (2D: one-point quadrilaterals in a
    layer ``thickness`` thick along every non-reflecting edge (``back``, ``bottom``: that
    edge's own thickness), tied to the SPH near field
    by a band of ghost particles, simulation/ghosts.py). ``element_size``: the elements'
    size at the interface (default: the particle spacing); ``growth``: the ratio of one
    element's size to the next one's, from the interface outwards (1: uniform).
    ``coupling``: "tie" (the default: the two are one continuous rock) or "contact" (a
    joint: the near field presses on the layer, slides on it with Coulomb ``friction``
    and parts from it; penalty contact, simulation/contact.py, with ``penalty_scale`` and
    ``damping_ratio``)."""

    method: Literal["sph", "fem"] = "sph"
    coupling: Literal["tie", "contact"] = "tie"
    # ASSUMED default: tan 31°, a rock joint's basic friction angle (25–35°, Barton 1973)
    friction: Annotated[float, Field(ge=0.0, le=2.0)] = 0.6
    # 1: the interface transmits a 20-particle pulse within 2 % (0.1, LS-DYNA's SLSFAC
    # default, loses 12 %): measured, tests/test_sph_fem_contact.py
    penalty_scale: Annotated[float, Field(gt=0.0, le=1.0)] = 1.0
    damping_ratio: Annotated[float, Field(ge=0.0, le=1.0)] = 0.1
    thickness: PositiveLength | None = None
    back: PositiveLength | None = None  # the back edge's own thickness (default: thickness)
    bottom: PositiveLength | None = None  # the bottom edge's own thickness
    element_size: PositiveLength | None = None
    growth: Annotated[float, Field(ge=1.0, le=2.0)] = 1.0

    @model_validator(mode="after")
    def _thickness(self) -> FarField:
        if (
            self.method == "fem"
            and self.thickness is None
            and (self.back is None or self.bottom is None)
        ):
            raise InputError(
                "thickness",
                None,
                'an FEM far field needs its thickness (e.g. "15 m"), or back and bottom',
            )
        if self.method == "sph" and self.coupling != "tie":
            raise InputError(
                "coupling", self.coupling, 'couples an FEM far field: set method = "fem"'
            )
        return self

    def edge_thickness(self, edge: str) -> float | None:
        own = getattr(self, edge)
        return float(own if own is not None else self.thickness)


# Per-particle snapshot fields (the SPH solver's fields(); io/fields.py gives their units,
# tests/test_output_design.py keeps the lists equal). The first seven are always written:
# the analysis (face profiles, fragments) and the report (maps, animation) read them.
SNAPSHOT_FIELDS = (
    "x",
    "v",
    "id",
    "material",
    "mass",
    "rho",
    "damage",
    "p",
    "stress",
    "e",
    "S",
    "eps_p",
    "burn",
    "c",
    "h",
)
REQUIRED_FIELDS = SNAPSHOT_FIELDS[:7]


class OutputControl(Model):
    """``[run.output]``: what the snapshots hold. ``fields``: the per-particle fields to
    write besides the always-written :data:`REQUIRED_FIELDS` (default: all of
    :data:`SNAPSHOT_FIELDS`); ``interval``: the snapshot interval (the same as
    ``run.output_interval``, which may be given instead); ``precision``: "float64" or
    "float32" for the floating-point fields (halves the files; checkpoints stay float64);
    ``compression``: gzip + shuffle, lossless (default on)."""

    fields: list[str] | None = None
    interval: PositiveTime | None = None
    precision: Literal["float64", "float32"] = "float64"
    compression: bool = True

    @model_validator(mode="after")
    def _known(self) -> OutputControl:
        for name in self.fields or ():
            if name not in SNAPSHOT_FIELDS:
                raise InputError(
                    "fields", name, f"unknown snapshot field; known: {', '.join(SNAPSHOT_FIELDS)}"
                )
        return self

    def selected(self) -> tuple[str, ...] | None:
        """Fields to write, required ones first (None: every field of the solver)."""
        if self.fields is None:
            return None
        return REQUIRED_FIELDS + tuple(f for f in self.fields if f not in REQUIRED_FIELDS)


class SteadyHandoff(Model):
    """``[run.steady_handoff]``: end the SPH phase once the face is steady and the rock is
    no longer driven (rockblast.analysis.steady): every face cluster on its plateau for at
    least ``span`` and the rock's kinetic energy within ``tolerance`` of itself over the
    last ``span``, judged at each snapshot; the hand-off time (or end time) stays the
    latest the phase may end. The design needs cluster monitors (the face clusters)."""

    span: PositiveTime = 0.01
    tolerance: Fraction = 0.01

    @model_validator(mode="after")
    def _range(self) -> SteadyHandoff:
        if not 0.0 < self.tolerance < 0.5:
            raise InputError("tolerance", self.tolerance, "must be in (0, 0.5)")
        return self


class RunControl(Model):
    """Simulated time span and output schedule. ``end_time``: the time span of the blast
    that is followed (SPH phase and then ballistic flight, which always runs on to landing);
    end of the SPH phase, when the fragments are handed to ballistic flight: either
    ``handoff_time`` (absolute) or ``handoff_after_firing`` (that long after the last hole
    fires, so that it follows the delays of a sweep), default ``end_time`` (all SPH);
    ``output_interval`` etc. schedule the SPH phase's snapshots. ``landing_ground``: the
    profile the flown fragments land on, (x, y) points with x non-decreasing (e.g. the
    floor in front of the toe, a lower bench), continued level beyond its ends; default
    the floor level y = 0 everywhere. Fragments whose centroid lies below it at hand-off
    are not flown. ``pile``: how the muck pile is formed after the flight, "collide" (all
    the broken rock settled with the disc DEM, docs/dem.md) or "deposit" (the flown
    fragments' areas drawn at their landing points). ``flyrock_time``: a time (from the
    start, like ``end_time``) at which summary.json reports where the fastest rock is
    (``flyrock.at_time``); default none. ``steady_handoff``: end the SPH phase earlier,
    once the face is steady (:class:`SteadyHandoff`); default none (the fixed hand-off)."""

    end_time: PositiveTime
    output_interval: PositiveTime | None = None  # or output.interval (one of them is needed)
    output: OutputControl = OutputControl()
    checkpoint_interval: PositiveTime | None = None
    monitor_interval: PositiveTime | None = None
    handoff_time: PositiveTime | None = None
    handoff_after_firing: Time | None = None
    landing_ground: list[Point2] | None = None
    # "deposit" by default only because the DEM takes minutes for the quick examples that
    # the default tests run (docs/dem.md gives the timing); "collide" is the physical pile
    pile: Literal["collide", "deposit"] = "deposit"
    flyrock_time: PositiveTime | None = None
    steady_handoff: SteadyHandoff | None = None

    @model_validator(mode="after")
    def _order(self) -> RunControl:
        given = [v for v in (self.output_interval, self.output.interval) if v is not None]
        if not given:
            raise InputError(
                "output_interval", None, "give run.output_interval (or output.interval)"
            )
        if len(given) == 2 and given[0] != given[1]:
            raise InputError(
                "output.interval",
                self.output.interval,
                f"differs from run.output_interval ({self.output_interval:g} s): give one",
            )
        # completing the frozen model in its own validator (as Design does for holes)
        self.__dict__["output_interval"] = given[0]
        if self.output_interval > self.end_time:
            raise InputError(
                "output_interval",
                self.output_interval,
                f"longer than end_time ({self.end_time:g} s)",
            )
        if self.handoff_time is not None and self.handoff_time > self.end_time:
            raise InputError(
                "handoff_time",
                self.handoff_time,
                f"the SPH phase cannot end after end_time ({self.end_time:g} s)",
            )
        _one_handoff(self)
        if self.landing_ground is not None:
            self.ground_profile()  # x order, repeated points: InputError naming the field
        return self

    def ground_profile(self):
        """The landing ground as a :class:`rockblast.ballistics.GroundProfile`."""
        from rockblast.ballistics import GroundProfile

        if self.landing_ground is None:
            return GroundProfile.flat(0.0)
        try:
            return GroundProfile(np.asarray(self.landing_ground, float))
        except InputError as exc:
            raise InputError("landing_ground", self.landing_ground, exc.reason) from exc


def handoff_time(
    run: RunControl,
    resolution: Resolution,
    preset: str | None = None,
    end_time: float | None = None,
    last_firing: float = 0.0,
) -> float:
    """End of the SPH phase (s) for ``preset``: the preset's hand-off if it gives one, else
    the ``run`` table's, else the end time. ``handoff_after_firing`` counts from
    ``last_firing`` (the last hole's firing time). ``end_time`` overrides ``run.end_time``
    (a hand-off after it is then cut to it); otherwise a hand-off after ``run.end_time``
    raises InputError naming its field."""
    t_end = float(run.end_time if end_time is None else end_time)
    p = None if preset in (None, "default") else resolution.preset(preset)
    where = "run"
    src = run
    if p is not None and (p.handoff_time is not None or p.handoff_after_firing is not None):
        where, src = f"resolution.presets.{preset}", p
    if src.handoff_time is not None:
        field, t = f"{where}.handoff_time", float(src.handoff_time)
    elif src.handoff_after_firing is not None:
        field = f"{where}.handoff_after_firing"
        t = float(last_firing) + float(src.handoff_after_firing)
    else:
        return t_end
    if end_time is None and t > t_end * (1 + 1e-12):
        raise InputError(field, t, f"the SPH phase would end after run.end_time ({t_end:g} s)")
    if not t > 0.0:
        raise InputError(field, t, "the SPH phase must end after time 0")
    return float(min(t, t_end))


class PointMonitor(Model):
    kind: Literal["point"] = "point"
    name: str
    position: Point


class LineMonitor(Model):
    """``count`` equally spaced points from ``start`` to ``end``."""

    kind: Literal["line"] = "line"
    name: str
    start: Point
    end: Point
    count: int = Field(ge=2, le=MAX_LINE_POINTS)

    def points(self) -> np.ndarray:
        t = np.linspace(0.0, 1.0, self.count)[:, None]
        a, b = np.asarray(self.start), np.asarray(self.end)
        return a[None, :] + t * (b - a)[None, :]


class ClusterMonitor(Model):
    """Particles within ``radius`` of a centre moving together (a "fragment"). The centre is
    ``position`` or the face point at ``face_height`` (in 3D at ``z``, default mid-width)."""

    kind: Literal["cluster"] = "cluster"
    name: str
    position: Point | None = None
    face_height: Length | None = None
    z: Length | None = None
    radius: PositiveLength = 0.1

    @model_validator(mode="after")
    def _where(self) -> ClusterMonitor:
        if (self.position is None) == (self.face_height is None):
            raise fail("give exactly one of 'position' or 'face_height'")
        return self


Monitor = Annotated[PointMonitor | LineMonitor | ClusterMonitor, Field(discriminator="kind")]
