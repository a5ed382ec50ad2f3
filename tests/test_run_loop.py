"""The solver-independent time loop, driven by toy solvers defined here (not the SPH engine).

Toys:
- GravityToy: free particles under gravity; "verlet" is exact for constant acceleration,
  "euler" (symplectic Euler, with optional random kicks from its own PCG64 generator) makes
  the trajectory depend on every step size, so any change in the dt sequence shows up.
  It re-orders its particles every few steps (ids stay), like a solver's spatial sort.
- OscillatorToy: damped oscillators integrated by RK4, compared with the exact solution.
"""

from __future__ import annotations

import io
import json
import os
import signal

import numpy as np
import pytest

from rockblast.errors import InputError, InstabilityError
from rockblast.run import ClusterMonitor, LineMonitor, PointMonitor, Solver, run
from rockblast.run.checkpoint import read_checkpoint
from rockblast.run.loop import choose_dt, output_time
from rockblast.run.monitors import Sample, kernel_average
from rockblast.run.progress import Progress
from rockblast.run.step import march

G = np.array([0.0, -9.81])


class GravityToy:
    def __init__(
        self,
        n=12,
        scheme="euler",
        kicks=0.0,
        shuffle_every=7,
        seed=1,
        nan_at=None,
        nan_particle=3,
        sigint_at=None,
        crash_at=None,
    ):
        rng = np.random.default_rng(seed)
        self.x = rng.uniform(0.0, 10.0, (n, 2))
        self.v = rng.normal(0.0, 5.0, (n, 2))
        self.id = np.arange(n, dtype=np.int64)
        self.mass = rng.uniform(1.0, 2.0, n)
        self.material = (self.id % 3).astype(np.int32)
        self.rng = np.random.default_rng(seed + 1)
        self.time, self.step_count = 0.0, 0
        self.scheme, self.kicks, self.shuffle_every = scheme, kicks, shuffle_every
        self.nan_at, self.nan_particle = nan_at, nan_particle
        self.sigint_at, self.crash_at = sigint_at, crash_at
        self.dts = []

    def stable_dt(self):
        return 0.01 / (1.0 + 0.1 * float(np.max(np.abs(self.v))))  # changes with the state

    def step(self, dt):
        self.dts.append((dt, self.stable_dt()))
        if self.scheme == "verlet":
            self.x = self.x + self.v * dt + 0.5 * G * dt * dt
            self.v = self.v + G * dt
        else:
            kick = self.kicks * np.sqrt(dt) * self.rng.standard_normal(self.v.shape)
            self.v = self.v + G * dt + kick
            self.x = self.x + self.v * dt
        self.time += dt
        self.step_count += 1
        if self.shuffle_every and self.step_count % self.shuffle_every == 0:
            perm = self.rng.permutation(len(self.id))
            for name in ("x", "v", "id", "mass", "material"):
                setattr(self, name, getattr(self, name)[perm])
        if self.step_count == self.nan_at:
            self.v[np.nonzero(self.id == self.nan_particle)[0][0], 0] = np.nan
        if self.step_count == self.sigint_at:
            os.kill(os.getpid(), signal.SIGINT)
        if self.step_count == self.crash_at:
            raise RuntimeError("simulated crash")

    def check(self):
        bad = ~(np.isfinite(self.x).all(axis=1) & np.isfinite(self.v).all(axis=1))
        if bad.any():
            raise InstabilityError(
                self.time,
                self.step_count,
                self.id[bad].tolist(),
                self.material[bad].tolist(),
                "non-finite position or velocity",
            )

    def fields(self):
        n = len(self.id)
        rho = np.full(n, 2000.0)
        stress = np.zeros((n, 6))
        stress[:, 0], stress[:, 3], stress[:, 5] = self.x[:, 0], self.x[:, 1], -self.x[:, 0]
        return {
            "x": self.x.copy(),
            "v": self.v.copy(),
            "rho": rho,
            "p": -self.x[:, 1] * 10.0,
            "stress": stress,
            "damage": np.zeros(n),
            "material": self.material.copy(),
            "mass": self.mass.copy(),
            "e": 0.5 * np.sum(self.v**2, axis=1),
            "id": self.id.copy(),
        }

    def get_state(self):
        return {
            "x": self.x.copy(),
            "v": self.v.copy(),
            "id": self.id.copy(),
            "mass": self.mass.copy(),
            "material": self.material.copy(),
            "time": self.time,
            "step_count": self.step_count,
            "rng": self.rng.bit_generator.state,
        }

    def set_state(self, s):
        for name in ("x", "v", "id", "mass", "material"):
            setattr(self, name, np.array(s[name]))
        self.time, self.step_count = s["time"], s["step_count"]
        self.rng.bit_generator.state = s["rng"]


