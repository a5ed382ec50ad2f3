"""Peer run: PySPH's elastic oscillating plate scaled as in docs/validation.md ("Speed").

Run by ``benchmarks/oscillating_plate.py`` with an interpreter that has PySPH installed
(``PYSPH_PYTHON``). The example's Application is subclassed with three changes only:
H = L = 0.2 m, Δx = L/nx, dt = 1e-6 s. Prints one JSON line with the particle count and
PySPH's own run time (set-up and Cython compilation excluded).
"""

from __future__ import annotations

import json
import re
import sys
import time

from pysph.examples.solid_mech.oscillating_plate import OscillatingPlate


def main() -> None:
    nx = int(sys.argv[1]) if len(sys.argv) > 1 else 400
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 40

    class ScaledPlate(OscillatingPlate):
        def initialize(self):
            super().initialize()
            self.H = self.L
            self.dx_plate = self.L / nx
            self.h = 1.3 * self.dx_plate
            self.dt = 1e-6

    app = ScaledPlate()
    t0 = time.perf_counter()
    app.run(["--max-steps", str(steps), "--disable-output", "--openmp", "-q"])
    wall = time.perf_counter() - t0
    n = sum(pa.get_number_of_particles() for pa in app.particles)
    run_time = None
    log = getattr(app, "_log_file", None) or f"{app.output_dir}/{app.fname}.log"
    try:
        m = re.findall(r"Run took: ([0-9.]+) secs", open(log).read())
        run_time = float(m[-1]) if m else None
    except OSError:
        pass
    print(
        json.dumps(
            {
                "particles": n,
                "steps": steps,
                "run_s": run_time,
                "wall_s": wall,
                "output_dir": app.output_dir,
            }
        )
    )


if __name__ == "__main__":
    main()
