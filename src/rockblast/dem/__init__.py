"""Soft-contact rigid-body DEM (docs/dem.md): discs in 2D with linear spring–dashpot
normal contacts, Coulomb friction with a tangential spring and rolling resistance, rigid
walls, a cell-list search and Numba kernels with NumPy twins; the first step of 3D spheres
(SphereSystem, spheres, Planes: rockblast.dem.sphere_*). It plugs into
rockblast.simulation as a System; the muck pile is formed with it (analysis.handoff).
Bonded-particle rock (parallel bonds, Potyondy & Cundall 2004): BondedDEMSystem, BondParams,
specimen.pack, material_test.uniaxial.
"""

from rockblast.dem.bonded import BondedDEMSystem, BondParams
from rockblast.dem.settle import SettleResult, separate, settle
from rockblast.dem.sphere_state import SphereState, spheres
from rockblast.dem.sphere_system import SphereSystem
from rockblast.dem.sphere_walls import Planes, box, floor
from rockblast.dem.state import ContactParams, DiscState, discs
from rockblast.dem.system import DEMSystem
from rockblast.dem.walls import Walls, chain, ground, roof, vertical

__all__ = [
    "BondParams",
    "BondedDEMSystem",
    "ContactParams",
    "DEMSystem",
    "DiscState",
    "Planes",
    "SettleResult",
    "SphereState",
    "SphereSystem",
    "Walls",
    "box",
    "chain",
    "discs",
    "floor",
    "ground",
    "roof",
    "separate",
    "settle",
    "spheres",
    "vertical",
]