def gravity_exact(x0, v0, t):
    return x0 + v0 * t + 0.5 * G * t * t, v0 + G * t


class OscillatorToy:
    """u'' + 2ζω u' + ω² u = 0 per particle, along x about an anchor; RK4 steps."""

    def __init__(self, n=5):
        self.omega = np.linspace(2.0, 10.0, n)
        self.zeta = np.linspace(0.02, 0.3, n)
        self.anchor = np.stack([np.arange(n, dtype=float), np.zeros(n)], axis=1)
        self.u, self.w = np.linspace(0.5, 1.0, n), np.linspace(-1.0, 1.0, n)
        self.time, self.step_count = 0.0, 0

    def stable_dt(self):  # varies in time so that steps never line up with outputs by luck
        return 0.02 * 2 * np.pi / self.omega.max() * (1.0 + 0.4 * np.sin(7.0 * self.time))

    def _rate(self, u, w):
        return w, -2.0 * self.zeta * self.omega * w - self.omega**2 * u

    def step(self, dt):
        u, w = self.u, self.w
        k1 = self._rate(u, w)
        k2 = self._rate(u + 0.5 * dt * k1[0], w + 0.5 * dt * k1[1])
        k3 = self._rate(u + 0.5 * dt * k2[0], w + 0.5 * dt * k2[1])
        k4 = self._rate(u + dt * k3[0], w + dt * k3[1])
        self.u = u + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        self.w = w + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        self.time += dt
        self.step_count += 1

    def check(self):
        pass

    def fields(self):
        x = self.anchor.copy()
        x[:, 0] += self.u
        v = np.stack([self.w, np.zeros_like(self.w)], axis=1)
        n = len(self.u)
        return {"x": x, "v": v, "rho": np.ones(n), "p": self.u.copy(), "id": np.arange(n)}

    def get_state(self):
        return {
            "u": self.u.copy(),
            "w": self.w.copy(),
            "time": self.time,
            "step_count": self.step_count,
        }

    def set_state(self, s):
        self.u, self.w, self.time, self.step_count = s["u"], s["w"], s["time"], s["step_count"]

    def exact(self, t, u0, w0):
        a = self.zeta * self.omega
        wd = self.omega * np.sqrt(1.0 - self.zeta**2)
        return np.exp(-a * t) * (u0 * np.cos(wd * t) + (w0 + a * u0) / wd * np.sin(wd * t))


def snapshot_times(path):
    import h5py

    with h5py.File(path, "r") as f:
        groups = [f["snapshots"][k] for k in sorted(f["snapshots"])]
        return [g.attrs["time"] for g in groups], [g.attrs["requested_time"] for g in groups]


def test_toys_implement_the_protocol():
    assert isinstance(GravityToy(), Solver) and isinstance(OscillatorToy(), Solver)


@pytest.mark.parametrize("end,interval", [(1.0, 0.1), (0.95, 0.1), (0.3, 0.07)])
def test_outputs_land_exactly_on_requested_times(tmp_path, end, interval):
    toy = OscillatorToy()
    res = run(toy, end, interval, tmp_path, progress=False, checkpoint_every_s=None)
    k_max = int(np.floor(end / interval + 1e-9))
    expected = [k * interval for k in range(k_max + 1) if k * interval < end - 1e-9 * interval]
    expected.append(end)
    assert res.output_times == expected  # exact float equality, not approximate
    times, requested = snapshot_times(res.snapshots)
    assert times == expected and requested == expected
    assert toy.time == end and res.completed


