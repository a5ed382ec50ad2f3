"""Checkpoints and resume: a resumed run equals an uninterrupted one bit for bit."""

from __future__ import annotations

import os
import signal

import h5py
import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.io.csv import read_history_csv
from rockblast.io.hdf5 import read_tree_file, write_tree_file
from rockblast.run import ClusterMonitor, LineMonitor, PointMonitor, RunInterrupted, run
from rockblast.run.checkpoint import read_checkpoint, write_checkpoint
from test_run_loop import GravityToy

END, DT_OUT = 0.6, 0.05


def monitors():
    return [
        PointMonitor("near", [5.0, 5.0], fields=("x", "v", "p", "stress")),
        PointMonitor("avg", [5.0, 5.0], fields=("p",), radius=3.0, every=3),
        ClusterMonitor("cl", [0, 2, 4, 6], every=2),
        LineMonitor("line", [[1.0, 1.0], [8.0, 8.0]], fields=("v",), every=5),
    ]


def toy(**kw):
    return GravityToy(scheme="euler", kicks=0.8, shuffle_every=4, **kw)


def uninterrupted(path):
    solver = toy()
    res = run(
        solver, END, DT_OUT, path, monitors=monitors(), progress=False, checkpoint_every_s=None
    )
    return solver, res


def h5_contents(path):
    out = {}
    with h5py.File(path, "r") as f:

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
            out[name + "@attrs"] = {k: obj.attrs[k] for k in obj.attrs}

        f.visititems(visit)
    return out


def assert_same_run(a_dir, b_dir, solver_a, solver_b, res_a, res_b):
    sa, sb = solver_a.get_state(), solver_b.get_state()
    for key in ("x", "v", "id", "mass", "material"):
        assert np.array_equal(sa[key], sb[key]), key
    assert sa["time"] == sb["time"] and sa["step_count"] == sb["step_count"]
    assert sa["rng"] == sb["rng"]
    assert res_a.output_times == res_b.output_times
    ca, cb = h5_contents(a_dir / "snapshots.h5"), h5_contents(b_dir / "snapshots.h5")
    assert ca.keys() == cb.keys()
    for key in ca:
        if key.endswith("@attrs"):
            assert ca[key] == cb[key], key
        else:
            assert ca[key].dtype == cb[key].dtype and np.array_equal(ca[key], cb[key]), key
    assert (a_dir / "snapshots.xdmf").read_text() == (b_dir / "snapshots.xdmf").read_text()
    for name in ("near", "avg", "cl", "line"):
        ha = read_history_csv(a_dir / "monitors" / f"{name}.csv")
        hb = read_history_csv(b_dir / "monitors" / f"{name}.csv")
        assert ha[0] == hb[0] and np.array_equal(ha[1], hb[1], equal_nan=True), name
    ma, mb = read_tree_file(a_dir / "monitors.h5"), read_tree_file(b_dir / "monitors.h5")
    for name in ma:
        assert np.array_equal(ma[name]["history"], mb[name]["history"], equal_nan=True)


def test_resume_after_sigint_is_bit_for_bit(tmp_path):
    # the handler the process had: Python's default in a terminal, SIG_IGN in a job that a
    # non-interactive shell started in the background
    before = signal.getsignal(signal.SIGINT)
    solver_a, res_a = uninterrupted(tmp_path / "a")
    b = tmp_path / "b"
    with pytest.raises(RunInterrupted) as err:
        run(
            toy(sigint_at=37),
            END,
            DT_OUT,
            b,
            monitors=monitors(),
            progress=False,
            checkpoint_every_s=None,
        )
    assert isinstance(err.value, KeyboardInterrupt) and err.value.step == 37
    assert "resume" in str(err.value)
    assert signal.getsignal(signal.SIGINT) is before  # handler restored
    _, loop = read_checkpoint(b / "checkpoint.h5")
    state, _ = read_checkpoint(b / "checkpoint.h5")
    assert state["step_count"] == 37  # the step in progress was finished, then saved
    solver_b = toy()  # a fresh process would build the solver again from the design
    res_b = run(
        solver_b,
        END,
        DT_OUT,
        b,
        monitors=monitors(),
        progress=False,
        resume=True,
        checkpoint_every_s=None,
    )
    assert res_b.resumed_from_s == state["time"] and res_b.completed
    assert_same_run(tmp_path / "a", b, solver_a, solver_b, res_a, res_b)
    # and the run really was sensitive: without the random kicks' state it would differ
    assert len(res_a.output_times) == 13


