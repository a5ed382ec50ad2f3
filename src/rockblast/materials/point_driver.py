"""Single-material-point driver: strength/EOS models along prescribed strain or mixed paths.

The point carries the solver's state (deviatoric S, density, specific energy, plastic
strain, damage, internal variables) and is advanced by the same compiled point functions
the solvers call (rht_update.py, jh2.py, strength/compiled.py), with the EOS pressure held
during each return as in a hydrocode. Mixed control: the axial log-strain increment is
prescribed and the two lateral ones (kept equal, so σ_yy = σ_zz) are iterated by a secant
method until the lateral stress equals its target (0 for uniaxial paths, −σ3 under
confinement). Paths: ``uniaxial-compression``, ``uniaxial-tension``, ``triaxial``
(hydrostatic σ3 first, then axial compression at lateral stress −σ3), ``hydrostatic``
(load to the given pressure and unload) and ``cyclic`` (compression cycles of growing
amplitude, each unloaded to the confining stress). Stresses are tension positive in the
arrays; ``peak_stress_Pa`` is the magnitude of the largest axial stress (the largest
pressure for ``hydrostatic``). The strain rate is the axial one and is what the model's
rate factors see (for RHT: F_c, F_t of that rate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rockblast.errors import InputError

PATHS = ("uniaxial-compression", "uniaxial-tension", "triaxial", "hydrostatic", "cyclic")
_ARRAYS = (
    "time_s",
    "axial_strain",
    "lateral_strain",
    "volumetric_strain",
    "axial_stress_Pa",
    "lateral_stress_Pa",
    "pressure_Pa",
    "q_Pa",
    "damage",
    "plastic_strain",
    "dissipated_J_kg",
    "work_J_kg",
)


@dataclass
class PointModel:
    """Flattened model of one material point (built by :func:`point_model`)."""

    name: str
    update: object  # (S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, D) -> (w, dλ, D)
    pressure: object  # (rho, e, sv) -> p  (may update sv, e.g. the p–α compaction)
    p_floor: object  # (D, eps_rate) -> most negative pressure carried (Pa)
    rho0: float
    shear: float
    nsv: int
    bulk: float = 0.0


def point_model(strength, eos=None, failure=None, name: str = "", density=None) -> PointModel:
    """A :class:`PointModel` from parameter dataclasses (RHT, JH-2 or any registered one);
    ``density``: the material's, for models whose EOS and strength do not carry one."""
    from rockblast.materials.eos.compiled import eos_pressure_sound
    from rockblast.materials.registry import unit_for
    from rockblast.materials.strength import compiled

    spar = np.asarray(strength.to_array(), dtype=np.float64)
    sid = strength.MODEL_ID
    unit = unit_for(strength)
    fid = 0 if failure is None else failure.MODEL_ID
    fpar = None if failure is None else np.asarray(failure.to_array(), dtype=np.float64)

    def update(S, p, rate, spin, dt, er, ep, sv, rho, e, d):
        w, dl, d = compiled.strength_update(sid, spar, S, p, rate, spin, dt, er, ep, sv, rho, e, d)
        if fid:
            d = compiled.failure_update(fid, fpar, S, p, rate, dt, d)
        return w, dl, d

    if unit.own_pressure is not None:  # the model carries its EOS (RHT's p–α)

        def pressure(rho, e, sv):
            return unit.own_pressure(spar, rho, e, sv)

        rho0 = float(density if density is not None else strength.density)
    else:
        if eos is None and hasattr(strength, "polynomial_eos"):
            eos = strength.polynomial_eos()
        if eos is None:
            raise InputError("eos", None, f"{name or strength.MODEL} needs an EOS")
        eid, epar = eos.MODEL_ID, np.asarray(eos.to_array(), dtype=np.float64)

        def pressure(rho, e, sv):
            return eos_pressure_sound(eid, epar, rho, e)[0]

        rho0 = float(
            density if density is not None else getattr(eos, "rho0", None) or strength.density
        )
    lim = unit.tension_limit_nb
    floor = (lambda d, r: -math.inf) if lim is None else (lambda d, r: lim(spar, d, r))
    m = PointModel(name, update, pressure, floor, rho0, float(spar[0]), len(unit.state))
    h = 1e-6
    sv = np.zeros(max(m.nsv, 1))
    m.bulk = (
        m.pressure(m.rho0 * (1 + h), 0.0, sv.copy()) - m.pressure(m.rho0 * (1 - h), 0.0, sv.copy())
    ) / (2 * h)
    return m


@dataclass
class _State:
    rho: float
    sv: np.ndarray
    S: np.ndarray = field(default_factory=lambda: np.zeros(6))
    eps: np.ndarray = field(default_factory=lambda: np.zeros(6))
    p: float = 0.0
    e: float = 0.0
    eps_p: float = 0.0
    damage: float = 0.0
    time: float = 0.0
    w_dis: float = 0.0
    w_ext: float = 0.0

    def sigma(self):
        return self.S - self.p * np.array([1, 1, 1, 0, 0, 0.0])

    def copy(self):
        return _State(
            self.rho,
            self.sv.copy(),
            self.S.copy(),
            self.eps.copy(),
            self.p,
            self.e,
            self.eps_p,
            self.damage,
            self.time,
            self.w_dis,
            self.w_ext,
        )