def test_outputs_exact_even_if_the_solver_clock_rounds_differently(tmp_path):
    class HalfStepClock(OscillatorToy):  # e.g. a leapfrog that advances time in two halves
        def step(self, dt):
            t = self.time
            super().step(dt)
            self.time = t + 0.5 * dt + 0.5 * dt

    res = run(HalfStepClock(), 0.7, 0.07, tmp_path, progress=False, checkpoint_every_s=None)
    assert res.output_times == [k * 0.07 for k in range(10)] + [0.7]


def test_oscillator_trajectory_matches_exact_solution(tmp_path):
    from rockblast.io.hdf5 import read_snapshot

    toy = OscillatorToy()
    u0, w0 = toy.u.copy(), toy.w.copy()
    res = run(toy, 2.0, 0.1, tmp_path, progress=False, checkpoint_every_s=None)
    errs = []
    for i, t in enumerate(res.output_times):
        snap = read_snapshot(res.snapshots, i)
        errs.append(np.max(np.abs(snap["p"] - toy.exact(t, u0, w0))))
        assert snap["x"].shape == (5, 2)  # padding removed on read
    # RK4 global error ~ (ωh)⁴ω t/120 ≈ 4e-5 here; an output off by one step would be ~1e-1.
    assert max(errs) < 1e-4
    assert max(errs) > 0.0  # the check is not vacuous: RK4 is not exact


def test_verlet_gravity_equals_parabola_with_variable_steps(tmp_path):
    toy = GravityToy(scheme="verlet", shuffle_every=5)
    x0, v0, ids0 = toy.x.copy(), toy.v.copy(), toy.id.copy()
    run(toy, 0.5, 0.1, tmp_path, progress=False, checkpoint_every_s=None)
    order = np.argsort(toy.id)
    xe, ve = gravity_exact(x0[np.argsort(ids0)], v0[np.argsort(ids0)], 0.5)
    np.testing.assert_allclose(toy.x[order], xe, rtol=0, atol=1e-12)
    np.testing.assert_allclose(toy.v[order], ve, rtol=0, atol=1e-12)
    assert len({round(d, 15) for d, _ in toy.dts}) > 5  # the step size really varied


def test_steps_never_exceed_stable_dt_and_avoid_slivers(tmp_path):
    toy = GravityToy()
    run(toy, 0.5, 0.033, tmp_path, progress=False, checkpoint_every_s=None)
    dts = np.array(toy.dts)
    assert np.all(dts[:, 0] <= dts[:, 1] * (1 + 1e-6))
    # every step is at least half the stable step, except those landing on an output
    short = dts[:, 0] < 0.5 * dts[:, 1]
    assert short.sum() <= int(np.ceil(0.5 / 0.033)) + 1


def test_choose_dt():
    assert choose_dt(0.3, 1.0) == (0.3, True)
    assert choose_dt(1.5, 1.0) == (0.75, False)
    assert choose_dt(5.0, 1.0) == (1.0, False)
    assert choose_dt(1.0 + 1e-12, 1.0) == (1.0 + 1e-12, True)  # round-off: no extra step
    assert output_time(0.0, 0.1, 0.95, 9) == pytest.approx(0.9)
    assert output_time(0.0, 0.1, 0.95, 10) == 0.95


