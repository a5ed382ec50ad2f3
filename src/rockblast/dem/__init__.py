"""Soft-contact rigid-body DEM (docs/dem.md): discs in 2D with linear spring–dashpot
normal contacts, Coulomb friction with a tangential spring and rolling resistance, rigid
walls, a cell-list search and Numba kernels with NumPy twins. It plugs into
rockblast.simulation as a System; the muck pile is formed with it (analysis.handoff).
Bonded-particle rock (parallel bonds, Potyondy & Cundall 2004): BondedDEMSystem, BondParams,
specimen.pack, material_test.uniaxial.
"""

from rockblast.dem.bonded import BondedDEMSystem, BondParams
from rockblast.dem.settle import SettleResult, separate, settle
from rockblast.dem.state import ContactParams, DiscState, discs
from rockblast.dem.system import DEMSystem
from rockblast.dem.walls import Walls, chain, ground, roof, vertical

__all__ = [
    "BondParams",
    "BondedDEMSystem",
    "ContactParams",
    "DEMSystem",
    "DiscState",
    "SettleResult",
    "Walls",
    "chain",
    "discs",
    "ground",
    "roof",
    "separate",
    "settle",
    "vertical",
]