def _step(m: PointModel, st: _State, deps, dt: float, rate: float) -> _State:
    """Advance by the log-strain increment ``deps`` (Voigt tensor components) over dt."""
    new = st.copy()
    new.rho = st.rho * math.exp(-(deps[0] + deps[1] + deps[2]))
    rho_mid = 0.5 * (st.rho + new.rho)
    dw = lambda s: (s[:3] @ deps[:3] + 2.0 * s[3:] @ deps[3:]) / rho_mid
    s_old = st.sigma()
    e_pred = st.e + dw(s_old)
    p = max(m.pressure(new.rho, e_pred, new.sv), m.p_floor(st.damage, rate))
    w, dl, d = m.update(
        new.S, p, deps / dt, np.zeros(3), dt, rate, st.eps_p, new.sv, new.rho, e_pred, st.damage
    )
    new.p, new.eps_p, new.damage = p, st.eps_p + dl, d
    dwork = dw(0.5 * (s_old + new.sigma()))
    new.e = st.e + dwork
    new.eps = st.eps + deps
    new.time, new.w_dis, new.w_ext = st.time + dt, st.w_dis + w, st.w_ext + dwork
    return new


def _mixed_step(m, st, d_ax, target, dt, rate, x0, iso=False, tol=1e-9):
    """Step with axial increment ``d_ax`` and lateral increments x found so that the lateral
    stress equals ``target`` (``iso``: all three increments x, target on the pressure)."""
    slope = 3.0 * m.bulk if iso else 2.0 * m.bulk + 2.0 * m.shear / 3.0
    inc = lambda x: np.array([x if iso else d_ax, x, x, 0.0, 0.0, 0.0])
    res = lambda s: (-s.p if iso else s.sigma()[1]) - target
    x, new = x0, _step(m, st, inc(x0), dt, rate)
    r = res(new)
    scale = tol * max(abs(target), abs(new.sigma()[0]), 1e6)
    for _ in range(60):
        if abs(r) <= scale:
            return new, x, True
        x1 = x - r / slope
        new1 = _step(m, st, inc(x1), dt, rate)
        r1 = res(new1)
        if x1 != x and (r1 - r) / (x1 - x) > 1e-4 * slope:
            slope = (r1 - r) / (x1 - x)
        x, r, new = x1, r1, new1
    # kinks (pressure cutoff, surface branches) can stall the secant: the lateral stress
    # is non-decreasing in x, so bracket the root and bisect
    h = abs(x) + abs(d_ax) + 1e-12
    lo, hi = (x, x + h) if r < 0.0 else (x - h, x)
    for _ in range(60):
        if res(_step(m, st, inc(lo), dt, rate)) > 0.0:
            lo, h = lo - h, 2 * h
        elif res(_step(m, st, inc(hi), dt, rate)) < 0.0:
            hi, h = hi + h, 2 * h
        else:
            break
    for _ in range(200):
        x = 0.5 * (lo + hi)
        new = _step(m, st, inc(x), dt, rate)
        r = res(new)
        if abs(r) <= scale or hi - lo <= 1e-15 * h:
            break
        lo, hi = (x, hi) if r < 0.0 else (lo, x)
    return new, x, abs(r) <= 1e3 * scale


class _Recorder:
    def __init__(self):
        self.rows, self.bad = [], 0

    def add(self, st: _State, ok: bool = True):
        sig = st.sigma()
        q = math.sqrt(1.5 * (st.S[:3] @ st.S[:3] + 2.0 * st.S[3:] @ st.S[3:]))
        self.rows.append(
            (
                st.time,
                st.eps[0],
                st.eps[1],
                st.eps[:3].sum(),
                sig[0],
                sig[1],
                st.p,
                q,
                st.damage,
                st.eps_p,
                st.w_dis,
                st.w_ext,
            )
        )
        self.bad += not ok


def _probe_peak_strain(m, rate, sign, target, st0):
    """Axial strain at the peak of a coarse run (sets the step size of the real one)."""
    de = 2e-5
    for _ in range(4):
        st, x, best, at = st0.copy(), 0.0, 0.0, de
        for k in range(1, 1500):
            st, x, _ = _mixed_step(m, st, sign * de, target, de / rate, rate, x)
            s = abs(st.sigma()[0] - target)
            if s > best:
                best, at = s, k * de
            elif s < 0.9 * best or st.damage >= 1.0:
                break
        if at > 5 * de:
            return at
        de /= 20.0
    return at