def test_point_and_cluster_monitors_follow_ids_through_reordering(tmp_path):
    from rockblast.io.csv import read_history_csv

    toy = GravityToy(scheme="verlet", shuffle_every=3)
    x0, v0, m0 = toy.x.copy(), toy.v.copy(), toy.mass.copy()  # ids 0..n-1 = rows at start
    pid = 5
    mons = [
        PointMonitor("near5", x0[pid] + [0.01, -0.01], fields=("x", "v"), every=3),
        ClusterMonitor("c", [1, 4, 7, 9]),
        LineMonitor("line", [x0[2], x0[8]], fields=("p",), every=2),
    ]
    res = run(toy, 0.4, 0.1, tmp_path, monitors=mons, progress=False, checkpoint_every_s=None)
    cols, h = read_history_csv(res.monitor_csv["near5"])
    assert cols == ["time_s", "step", "x_x_m", "x_y_m", "v_x_m_s", "v_y_m_s"]
    steps = h[:, 1].astype(int)
    assert np.all((steps % 3 == 0) | (steps == toy.step_count)) and steps[-1] == toy.step_count
    for t, row in zip(h[:, 0], h[:, 2:], strict=True):
        xe, ve = gravity_exact(x0[pid], v0[pid], t)
        np.testing.assert_allclose(row, np.concatenate([xe, ve]), atol=1e-12, rtol=0)
    cols, h = read_history_csv(res.monitor_csv["c"])
    sel = [1, 4, 7, 9]
    for t, row in zip(h[:, 0], h[:, 2:], strict=True):
        xe, ve = gravity_exact(x0[sel], v0[sel], t)
        m = m0[sel]
        expect = np.concatenate(
            [(m[:, None] * xe).sum(0) / m.sum(), (m[:, None] * ve).sum(0) / m.sum(), [m.sum()]]
        )
        np.testing.assert_allclose(row, expect, atol=1e-11, rtol=1e-13)
    cols, h = read_history_csv(res.monitor_csv["line"])
    assert cols == ["time_s", "step", "p_Pa[0]", "p_Pa[1]"]
    t = h[-1, 0]
    np.testing.assert_allclose(
        h[-1, 2:], [-10 * gravity_exact(x0[i], v0[i], t)[0][1] for i in (2, 8)], atol=1e-10
    )


def test_kernel_average_against_direct_sum():
    g = np.arange(-5, 6) * 0.1
    x = np.array([(a, b) for a in g for b in g])
    f = {
        "x": x,
        "p": 3.0 + 2.0 * x[:, 0] - 5.0 * x[:, 1],
        "rho": np.full(len(x), 2.0),
        "mass": np.linspace(1.0, 2.0, len(x)),
        "c": np.full(len(x), 7.0),
    }
    s = Sample(f)
    assert kernel_average(s, np.array([0.03, -0.02]), 0.25, ["c"])[0] == pytest.approx(
        7.0, abs=1e-14
    )
    # direct sum written out particle by particle
    point, R = np.array([0.03, -0.02]), 0.25
    num = den = 0.0
    for j in range(len(x)):
        q = np.hypot(*(x[j] - point)) / R
        if q < 1.0:
            w = (1 - q) ** 4 * (1 + 4 * q) * f["mass"][j] / f["rho"][j]
            num, den = num + w * f["p"][j], den + w
    assert kernel_average(s, point, R, ["p"])[0] == pytest.approx(num / den, rel=1e-13)
    # equal masses and a lattice point: symmetry makes a linear field exact
    f["mass"] = np.ones(len(x))
    assert kernel_average(Sample(f), np.array([0.0, 0.0]), 0.25, ["p"])[0] == pytest.approx(
        3.0, abs=1e-13
    )
    assert np.isnan(kernel_average(s, np.array([10.0, 10.0]), 0.25, ["p"])[0])


def test_nan_raises_names_particle_and_keeps_last_good_checkpoint(tmp_path):
    k, pid = 23, 7
    toy = GravityToy(nan_at=k, nan_particle=pid)
    with pytest.raises(InstabilityError) as err:
        run(
            toy,
            1.0,
            0.1,
            tmp_path / "bad",
            progress=False,
            checkpoint_every_steps=4,
            checkpoint_every_s=None,
        )
    exc = err.value
    assert exc.particles == [pid] and exc.materials == [pid % 3] and exc.step == k
    assert exc.time == toy.time and f"{toy.time:.6e}" in str(exc)
    diag = json.loads((tmp_path / "bad" / "instability.json").read_text())
    assert diag["particles"] == [pid] and diag["materials"] == [str(pid % 3)]
    assert diag["time_s"] == toy.time and diag["step"] == k
    entry = diag["particle_fields"][0]
    assert entry["id"] == pid and entry["v"][0] == "nan" and entry["material"] == pid % 3
    assert diag["last_good_checkpoint"]["step"] == 20
    # the checkpoint is the state after step 20, as a clean run to step 20 shows
    ref = GravityToy()
    run(ref, 1.0, 0.1, tmp_path / "ref", progress=False, max_steps=20, checkpoint_every_s=None)
    state, loop = read_checkpoint(tmp_path / "bad" / "checkpoint.h5")
    want = ref.get_state()
    for key in ("x", "v", "id", "mass", "material"):
        assert np.array_equal(state[key], want[key])
    assert state["time"] == want["time"] and state["step_count"] == 20
    assert state["rng"] == want["rng"]