def test_resume_after_crash_drops_snapshots_written_after_the_checkpoint(tmp_path):
    solver_a, res_a = uninterrupted(tmp_path / "a")
    b = tmp_path / "b"
    with pytest.raises(RuntimeError, match="simulated crash"):
        run(
            toy(crash_at=50),
            END,
            DT_OUT,
            b,
            monitors=monitors(),
            progress=False,
            checkpoint_every_steps=20,
            checkpoint_every_s=None,
        )
    state, loop = read_checkpoint(b / "checkpoint.h5")
    assert state["step_count"] == 40
    with h5py.File(b / "snapshots.h5") as f:
        written = len(f["snapshots"])
    assert written > len(loop["output_times"])  # snapshots exist beyond the checkpoint
    solver_b = toy()
    res_b = run(
        solver_b,
        END,
        DT_OUT,
        b,
        monitors=monitors(),
        progress=False,
        resume=True,
        checkpoint_every_s=None,
    )
    assert_same_run(tmp_path / "a", b, solver_a, solver_b, res_a, res_b)


def test_resume_after_max_steps(tmp_path):
    solver_a, res_a = uninterrupted(tmp_path / "a")
    b = tmp_path / "b"
    part = run(
        toy(),
        END,
        DT_OUT,
        b,
        monitors=monitors(),
        progress=False,
        max_steps=29,
        checkpoint_every_s=None,
    )
    assert not part.completed and part.step == 29
    solver_b = toy()
    res_b = run(
        solver_b,
        END,
        DT_OUT,
        b,
        monitors=monitors(),
        progress=False,
        resume=True,
        checkpoint_every_s=None,
    )
    assert_same_run(tmp_path / "a", b, solver_a, solver_b, res_a, res_b)


def test_interrupted_run_differs_if_state_is_lost(tmp_path):
    """Guard that the comparison can fail: resuming with the RNG state reset changes it."""
    solver_a, res_a = uninterrupted(tmp_path / "a")
    b = tmp_path / "b"
    run(toy(), END, DT_OUT, b, monitors=monitors(), progress=False, max_steps=29)

    class Forgetful(GravityToy):
        def set_state(self, s):
            super().set_state({**s, "rng": np.random.default_rng(99).bit_generator.state})

    solver_b = Forgetful(scheme="euler", kicks=0.8, shuffle_every=4)
    res_b = run(solver_b, END, DT_OUT, b, monitors=monitors(), progress=False, resume=True)
    with pytest.raises(AssertionError):
        assert_same_run(tmp_path / "a", b, solver_a, solver_b, res_a, res_b)


def test_resume_errors(tmp_path):
    with pytest.raises(InputError) as err:
        run(toy(), END, DT_OUT, tmp_path / "none", resume=True, progress=False)
    assert err.value.field == "resume"
    run(toy(), END, DT_OUT, tmp_path / "r", monitors=monitors(), max_steps=5, progress=False)
    with pytest.raises(InputError) as err:
        run(toy(), END, 0.1, tmp_path / "r", monitors=monitors(), resume=True, progress=False)
    assert err.value.field == "output_interval"
    with pytest.raises(InputError) as err:
        run(toy(), END, DT_OUT, tmp_path / "r", monitors=[], resume=True, progress=False)
    assert err.value.field == "monitors"


def test_failed_checkpoint_write_keeps_the_previous_one(tmp_path):
    p = tmp_path / "checkpoint.h5"
    good = {"x": np.arange(5.0), "t": 0.5}
    write_checkpoint(p, good, {"k": 1}, 0.5, 3)
    with pytest.raises(TypeError):
        write_checkpoint(p, {"x": np.arange(3.0), "bad": object()}, {"k": 2}, 0.6, 4)
    state, loop = read_checkpoint(p)
    assert np.array_equal(state["x"], good["x"]) and state["t"] == 0.5 and loop == {"k": 1}
    assert not (tmp_path / "checkpoint.h5.tmp").exists()


