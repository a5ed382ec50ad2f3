"""Gurney velocities of a mass M driven by a charge C (Gurney, BRL Report 405, 1943; Kennedy,
"The Gurney model of explosive output for driving metal", in Explosive Effects and
Applications, Springer 1998; Cooper, Explosives Engineering, Wiley-VCH 1996, ch. 27).

√(2E) is the Gurney velocity of the explosive (m/s). mc = M/C.
"""

from __future__ import annotations

import numpy as np

#: √(2E) in m/s: Comp B confirmed; TNT and PETN unverified (Kennedy 1970, in Cooper,
#: Explosives Engineering, 1996, ch. 27).
GURNEY_VELOCITY = {"Comp B": 2700.0, "TNT": 2440.0, "PETN": 2930.0}


def cylinder(mc, sqrt2e):
    """Cylinder: V = √(2E) (M/C + 1/2)^(−1/2)."""
    return sqrt2e / np.sqrt(np.asarray(mc, float) + 0.5)


def sphere(mc, sqrt2e):
    """Sphere: V = √(2E) (M/C + 3/5)^(−1/2)."""
    return sqrt2e / np.sqrt(np.asarray(mc, float) + 0.6)


def symmetric_sandwich(mc, sqrt2e):
    """Symmetric sandwich (a charge between two equal plates; M the mass of both plates,
    equivalently one plate over half the charge): V = √(2E) (M/C + 1/3)^(−1/2)."""
    return sqrt2e / np.sqrt(np.asarray(mc, float) + 1.0 / 3.0)


def open_faced_sandwich(mc, sqrt2e):
    """Open-faced sandwich (one plate, free charge face):
    V = √(2E) [((1 + 2M/C)³ + 1)/(6(1 + M/C)) + M/C]^(−1/2)."""
    m = np.asarray(mc, float)
    return sqrt2e / np.sqrt(((1 + 2 * m) ** 3 + 1) / (6 * (1 + m)) + m)
