"""How materials are flattened into arrays before they enter compiled code.

This is the contract between ``materials`` (physics) and the solvers (numerics): every
model has an integer id and a named parameter layout in a float64 row, both declared
by the model's own unit (``ID`` and ``PARAMS`` in its module; see
:mod:`rockblast.materials.registry`). Solvers keep one row per material
(``eos_par[nmat, N_EOS_PAR]`` etc.) and dispatch on the id inside their compiled loops
(:mod:`rockblast.materials.dispatch`), so no Python object ever enters a Numba function.
Id 0 of each kind means "no model".

The registry rejects two models of one kind with the same id.
Units are SI throughout: Pa, kg/m³, m/s, J/kg (specific internal energy).
"""

from __future__ import annotations

N_EOS_PAR = 16
N_STRENGTH_PAR = 48
N_FAILURE_PAR = 8

EOS_NONE = 0
STRENGTH_NONE = 0  # fluid: no deviatoric stress
FAILURE_NONE = 0
