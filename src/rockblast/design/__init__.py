"""Blast-design input: the TOML format's objects, their validation and derived quantities.

Build a design from a file (:func:`load_design`), a dict (:func:`design_from_dict`) or in
code (``Design(bench=Bench(height="11.6 m", ...), holes=[Hole(...)], ...)``). Values are
SI floats; strings with units are converted. Bad input raises
:class:`~rockblast.errors.InputErrors`, each error naming the dotted field path.
"""

from rockblast.design.control import (
    Boundaries,
    Boundary,
    ClusterMonitor,
    LineMonitor,
    PointMonitor,
    Refinement,
    Resolution,
    ResolutionPreset,
    RunControl,
    Timing,
)
from rockblast.design.derived import (
    bench_rock_volume,
    burden_at_depths,
    burden_profile,
    burden_toe,
    charge_mass,
    charge_per_metre,
    mean_burden,
    powder_factor,
    section_charge_per_thickness,
    stemming_ratio,
    subdrill_ratio,
)
from rockblast.design.holes import (
    Charge,
    Deck,
    Hole,
    InertDeck,
    Primer,
    PrimerPoint,
    Segment,
    Stemming,
)
from rockblast.design.load import design_from_dict, load_design, read_toml
from rockblast.design.model import Design
from rockblast.design.schema import Bench, Inclusion, JointSet, Layer, MaterialsConfig, RockMass
from rockblast.design.section import SectionDesign
from rockblast.design.summary import blast_summary

__all__ = [
    "Bench",
    "Boundaries",
    "Boundary",
    "Charge",
    "ClusterMonitor",
    "Deck",
    "Design",
    "Hole",
    "InertDeck",
    "Inclusion",
    "JointSet",
    "Layer",
    "LineMonitor",
    "MaterialsConfig",
    "PointMonitor",
    "Primer",
    "PrimerPoint",
    "Refinement",
    "Resolution",
    "ResolutionPreset",
    "RockMass",
    "RunControl",
    "SectionDesign",
    "Segment",
    "Stemming",
    "Timing",
    "bench_rock_volume",
    "blast_summary",
    "burden_at_depths",
    "burden_profile",
    "burden_toe",
    "charge_mass",
    "charge_per_metre",
    "design_from_dict",
    "load_design",
    "mean_burden",
    "powder_factor",
    "read_toml",
    "section_charge_per_thickness",
    "stemming_ratio",
    "subdrill_ratio",
]
