"""The energy balance of a run, recorded while it runs.

For every system of the solver (a lone SPH solver, or a :class:`Simulation` of SPH and
FEM systems) the recorder adds up, at each output:

* kinetic  E_K = Σ ½ m |v|² (SPH ghosts excluded: their mass is the FEM's),
* internal E_I = Σ m e (SPH: e holds the elastic, compression, plastic and viscous heat
  and the explosive's unreleased chemical energy; FEM: element mass × e),
* potential E_G = −Σ m g·x (gravity), FEM hourglass work E_HG,
* of which (already inside E_I): plastic dissipation Σ m w_p (the strength model's
  dissipated specific energy, which in RHT/JH-2 includes the damage-softened flow; damage
  itself stores no energy and is not separated) and the artificial viscosity and
  artificial stress heating ∫ Σ m (ė_av + ė_as) dt;

and integrates per step the work of what enters or leaves through the boundaries:

* explosive work of borehole-pressure loads W_L = ∫ Σ p A n·v dt over the wall faces,
* Lysmer–Kuhlemeyer dashpots (Lysmer & Kuhlemeyer 1969, J. Eng. Mech. Div. ASCE 95,
  859–877): SPH E_B = ∫ Σ ρ A (c_p v_n² + c_s |v_t|²) dt, FEM as its dashpots record,

each step's share taken as the leapfrog does it, ½dt (Fⁿ + Fⁿ⁺¹)·½(vⁿ + vⁿ⁺¹)
(:func:`step_work`), with the very forces the solver applied;
* FEM external work W_X (of an FEM system without couplings: a coupled system's external
  work is what the coupling passed to it from the other system, inside the balance),
* the energy a coupling holds or has turned to heat, E_C (a penalty contact's springs
  and its damping and slip work, simulation/contact.py; a tie holds none): the work its
  equal and opposite forces did on the two systems, −E_C, is inside their E_K and E_I.

Balance (Belytschko, Liu & Moran 2000, §6.2.5, the energy check of explicit codes):
error = (E_K + E_I + E_G + E_HG)(t) + E_B(t) + E_C(t) − (E_K + E_I + E_G + E_HG)(0) − W_L − W_X.
The explosive's chemical energy E_chem = Σ m e at t = 0 over JWL particles (explicit
charges) is inside E_I(0); the input energy E_in = E_chem + W_L + W_X is the scale of the
relative error. Energies are J, per unit thickness (J/m) in 2D.

The recorder never changes the solver (the load pressures are evaluated, not advanced),
and its integrals are part of the checkpoint's loop state, so a resumed run records the
very same balance.
"""

from __future__ import annotations

import numpy as np

from rockblast.materials.eos.jwl import ID as EOS_JWL
from rockblast.materials.table import SHEAR
from rockblast.sph.state import FIXED, GHOST, VISCOUS

COLUMNS = (
    "time_s",
    "step",
    "kinetic_J",
    "internal_J",
    "potential_J",
    "hourglass_J",
    "plastic_J",
    "artificial_J",
    "explosive_chemical_J",
    "explosive_work_J",
    "external_work_J",
    "boundary_J",
    "contact_J",
    "input_J",
    "total_J",
    "error_J",
)
_ACC = ("artificial", "load_work", "boundary_sph")


def _is_sph(system) -> bool:
    return hasattr(system, "state") and hasattr(system.state, "de_av")


def _free_mass(st) -> np.ndarray:
    return np.where((st.flags & GHOST) != 0, 0.0, st.mass)


def _inverse(st) -> np.ndarray:
    """Row of every stable id (the solver re-sorts its particles)."""
    inv = np.empty(int(st.id.max()) + 1, np.int64)
    inv[st.id] = np.arange(st.n)
    return inv


def _rows(st, ids) -> np.ndarray:
    return _inverse(st)[ids]


def _heating(st, rate, ghosts: bool) -> float:
    """Σ m ė over the free particles (a ghost's mass is its FEM's). A plain sum, not
    np.dot: BLAS's threaded dot, called every step between Numba's parallel passes,
    fought them for the cores and took 4 ms a call on 16,000 particles (19 % of the El
    Aljibe quick run) where the sum takes 0.01 ms."""
    return float(np.sum((_free_mass(st) if ghosts else st.mass) * rate))


def load_force(load, st, time: float, inv=None) -> tuple[np.ndarray, np.ndarray]:
    """Rows of a borehole load's wall particles and the force p A n on each (N, N/m in
    2D), as the load's ``apply`` pushes them (evaluated, the venting not advanced)."""
    rows = (_inverse(st) if inv is None else inv)[load.particle]
    return rows, (load.pressure(time, st.x[rows]) * load.area)[:, None] * load.normal