def test_state_tree_round_trip_keeps_values_and_types(tmp_path):
    rng = np.random.default_rng(5)
    data = {
        "f": 0.1,
        "i": -3,
        "big": 2**100 + 7,
        "s": "JWL",
        "none": None,
        "flag": True,
        "np32": np.float32(1.5),
        "npi": np.int16(-7),
        "a64": rng.standard_normal((4, 3)),
        "a32": rng.standard_normal(5).astype(np.float32),
        "ai": np.arange(6, dtype=np.int32).reshape(2, 3),
        "empty": np.empty((0, 6)),
        "names": np.array(["xx", "yy"]),
        "lst": [1.0, 2.5],
        "nested": {"deep": {"z": np.array([np.nan, np.inf, -0.0])}},
        "rng": np.random.default_rng(3).bit_generator.state,
    }
    write_tree_file(tmp_path / "t.h5", data)
    back = read_tree_file(tmp_path / "t.h5")
    assert back.keys() == data.keys()
    for key in ("f", "i", "big", "s", "none", "flag", "lst", "rng"):
        assert back[key] == data[key] and type(back[key]) is type(data[key]), key
    for key in ("np32", "npi"):
        assert back[key] == data[key] and back[key].dtype == data[key].dtype
    for key in ("a64", "a32", "ai", "empty", "names"):
        assert back[key].dtype == data[key].dtype and np.array_equal(back[key], data[key])
    z = back["nested"]["deep"]["z"]
    assert np.isnan(z[0]) and z[1] == np.inf and np.signbit(z[2])


def test_wall_time_checkpoints_do_not_change_the_run(tmp_path):
    solver_a, res_a = uninterrupted(tmp_path / "a")
    b = tmp_path / "b"
    with pytest.raises(RuntimeError):  # checkpoint after every step (1 ns of wall time)
        run(
            toy(crash_at=30),
            END,
            DT_OUT,
            b,
            monitors=monitors(),
            progress=False,
            checkpoint_every_s=1e-9,
        )
    assert read_checkpoint(b / "checkpoint.h5")[0]["step_count"] == 29
    solver_b = toy()
    res_b = run(
        solver_b,
        END,
        DT_OUT,
        b,
        monitors=monitors(),
        progress=False,
        resume=True,
        checkpoint_every_s=1e-9,
    )
    assert_same_run(tmp_path / "a", b, solver_a, solver_b, res_a, res_b)


def test_second_ctrl_c_stops_at_once_keeping_the_last_checkpoint(tmp_path):
    before = signal.getsignal(signal.SIGINT)

    class Twice(GravityToy):
        def step(self, dt):
            super().step(dt)
            if self.step_count == 12:
                os.kill(os.getpid(), signal.SIGINT)
                os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt) as err:
        run(Twice(), END, DT_OUT, tmp_path, progress=False, checkpoint_every_steps=5)
    assert not isinstance(err.value, RunInterrupted)
    assert read_checkpoint(tmp_path / "checkpoint.h5")[0]["step_count"] == 10
    assert signal.getsignal(signal.SIGINT) is before


def test_resume_can_extend_a_finished_run(tmp_path):
    solver = toy()
    run(solver, 0.3, DT_OUT, tmp_path, monitors=monitors(), progress=False)
    solver = toy()
    res = run(solver, END, DT_OUT, tmp_path, monitors=monitors(), progress=False, resume=True)
    assert res.resumed_from_s == 0.3 and res.completed and solver.time == END
    expected = [k * DT_OUT for k in range(6)] + [0.3] + [k * DT_OUT for k in range(7, 12)] + [END]
    assert res.output_times == expected
    assert min(d for d, _ in solver.dts) > 1e-4  # no sliver step next to the old end time


def test_simulated_time_checkpoints_fall_after_each_interval_and_change_nothing(
    tmp_path, monkeypatch
):
    """checkpoint_interval = 0.07 s: a checkpoint after the first step reaching each
    k·0.07 s (and at the start and the end); the steps are those of a run without it."""
    from rockblast.run.outputs import RunOutputs

    solver_a, res_a = uninterrupted(tmp_path / "a")
    written = []
    original = RunOutputs.checkpoint

    def record(self, solver, loop_state):
        written.append(solver.time)
        original(self, solver, loop_state)

    monkeypatch.setattr(RunOutputs, "checkpoint", record)
    solver_b = toy()
    res_b = run(
        solver_b,
        END,
        DT_OUT,
        tmp_path / "b",
        monitors=monitors(),
        progress=False,
        checkpoint_every_s=None,
        checkpoint_interval="70 ms",
    )
    assert solver_b.dts == solver_a.dts  # same steps, same sizes
    assert_same_run(tmp_path / "a", tmp_path / "b", solver_a, solver_b, res_a, res_b)
    ends = np.cumsum([dt for dt, _ in solver_a.dts])  # time after each step (to rounding)
    expected = [0.0]
    for k in range(1, int(END / 0.07) + 1):
        first = ends[np.searchsorted(ends, k * 0.07 - 1e-9 * 0.07)]
        if first != expected[-1]:
            expected.append(first)
    expected.append(END)
    assert len(written) == len(expected) == 10
    np.testing.assert_allclose(written, expected, rtol=1e-12)


