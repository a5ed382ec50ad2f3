"""Component labels of the output files: Voigt order of a symmetric tensor and the axes.

The order is the solvers' (materials/tensors.py: xx, yy, zz, xy, yz, zx); it names the
columns of snapshots, exports, gauge histories and monitors.
"""

VOIGT = ("xx", "yy", "zz", "xy", "yz", "zx")
AXES = ("x", "y", "z")