def dashpot_force(system, rows, v) -> np.ndarray:
    """Lysmer–Kuhlemeyer dashpot force on particles ``rows`` moving at ``v``:
    F = −ρA (c_p v_n n + c_s v_t), c_p² = c² + (4/3)G(1 − D)/ρ, c_s² = G(1 − D)/ρ (the
    force of sph.boundaries.viscous_forces times the mass)."""
    st = system.state
    g = system.table.props[st.mat[rows], SHEAR] * (1.0 - st.damage[rows])
    rho, c = st.rho[rows], st.c[rows]
    cp = np.sqrt(c * c + 4.0 / 3.0 * g / rho)
    cs = np.sqrt(g / rho)
    n = st.bnormal[rows]
    vn = np.einsum("ij,ij->i", v, n)[:, None] * n
    area = st.barea[rows]
    if getattr(getattr(system, "config", None), "axisymmetric", False):
        area = area * st.x[rows, 0]  # the ring's area per radian (sph.axisymmetric)
    return -(rho * area)[:, None] * (cp[:, None] * vn + cs[:, None] * (v - vn))


def step_work(f0, v0, f1, v1, dt: float) -> float:
    """Work of a force over one leapfrog step, ½dt (F⁰ + F¹)·½(v⁰ + v¹): the share of
    the step's exact kinetic-energy change ½m(v¹² − v⁰²) = ½dt (a⁰ + a¹)·½(v⁰ + v¹)·m
    (kick–drift–kick) that this force does."""
    return float(0.25 * dt * np.sum((f0 + f1) * (v0 + v1)))


def reference_energy(table: np.ndarray) -> float:
    """E_ref = |E_K + E_I + E_HG|(0) + |W_L| + |W_X| at the end of an energy ``table``
    (rows as :data:`COLUMNS`): the energy the run started with (the potential energy left
    out: its datum is arbitrary) plus what entered; the scale of the relative error."""
    c = {name: j for j, name in enumerate(COLUMNS)}
    first, last = table[0], table[-1]
    start = first[c["kinetic_J"]] + first[c["internal_J"]] + first[c["hourglass_J"]]
    return float(abs(start) + abs(last[c["explosive_work_J"]]) + abs(last[c["external_work_J"]]))