def test_nan_with_checkpoint_every_step_keeps_the_state_just_before(tmp_path):
    toy = GravityToy(nan_at=9, nan_particle=0)
    with pytest.raises(InstabilityError):
        run(toy, 1.0, 0.1, tmp_path, progress=False, checkpoint_every_steps=1)
    state, _ = read_checkpoint(tmp_path / "checkpoint.h5")
    assert state["step_count"] == 8 and np.all(np.isfinite(state["v"]))


def test_non_finite_stable_dt_is_an_instability(tmp_path):
    class Bad(OscillatorToy):
        def stable_dt(self):
            return float("nan") if self.step_count >= 3 else super().stable_dt()

    with pytest.raises(InstabilityError, match="stable_dt"):
        run(Bad(), 1.0, 0.1, tmp_path, progress=False)
    assert (tmp_path / "instability.json").exists()


def test_bad_arguments_are_input_errors(tmp_path):
    for kwargs, field in [
        ({"output_interval": 0.0}, "output_interval"),
        ({"end_time": float("nan")}, "end_time"),
        ({"end_time": 0.0}, "end_time"),
        ({"checkpoint_every_steps": 0}, "checkpoint_every_steps"),
    ]:
        args = {"end_time": 1.0, "output_interval": 0.1, **kwargs}
        with pytest.raises(InputError) as err:
            run(OscillatorToy(), folder=tmp_path / "x", progress=False, **args)
        assert err.value.field == field
    with pytest.raises(InputError):
        run(
            OscillatorToy(),
            1.0,
            0.1,
            tmp_path,
            monitors=[PointMonitor("a", [0, 0]), PointMonitor("a", [1, 0])],
        )
    with pytest.raises(InputError, match="fields"):
        run(OscillatorToy(), 1.0, 0.1, tmp_path, monitors=[PointMonitor("a", [0, 0], ["q"])])


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


def test_progress_off_when_not_a_tty(tmp_path, capsys):
    stream = io.StringIO()
    run(OscillatorToy(), 0.3, 0.1, tmp_path / "a", progress=True, progress_stream=stream)
    assert stream.getvalue() == ""
    run(OscillatorToy(), 0.3, 0.1, tmp_path / "b", progress=True)  # stderr captured: no TTY
    assert capsys.readouterr().err == ""
    assert not Progress(0.0, 1.0, enabled=True, stream=io.StringIO()).enabled
    assert not Progress(0.0, 1.0, enabled=False, stream=FakeTTY()).enabled


def test_progress_shows_time_step_dt_on_a_tty(tmp_path):
    stream = FakeTTY()
    toy = OscillatorToy()
    run(toy, 0.3, 0.1, tmp_path, progress=True, progress_stream=stream)
    text = stream.getvalue()
    assert "100%" in text and f"step {toy.step_count}," in text
    assert "3.0000e-01/3.0000e-01 s" in text and "dt " in text


@pytest.mark.parametrize("ids", [[5, 2, 9, 0], [5000, 2, 90000, 0]])  # dense and sparse ids
def test_sample_maps_ids_to_rows(ids):
    s = Sample({"x": np.zeros((4, 2)), "id": np.array(ids)})
    query = [ids[2], ids[3], 3, 100000, -1, ids[0]]
    assert s.rows(query).tolist() == [2, 3, -1, -1, -1, 0]


def test_times_accept_units(tmp_path):
    res = run(
        OscillatorToy(), "300 ms", "100 ms", tmp_path, progress=False, checkpoint_every_s="10 min"
    )
    assert res.output_times == [0.0, 0.1, 0.2, 0.3]
    with pytest.raises(InputError) as err:
        run(OscillatorToy(), "3 m", 0.1, tmp_path / "b", progress=False)
    assert err.value.field == "end_time"


