"""rockblast.assembly: blast design → particles, materials, lighting times, boundaries.

``build_case(design, preset=None, extra_library=(), ...)`` returns a :class:`BlastCase`
(a :class:`rockblast.simulation.case.Case`); see docs/assembly.md.
(``rockblast.verification.setups`` holds the SPH verification set-ups.)
"""

from rockblast.assembly.assemble import Assembly, build_particles
from rockblast.assembly.boundary_layers import EdgeLayer, GroundSpec
from rockblast.assembly.case import BlastCase, build_case
from rockblast.assembly.charges import column_lighting, dilution_factor, explosive_variant
from rockblast.assembly.monitors import MonitorSet
from rockblast.assembly.particles import AIR, EXPLOSIVE, ROCK, STEMMING
from rockblast.assembly.wall import BoreholeWall

__all__ = [
    "AIR",
    "EXPLOSIVE",
    "ROCK",
    "STEMMING",
    "Assembly",
    "BoreholeWall",
    "BlastCase",
    "EdgeLayer",
    "GroundSpec",
    "MonitorSet",
    "build_case",
    "build_particles",
    "column_lighting",
    "dilution_factor",
    "explosive_variant",
]
