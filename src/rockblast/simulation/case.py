"""The one case type: what every set-up hands to the run, and how it becomes systems.

A blast built from a design (``rockblast.assembly.build_case`` returns a
:class:`rockblast.assembly.BlastCase`, which adds the design's bookkeeping) and every
verification set-up (``rockblast.verification``) are a :class:`Case`: the particle state,
the materials in material-id order, the solver configuration, the external loads the
case carries, an optional FEM far field and ``meta`` (what a check needs: probe ids,
reference values, end time).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

from rockblast.simulation.ghosts import GhostTie
from rockblast.simulation.simulation import Simulation
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.sph.state import ParticleState


@dataclass
class Case:
    """``state`` (a ParticleState), ``materials`` (indexed by ``state.mat``), ``config``
    (the SPHConfig), ``meta`` (free-form facts for checks and reports), ``loads``
    (external loads, e.g. sph.borehole.BoreholeLoad) and ``far_field`` (None, or an
    object whose ``system(gravity=...)`` builds the FEM far field tied to the particles)."""

    state: ParticleState
    materials: list
    config: SPHConfig
    meta: dict = field(default_factory=dict)
    loads: list = field(default_factory=list)
    far_field: object | None = None

    @property
    def material_names(self) -> list[str]:
        return [m.name for m in self.materials]

    def solver(self) -> SPHSolver:
        """The SPH system of the case, with its own copy of the case's loads (a load keeps
        state as it burns and vents, so two solvers of one case must not share one)."""
        sph = SPHSolver(self.state, self.materials, self.config)
        sph.loads.extend(copy.deepcopy(self.loads))
        return sph

    def simulation(self) -> Simulation:
        """The systems of the case and their couplings: the SPH near field (with its
        loads) and, with an FEM far field, the FEM system and the far field's coupling to it
        (the ghost tie unless the far field brings its own, e.g. a contact)."""
        sph = self.solver()
        if self.far_field is None:
            return Simulation([sph])
        fem = self.far_field.system(gravity=self.config.gravity)
        couple = getattr(self.far_field, "coupling", GhostTie)
        return Simulation([sph, fem], [couple(sph, fem)])
