"""Deviatoric strength and tensile-failure models, one unit per model (its module's ``UNIT``).

The package exports the simple models' parameter classes; the registry
(:mod:`rockblast.materials.registry`) lists every model module. The compiled dispatcher
every solver calls is :func:`rockblast.materials.strength.compiled.strength_update`.
"""

from rockblast.materials.strength.drucker_prager import DruckerPrager
from rockblast.materials.strength.elastic import Elastic
from rockblast.materials.strength.failure import TensileFailure
from rockblast.materials.strength.von_mises import VonMises

__all__ = ["DruckerPrager", "Elastic", "TensileFailure", "VonMises"]
