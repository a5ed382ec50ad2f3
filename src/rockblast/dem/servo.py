"""Servo-controlled walls that bring a bonded specimen to an in-situ stress before the
blast (a load of rockblast.dem.system; docs/dem.md, "Blast loading").

Four frictionless planar walls (left, right, bottom, top) push the discs they overlap with
the rock's normal contact stiffness, f = k_n max(r − s, 0) (s the centre's distance to
the wall, on its inner side). Each wall's stress is σ = Σf/(L t) (L the current length of
the box side, t the thickness), and PFC's servo moves the wall inwards with

    u̇ = G (σ_target − σ),   G = α L t / (k_n N_c Δt)

(Itasca, PFC 5.0 documentation, "servo mechanism"; Potyondy & Cundall 2004, IJRMMS
41:1329–1364, §3.1 step 3): with N_c wall contacts, the stress change of one step is at
most α times the error, α < 1 for stability (ASSUMED α = 0.5, PFC's usual choice);
``max_speed`` limits the wall speed besides (a fast wall sends a wave into the specimen).
The gain uses the previous step's N_c (at least 1). In a layered rock each disc meets the
wall with its own group's k_n (the system's ``disc_kn``) and the gain takes ``kn`` (give the
stiffest: ASSUMED, the step then stays stable on the softer discs too). :meth:`drive`
turns walls from stress to strain control (a set inward speed: the platens of a biaxial
test, rockblast.dem.biaxial) while the others keep their stress. Once settled,
:meth:`reaction` gives the walls' forces on the discs, which
rockblast.dem.viscous.ConstantForces keeps applying when the walls give way to a viscous
boundary (rockblast.dem.blast_model).
"""

from __future__ import annotations

import math

import numpy as np

from rockblast.errors import InputError

# wall k: the axis it is normal to and the direction it pushes the discs (inwards)
_AXIS = (0, 0, 1, 1)
_INWARD = (1.0, -1.0, 1.0, -1.0)


class ServoBox:
    """Servo walls at ``box`` = (x0, x1, y0, y1) holding ``target`` (Pa, compression
    positive; a number, or (σ_xx, σ_yy)) with the contact stiffness ``kn`` (N/m for the
    thickness); ``sigma`` the walls' last stresses (left, right, bottom, top)."""

    book = "boundary"

    def __init__(self, box, target, kn, thickness=1.0, alpha=0.5, max_speed=1.0):
        self.pos = np.asarray(box, float).reshape(4).copy()
        if not (self.pos[1] > self.pos[0] and self.pos[3] > self.pos[2]):
            raise InputError("box", self.pos.tolist(), "must be (x0, x1, y0, y1), x1 > x0, y1 > y0")
        tgt = np.broadcast_to(np.asarray(target, float), (2,))
        if not np.all(np.isfinite(tgt) & (tgt >= 0)):
            raise InputError("target", target, "must be ≥ 0 (compression positive)")
        self.target = tgt[[0, 0, 1, 1]].copy()
        for name, val in (("kn", kn), ("thickness", thickness), ("max_speed", max_speed)):
            if not (math.isfinite(val) and val > 0):
                raise InputError(name, val, "must be positive")
        if not (0 < alpha < 1):
            raise InputError("alpha", alpha, "must be in (0, 1)")
        self.kn, self.thickness = float(kn), float(thickness)
        self.alpha, self.max_speed = float(alpha), float(max_speed)
        self.sigma = np.zeros(4)
        self.contacts = np.zeros(4)
        self.rate = np.full(4, np.nan)  # inward speed of a driven wall (nan: servo)

    def drive(self, walls, speed: float) -> None:
        """Move ``walls`` (indices: 0 left, 1 right, 2 bottom, 3 top) inwards at ``speed``
        (m/s; negative: outwards) instead of servoing their stress."""
        if not math.isfinite(speed):
            raise InputError("speed", speed, "must be a finite speed")
        self.rate[list(walls)] = float(speed)

    def lengths(self) -> np.ndarray:
        """The current lengths of the walls (left, right, bottom, top)."""
        h, w = self.pos[3] - self.pos[2], self.pos[1] - self.pos[0]
        return np.array([h, h, w, w])

    def _overlaps(self, x, r):
        """(n, 4) overlaps of the discs with the walls (≤ 0: no contact)."""
        p = self.pos
        return np.column_stack([
            p[0] - (x[:, 0] - r), (x[:, 0] + r) - p[1], p[2] - (x[:, 1] - r), (x[:, 1] + r) - p[3]
        ])  # fmt: skip

    def reaction(self, x, r, kn=None):
        """The walls' forces on the discs now: (index, force (k, 2)), one row per disc;
        ``kn`` each disc's wall stiffness (default the box's)."""
        over = np.maximum(self._overlaps(x, r), 0.0)
        k_d = self.kn if kn is None else np.asarray(kn, float)
        f = np.zeros((len(r), 2))
        for k in range(4):
            f[:, _AXIS[k]] += _INWARD[k] * k_d * over[:, k]
        idx = np.flatnonzero(np.any(over > 0, axis=1))
        return idx, f[idx]

    def apply(self, system, t, v, out) -> None:
        dt = system._dt
        length = self.lengths()
        if dt > 0.0:
            gain = (
                self.alpha * length * self.thickness / (self.kn * np.maximum(self.contacts, 1) * dt)
            )
            speed = np.clip(gain * (self.target - self.sigma), -self.max_speed, self.max_speed)
            speed = np.where(np.isnan(self.rate), speed, self.rate)
            self.pos += np.asarray(_INWARD) * speed * dt
        s = system.state
        over = self._overlaps(s.x, s.r)
        on = over > 0.0
        kd = self.kn if len(system.groups) == 1 else system.disc_kn()[:, None]
        force = kd * np.where(on, over, 0.0)
        for k in range(4):
            out[:, _AXIS[k]] += _INWARD[k] * force[:, k]
        self.sigma = force.sum(axis=0) / (self.lengths() * self.thickness)
        self.contacts = on.sum(axis=0).astype(float)

    def get_state(self) -> dict:
        return {
            "pos": self.pos.copy(),
            "sigma": self.sigma.copy(),
            "contacts": self.contacts.copy(),
            "rate": self.rate.copy(),
        }

    def set_state(self, state: dict) -> None:
        self.pos = np.array(state["pos"], float)
        self.sigma = np.array(state["sigma"], float)
        self.contacts = np.array(state["contacts"], float)
        self.rate = np.array(state.get("rate", np.full(4, np.nan)), float)


def settle(system, servo: ServoBox, tol=0.02, chunk=200, max_steps=40000, quiet=1e-3) -> int:
    """Step ``system`` (which carries ``servo``) until every wall's stress is within
    ``tol`` of its target and the kinetic energy below ``quiet`` × the springs' and bonds'
    strain energy, checked every ``chunk`` steps; returns the steps taken (InputError
    ``max_steps`` when it does not settle)."""
    dt = system.stable_dt()
    done = 0
    while done < max_steps:
        system.advance(chunk, dt)
        done += chunk
        en = system.energies()
        err = np.abs(servo.sigma - servo.target) / np.maximum(servo.target, 1e-300)
        if np.all(err < tol) and en["kinetic"] < quiet * (en["stored"] + en.get("bond", 0.0)):
            return done
    raise InputError("max_steps", max_steps, "the servo walls did not settle")


__all__ = ["ServoBox", "settle"]