def test_resume_from_a_simulated_time_checkpoint_after_a_crash(tmp_path):
    solver_a, res_a = uninterrupted(tmp_path / "a")
    b = tmp_path / "b"
    with pytest.raises(RuntimeError, match="simulated crash"):
        run(
            toy(crash_at=50),
            END,
            DT_OUT,
            b,
            monitors=monitors(),
            progress=False,
            checkpoint_every_s=None,
            checkpoint_interval=0.1,
        )
    state, _ = read_checkpoint(b / "checkpoint.h5")
    ends = np.cumsum([dt for dt, _ in solver_a.dts])
    k = int(ends[48] / 0.1)  # the last interval reached by step 49 (the crash is in 50)
    assert k >= 1 and state["time"] == pytest.approx(
        ends[np.searchsorted(ends, k * 0.1 - 1e-10)], rel=1e-12
    )
    solver_b = toy()
    res_b = run(
        solver_b,
        END,
        DT_OUT,
        b,
        monitors=monitors(),
        progress=False,
        resume=True,
        checkpoint_every_s=None,
        checkpoint_interval=0.1,
    )
    assert res_b.resumed_from_s == state["time"]
    assert_same_run(tmp_path / "a", b, solver_a, solver_b, res_a, res_b)


def test_resume_before_the_checkpoint_or_into_nothing_is_refused(tmp_path):
    run(toy(), END, DT_OUT, tmp_path / "r", monitors=monitors(), progress=False)
    with h5py.File(tmp_path / "r" / "snapshots.h5") as f:
        n_snap = len(f["snapshots"])
    with pytest.raises(InputError, match="before the checkpoint's time") as err:
        run(toy(), 0.3, DT_OUT, tmp_path / "r", monitors=monitors(), resume=True, progress=False)
    assert err.value.field == "end_time"
    with h5py.File(tmp_path / "r" / "snapshots.h5") as f:
        assert len(f["snapshots"]) == n_snap  # nothing dropped
    with pytest.raises(InputError, match="no such run folder"):
        run(toy(), END, DT_OUT, tmp_path / "none" / "r", resume=True, progress=False)
    assert not (tmp_path / "none").exists()


@pytest.mark.parametrize("damage", ["truncated", "random", "empty", "foreign"])
def test_a_damaged_checkpoint_raises_checkpoint_error(tmp_path, damage):
    from rockblast.run.checkpoint import CheckpointError

    run(toy(), 0.2, DT_OUT, tmp_path, monitors=monitors(), progress=False)
    ckpt = tmp_path / "checkpoint.h5"
    data = ckpt.read_bytes()
    if damage == "truncated":
        ckpt.write_bytes(data[: len(data) // 2])
    elif damage == "random":
        ckpt.write_bytes(np.random.default_rng(3).bytes(len(data)))
    elif damage == "empty":
        ckpt.write_bytes(b"")
    else:  # an HDF5 file, but not a checkpoint
        write_tree_file(ckpt, {"x": np.arange(3.0)})
    with pytest.raises(CheckpointError) as err:
        run(toy(), END, DT_OUT, tmp_path, monitors=monitors(), resume=True, progress=False)
    assert isinstance(err.value, InputError) and err.value.value == str(ckpt)


def test_a_checkpoint_of_another_set_up_names_what_differs(tmp_path):
    from rockblast.run.checkpoint import CheckpointError

    run(toy(), 0.2, DT_OUT, tmp_path, monitors=monitors(), progress=False)
    with pytest.raises(CheckpointError) as err:
        run(
            GravityToy(n=8, scheme="euler", kicks=0.8, shuffle_every=4),
            END,
            DT_OUT,
            tmp_path,
            monitors=monitors(),
            resume=True,
            progress=False,
        )
    msg = str(err.value)
    assert "x: checkpoint array float64 (12, 2), this run array float64 (8, 2)" in msg
    assert "does not fit this run" in msg and str(tmp_path / "checkpoint.h5") in msg