def run_path(
    m: PointModel,
    path: str,
    confinement: float = 0.0,
    strain_rate: float = 1e-6,
    max_strain: float | None = None,
    n_fine: int = 400,
) -> dict:
    """Run ``path``; returns the path arrays and the headline numbers (see module doc)."""
    if path not in PATHS:
        raise InputError("path", path, f"must be one of {', '.join(PATHS)}")
    if not strain_rate > 0.0:
        raise InputError("strain_rate", strain_rate, "must be > 0")
    if not confinement >= 0.0:
        raise InputError("confinement", confinement, "must be >= 0 (compression positive)")
    if path == "hydrostatic" and confinement == 0.0:
        confinement = 1e9  # default final pressure of the hydrostatic path
    st, rec = _State(m.rho0, np.zeros(max(m.nsv, 1))), _Recorder()
    rec.add(st)
    if path == "hydrostatic":
        return _hydrostatic(m, st, rec, confinement, strain_rate, n_fine)
    target, sign, x = 0.0, -1.0, 0.0
    if path in ("triaxial", "cyclic") and confinement > 0.0:
        target = -confinement
        for k in range(1, 101):  # stress-controlled hydrostatic preload to σ3
            st, _, ok = _mixed_step(
                m,
                st,
                0.0,
                -confinement * k / 100,
                1.0,
                strain_rate,
                -confinement / (300 * m.bulk),
                iso=True,
            )
            rec.add(st, ok)
    if path == "uniaxial-tension":
        sign = 1.0
    eps_pk = _probe_peak_strain(m, strain_rate, sign, target, st)
    if max_strain is None:
        max_strain = max(10.0 * eps_pk, 0.03)
    if path == "cyclic":
        return _cyclic(m, st, rec, target, eps_pk, strain_rate, max_strain, n_fine, confinement)
    d, eps0, tail = eps_pk / n_fine, st.eps[0], 0
    while abs(st.eps[0] - eps0) < max_strain and tail < 30:
        st, x, ok = _mixed_step(m, st, sign * d, target, d / strain_rate, strain_rate, x)
        rec.add(st, ok)
        if abs(st.eps[0] - eps0) > 1.2 * eps_pk:
            d = min(1.01 * d, 0.25 * eps_pk)
        tail += st.damage >= 1.0
    return _result(rec, path, confinement, strain_rate, "axial")


def _cyclic(m, st, rec, target, eps_pk, rate, max_strain, n_fine, confinement):
    d, eps0, x = eps_pk / (n_fine / 2), st.eps[0], 0.0
    for amp in (0.5, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 5.0):
        amp_strain = min(amp * eps_pk, max_strain)
        while eps0 - st.eps[0] < amp_strain:
            st, x, ok = _mixed_step(m, st, -d, target, d / rate, rate, x)
            rec.add(st, ok)
        for _ in range(20 * n_fine):  # unload until the axial stress is back at the target
            if st.sigma()[0] >= target - 1e-9 * max(abs(target), 1e6):
                break
            new, x1, ok = _mixed_step(m, st, d, target, d / rate, rate, x)
            if new.sigma()[0] > target:  # unloading is elastic: land on the target linearly
                f = (target - st.sigma()[0]) / (new.sigma()[0] - st.sigma()[0])
                new, x1, ok = _mixed_step(m, st, f * d, target, f * d / rate, rate, f * x)
            st, x = new, x1
            rec.add(st, ok)
        if amp_strain >= max_strain:
            break
    return _result(rec, "cyclic", confinement, rate, "axial")


def _hydrostatic(m, st, rec, p_max, rate, n):
    d = p_max / m.bulk / n
    for direction in (-1.0, 1.0):
        for _ in range(20 * n):
            if (direction < 0 and st.p >= p_max) or (direction > 0 and st.p <= 0.0):
                break
            st = _step(m, st, np.array([direction * d] * 3 + [0.0] * 3), d / rate, rate)
            rec.add(st)
    return _result(rec, "hydrostatic", p_max, rate, "pressure")


def _result(rec, path, confinement, rate, peak_of):
    data = {k: np.array(v) for k, v in zip(_ARRAYS, zip(*rec.rows, strict=True), strict=True)}
    mag = data["pressure_Pa"] if peak_of == "pressure" else -data["axial_stress_Pa"]
    if path == "uniaxial-tension":
        mag = data["axial_stress_Pa"]
    i = int(np.argmax(mag))
    return {
        "path": path,
        "confinement_Pa": confinement,
        "strain_rate_1_s": rate,
        "peak_stress_Pa": float(mag[i]),
        "peak_axial_strain": float(data["axial_strain"][i]),
        "peak_pressure_Pa": float(data["pressure_Pa"][i]),
        "peak_q_Pa": float(data["q_Pa"][i]),
        "final_damage": float(data["damage"][-1]),
        "dissipated_energy_J_kg": float(data["dissipated_J_kg"][-1]),
        "unconverged_steps": rec.bad,
        "n_points": len(rec.rows),
        "data": data,
    }