def test_on_output_and_output_fields(tmp_path):
    from rockblast.io.hdf5 import read_snapshot

    seen = []
    res = run(
        OscillatorToy(),
        0.3,
        0.1,
        tmp_path,
        progress=False,
        output_fields=("p",),
        on_output=lambda i, t, f: seen.append((i, t, float(f["p"][0]))),
    )
    assert [(i, t) for i, t, _ in seen] == list(enumerate(res.output_times))
    snap = read_snapshot(res.snapshots, 3)
    assert set(snap) == {"x", "p", "time", "requested_time", "step"}
    assert snap["p"][0] == seen[3][2]


def test_a_solver_that_ignores_dt_is_caught(tmp_path):
    class Sloppy(OscillatorToy):
        def step(self, dt):
            super().step(2.0 * dt)

    with pytest.raises(RuntimeError, match="exactly dt"):
        run(Sloppy(), 0.3, 0.1, tmp_path, progress=False)


def test_march_lands_on_stops_and_matches_the_exact_oscillator():
    """The in-memory march (verification set-ups) lands exactly on each stop and on the
    end, and its steps integrate the oscillator as accurately as RK4 should."""
    toy = OscillatorToy()
    u0, w0 = toy.u.copy(), toy.w.copy()
    seen, steps = [], []
    n = march(toy, 1.0, lambda s, k: steps.append(k), [0.25, 0.6], lambda s, t: seen.append(t))
    assert seen == [0.25, 0.6] and toy.time == 1.0 and steps == list(range(1, n + 1))
    # RK4 at ~80 steps per period of the fastest oscillator: global error ~1e-6
    np.testing.assert_allclose(toy.u, toy.exact(1.0, u0, w0), atol=1e-5)


def test_march_stops_on_instability_naming_the_particle():
    """A verification run has the blast's instability guard: the first bad step stops it."""
    toy = GravityToy(nan_at=5, nan_particle=2)
    with pytest.raises(InstabilityError) as err:
        march(toy, 1.0)
    assert err.value.particles == [2] and err.value.step == 5


def test_stop_criterion_ends_the_run_at_a_snapshot_and_resume_keeps_it(tmp_path):
    """``stop_when`` is asked after each snapshot: the run ends at the first one it accepts
    (every monitor sampled there, a checkpoint written, completed), a run cut short by
    max_steps and resumed stops at the very same step and state, and resuming a stopped
    run takes no step."""

    def monitors():
        return [ClusterMonitor("all", np.arange(5), every=3)]

    def stop(now, mons):
        assert mons[0].history()[-1, 0] <= now  # the histories up to now are there
        return "late enough" if now >= 0.75 else None

    a = run(OscillatorToy(), 2.0, 0.1, tmp_path / "a", monitors(), progress=False,
            checkpoint_every_s=None, stop_when=stop)  # fmt: skip
    assert a.completed and a.stopped == "late enough" and a.summary()["stopped_early"]
    assert a.time == pytest.approx(0.8, abs=1e-12) and len(a.output_times) == 9
    state, loop = read_checkpoint(a.checkpoint)
    assert state["time"] == a.time and loop["monitors"]["all"]["rows"][-1][0] == a.time

    b_dir = tmp_path / "b"
    cut = run(OscillatorToy(), 2.0, 0.1, b_dir, monitors(), progress=False, max_steps=40,
              checkpoint_every_s=None, stop_when=stop)  # fmt: skip
    assert not cut.completed and cut.time < 0.75
    toy_b = OscillatorToy()
    b = run(toy_b, 2.0, 0.1, b_dir, monitors(), progress=False, resume=True,
            checkpoint_every_s=None, stop_when=stop)  # fmt: skip
    assert b.step == a.step and b.time == a.time and b.stopped == a.stopped
    sb, _ = read_checkpoint(b.checkpoint)
    assert np.array_equal(sb["u"], state["u"]) and np.array_equal(sb["w"], state["w"])

    again = run(OscillatorToy(), 2.0, 0.1, tmp_path / "a", monitors(), progress=False,
                resume=True, checkpoint_every_s=None, stop_when=stop)  # fmt: skip
    assert again.steps_taken == 0 and again.time == a.time and again.completed
