"""The energy books of a DEM run, recorded every step (the run loop's ``energy`` hook, as
rockblast.simulation.energy.EnergyRecorder is for SPH and FEM).

A DEM system keeps its own books (``energies()``, rockblast.dem: kinetic ½mv² + ½Iω²,
contact strain ½k_nδ² + ½k_tξ², bond strain ½(F̄n²/(k̄nA) + F̄s²/(k̄sA) + M̄²/(k̄nI)), the
friction (slip) work, the damping work, the strain energy the broken bonds held, and the
work of each load, ``load_work``, booked with the leapfrog's product ¼dt Σ(Fⁿ + Fⁿ⁺¹)(vⁿ
+ vⁿ⁺¹)). This recorder reads them; each load names its entry by its ``book`` attribute:
"expansion" (the holes: the work the blast put in) or "boundary" (the viscous dashpots and
the constant in-situ forces that replaced the servo walls: the work through the boundary).

Columns (J per metre of thickness): ``kinetic_J``, ``bond_strain_J``, ``contact_strain_J``,
``friction_J``, ``damping_J``, ``bond_break_J`` (held by bonds when they broke),
``boundary_J`` (= −W_boundary, the energy that left through the boundary), ``expansion_J``
(W_expansion), ``input_J`` (= expansion_J), ``total_J`` (the system's total: the sum of
the stores, the dissipated energies and −W of every load) and the balance error
``error_J`` = total(t) − total(0): every book that changed since the start, less the
work put in (Belytschko, Liu & Moran 2000, §6.2.5, the energy check of explicit codes).
"""

from __future__ import annotations

import numpy as np

COLUMNS = (
    "time_s",
    "step",
    "kinetic_J",
    "bond_strain_J",
    "contact_strain_J",
    "friction_J",
    "damping_J",
    "bond_break_J",
    "boundary_J",
    "expansion_J",
    "input_J",
    "total_J",
    "error_J",
)


class BookRecorder:
    """Rows of the books of the DEM systems of ``solver`` (a system, or a Simulation of
    them), one every ``every`` steps and at each output."""

    columns = COLUMNS

    def __init__(self, solver, every: int = 1):
        self.systems = [s for s in getattr(solver, "systems", [solver]) if hasattr(s, "energies")]
        self.every = max(1, int(every))
        self.rows: list[list[float]] = []
        self.total0 = 0.0

    def _row(self, solver) -> list[float]:
        en = {k: 0.0 for k in COLUMNS[2:]}
        for s in self.systems:
            e = s.energies()
            en["kinetic_J"] += e["kinetic"]
            en["bond_strain_J"] += e.get("bond", 0.0)
            en["contact_strain_J"] += e["stored"]
            en["friction_J"] += e["friction"]
            en["damping_J"] += e["damping"]
            en["bond_break_J"] += e.get("bond_break", 0.0)
            for load, w in zip(s.loads, s.load_work, strict=True):
                if getattr(load, "book", "") == "expansion":
                    en["expansion_J"] += float(w)
                else:
                    en["boundary_J"] -= float(w)
            en["total_J"] += e["total"]
        en["input_J"] = en["expansion_J"]
        en["error_J"] = en["total_J"] - self.total0
        return [float(solver.time), float(solver.step_count), *en.values()]

    # -- the run loop's hooks ----------------------------------------------------------
    def start(self, solver) -> None:
        self.total0 = sum(s.energies()["total"] for s in self.systems)
        self.rows = [self._row(solver)]

    def before_step(self, solver, dt: float) -> None:
        """Nothing to take before a step: the systems book their own work."""

    def after_step(self, solver, dt: float) -> None:
        if int(solver.step_count) % self.every == 0:
            self.rows.append(self._row(solver))

    def record(self, solver) -> dict:
        row = self._row(solver)
        if not self.rows or self.rows[-1][1] != row[1]:
            self.rows.append(row)
        return dict(zip(COLUMNS, row, strict=True))

    def table(self) -> np.ndarray:
        return np.asarray(self.rows, float).reshape(-1, len(COLUMNS))

    def final(self) -> dict:
        """The last row with ``reference_J`` (the largest work put in so far) and
        ``relative_error`` = |error| / reference (summary.json)."""
        if not self.rows:
            return {}
        tab = self.table()
        out = dict(zip(COLUMNS, self.rows[-1], strict=True))
        out["step"] = int(out["step"])
        ref = float(np.max(np.abs(tab[:, COLUMNS.index("input_J")])))
        out["reference_J"] = ref
        out["relative_error"] = abs(out["error_J"]) / ref if ref > 0 else 0.0
        err = np.abs(tab[:, COLUMNS.index("error_J")])
        out["max_relative_error"] = float(err.max() / ref) if ref > 0 else 0.0
        return out

    def get_state(self) -> dict:
        return {"total0": float(self.total0), "rows": self.table()}

    def set_state(self, state: dict) -> None:
        self.total0 = float(state["total0"])
        self.rows = [list(map(float, r)) for r in np.atleast_2d(state["rows"]) if len(r)]


__all__ = ["COLUMNS", "BookRecorder"]