class EnergyRecorder:
    """Per-step integrals and per-output rows of the energy balance (module docstring)."""

    columns = COLUMNS

    def __init__(self, solver):
        self.systems = list(getattr(solver, "systems", [solver]))
        self.sph = [s for s in self.systems if _is_sph(s)]
        self.fem = [s for s in self.systems if hasattr(s, "e_hg")]
        # A coupling (ghost tie) hands its forces to the FEM as external forces: that work
        # is energy passed between the systems, inside the balance, not an input.
        self.coupled = bool(getattr(solver, "couplings", ()))
        self.couplings = [c for c in getattr(solver, "couplings", ()) if hasattr(c, "energies")]
        self.acc = dict.fromkeys(_ACC, 0.0)
        self.e0 = {"mechanical": 0.0, "chemical": 0.0}
        self.rows: list[list[float]] = []
        self.prev: dict[str, np.ndarray] = {}  # forces and velocities of the last step
        self._pending_as = 0.0
        # the dashpots' particles by stable id (their flags are set at build)
        self._dash = [
            np.sort(s.state.id[((s.state.flags & VISCOUS) != 0) & ((s.state.flags & FIXED) == 0)])
            for s in self.sph
        ]
        self._ghosts = [bool(np.any(s.state.flags & GHOST)) for s in self.sph]  # set at build

    def _loads(self, k):
        return [
            (j, ld)
            for j, ld in enumerate(getattr(self.sph[k], "loads", ()))
            if hasattr(ld, "pressure")
        ]

    # --- per step ---------------------------------------------------------------------
    def start(self, solver) -> None:
        """At the start of a fresh run: the reference energies and the initial forces."""
        self.acc = dict.fromkeys(_ACC, 0.0)
        self.rows = []
        self.e0 = {"mechanical": self._mechanical(), "chemical": self._chemical()}
        self.prev = {}
        for k, s in enumerate(self.sph):
            st = s.state
            for j, load in self._loads(k):
                rows, f = load_force(load, st, solver.time)
                self.prev[f"{k}_load{j}_f"], self.prev[f"{k}_load{j}_v"] = f, st.v[rows]
            rows = _rows(st, self._dash[k])
            v = st.v[rows]  # the first force pass pushed with the initial velocity
            self.prev[f"{k}_dash_f"], self.prev[f"{k}_dash_v"] = dashpot_force(s, rows, v), v

    def before_step(self, solver, dt: float) -> None:
        # the artificial-stress heating the coming step uses was set by the last force pass
        self._pending_as = sum(
            _heating(s.state, s.state.de_as, g) for s, g in zip(self.sph, self._ghosts, strict=True)
        )

    def after_step(self, solver, dt: float) -> None:
        a, prev = self.acc, self.prev
        av = sum(
            _heating(s.state, s.state.de_av, g) for s, g in zip(self.sph, self._ghosts, strict=True)
        )
        a["artificial"] += dt * (av + self._pending_as)
        for k, s in enumerate(self.sph):
            st = s.state
            inv = _inverse(st)
            for j, load in self._loads(k):
                key = f"{k}_load{j}"
                rows, f = load_force(load, st, solver.time, inv)
                v = st.v[rows]
                a["load_work"] += step_work(prev[key + "_f"], prev[key + "_v"], f, v, dt)
                prev[key + "_f"], prev[key + "_v"] = f, v
            if not self._dash[k].size:
                continue
            rows = inv[self._dash[k]]
            v = st.v[rows]
            # the force pass saw the mid-step velocity v½ = v − ½dt a (before the last kick)
            f = dashpot_force(s, rows, v - 0.5 * dt * st.acc[rows])
            key = f"{k}_dash"
            a["boundary_sph"] -= step_work(prev[key + "_f"], prev[key + "_v"], f, v, dt)
            prev[key + "_f"], prev[key + "_v"] = f, v

    # --- per output -------------------------------------------------------------------
    def record(self, solver) -> dict:
        """Append the balance at the solver's time; returns it as {column: value}."""
        parts = self._parts()
        ext = 0.0 if self.coupled else float(sum(s.energies()["external"] for s in self.fem))
        bound = self.acc["boundary_sph"] + sum(float(s.energies()["absorbed"]) for s in self.fem)
        contact = self._coupling_energy()
        total = parts["kinetic"] + parts["internal"] + parts["potential"] + parts["hourglass"]
        inputs = self.e0["chemical"] + self.acc["load_work"] + ext
        error = total + bound + contact - self.e0["mechanical"] - self.acc["load_work"] - ext
        row = [
            float(solver.time),
            float(solver.step_count),
            parts["kinetic"],
            parts["internal"],
            parts["potential"],
            parts["hourglass"],
            parts["plastic"],
            self.acc["artificial"],
            self.e0["chemical"],
            self.acc["load_work"],
            ext,
            bound,
            contact,
            inputs,
            total,
            error,
        ]
        self.rows.append(row)
        return dict(zip(COLUMNS, row, strict=True))

    def table(self) -> np.ndarray:
        return np.asarray(self.rows, float).reshape(-1, len(COLUMNS))

    def final(self) -> dict:
        """The last row with ``reference_J`` and ``relative_error`` = |error| / E_ref
        (summary.json): :func:`reference_energy`."""
        if not self.rows:
            return {}
        out = dict(zip(COLUMNS, self.rows[-1], strict=True))
        out["step"] = int(out["step"])
        ref = reference_energy(self.table())
        out["reference_J"] = ref
        out["relative_error"] = abs(out["error_J"]) / ref if ref > 0 else 0.0
        return out

    # --- checkpoint -------------------------------------------------------------------
    def get_state(self) -> dict:
        return {
            **{k: float(v) for k, v in self.acc.items()},
            "e0_mechanical": float(self.e0["mechanical"]),
            "e0_chemical": float(self.e0["chemical"]),
            "rows": self.table(),
            "prev": {k: v.copy() for k, v in self.prev.items()},
        }

    def set_state(self, state: dict) -> None:
        self.acc = {k: float(state[k]) for k in _ACC}
        self.prev = {k: np.array(v, float) for k, v in state["prev"].items()}
        self.e0 = {
            "mechanical": float(state["e0_mechanical"]),
            "chemical": float(state["e0_chemical"]),
        }
        self.rows = [list(map(float, r)) for r in np.atleast_2d(state["rows"]) if len(r)]

    # --- pieces -----------------------------------------------------------------------
    def _coupling_energy(self) -> float:
        """E_C: what the couplings hold in their springs and have dissipated (J, J/m)."""
        return float(sum(sum(c.energies().values()) for c in self.couplings))

    def _parts(self) -> dict:
        out = dict.fromkeys(("kinetic", "internal", "potential", "hourglass", "plastic"), 0.0)
        for s in self.sph:
            e = s.energies()
            out["kinetic"] += e["kinetic"]
            out["internal"] += e["internal"]
            out["potential"] += e["potential"]
            out["plastic"] += float(np.sum(_free_mass(s.state) * s.state.w_plastic))
        for s in self.fem:
            e = s.energies()
            out["kinetic"] += e["kinetic"]
            out["internal"] += e["internal"]
            out["hourglass"] += e["hourglass"]
            out["plastic"] += e["plastic"]
        return out

    def _mechanical(self) -> float:
        p = self._parts()
        return p["kinetic"] + p["internal"] + p["potential"] + p["hourglass"]

    def _chemical(self) -> float:
        total = 0.0
        for s in self.sph:
            st = s.state
            jwl = s.table.eos_id[st.mat] == EOS_JWL
            total += float(np.sum((_free_mass(st) * st.e)[jwl]))
        return total
