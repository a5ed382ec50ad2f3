"""rockblast.sph: the Lagrangian SPH solver (2D plane strain, 1D, 3D).

    from rockblast.sph import ParticleState, SPHSolver, SPHConfig, SolverMaterial
    state = ParticleState.from_arrays(dim=2, x=x, mass=m, rho=rho, h=1.3 * dx, mat=ids)
    solver = SPHSolver(state, [material_0, material_1], SPHConfig())
    while solver.time < t_end:
        solver.step(solver.stable_dt())

See docs/sph.md for the formulation and the interface treatment.
"""

from rockblast.materials.table import MaterialTable, SolverMaterial
from rockblast.sph.boundaries import Ground, apply_stress, geostatic_stress
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.sph.state import FIXED, VISCOUS, ParticleState

__all__ = [
    "FIXED",
    "VISCOUS",
    "Ground",
    "MaterialTable",
    "ParticleState",
    "SPHConfig",
    "SPHSolver",
    "SolverMaterial",
    "apply_stress",
    "geostatic_stress",
]
