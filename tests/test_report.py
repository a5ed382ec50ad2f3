"""Run report: comparison table and notes against hand-computed errors, figures, flight
data round trip, animation limits — on synthetic run folders written with the io writers."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

from rockblast.analysis import hand_off, identify_fragments, mape
from rockblast.io.csv import write_history_csv
from rockblast.io.hdf5 import SnapshotWriter
from rockblast.report import (
    EL_ALJIBE,
    FIGURES,
    animate,
    load_flight,
    read_clusters,
    save_flight,
    trajectories,
    write_report,
)
from rockblast.report.references import FaceReference

REF = EL_ALJIBE


def test_reference_table_gives_the_papers_model_errors():
    # Issue 5 quotes the paper's LS-DYNA model at 10.3 % (velocity) and 8.4 % (response).
    assert mape(REF.velocity_model_m_s, REF.velocity_test_m_s) == pytest.approx(10.3, abs=0.1)
    assert mape(REF.response_model_ms, REF.response_test_ms) == pytest.approx(8.4, abs=0.05)
    assert REF.rows() == 5 and len(REF.burden_m) == 5 and REF.map_times_s == (0.030, 0.060)


def face_history(t, v_steady, t99, tau=2e-3):
    """v = V(1 − e^{−(t − t0)/τ}) with t0 chosen so that 99 % is reached at t99."""
    t0 = t99 - tau * np.log(100.0)
    return np.where(t > t0, v_steady * (1 - np.exp(-(t - t0) / tau)), 0.0), t0


def synthetic_run(folder, vel=1.2, resp=1.05, snapshots=7, heights=REF.height_m):
    """A run folder (monitors.csv, snapshots.h5) and its summary: rockblast = test × factors."""
    folder.mkdir(parents=True, exist_ok=True)
    t = np.linspace(0.0, 0.06, 601)
    cols, data, face = ["time_s"], [t], []
    for k, h in enumerate(heights):
        v, t99 = REF.velocity_test_m_s[k] * vel, REF.response_test_ms[k] * resp * 1e-3
        s, t0 = face_history(t, v, t99)
        name = f"fragment_{k + 1}"
        cols += [f"{name}.vx", f"{name}.vy"]
        data += [0.8 * s, 0.6 * s]
        face.append(
            {
                "name": name,
                "height_m": h,
                "burden_m": REF.burden_m[k],
                "velocity_m_s": v,
                "response_time_ms": 1e3 * t99,
                "first_motion_ms": 1e3 * (t0 + 2e-3 * np.log(1 / 0.99)),
            }
        )
    write_history_csv(folder / "monitors.csv", cols, np.array(data).T)
    gx, gy = np.meshgrid(np.arange(-12.0, 3.0, 0.5), np.arange(-4.0, 11.6, 0.5))
    x = np.stack([gx.ravel(), gy.ravel()], axis=1)
    x = x[(x[:, 0] < -0.47 * x[:, 1]) | (x[:, 1] < 0)]
    w = SnapshotWriter(folder / "snapshots.h5")
    for i, ti in enumerate(np.linspace(0.0, 0.06, snapshots)):
        r = np.hypot(x[:, 0] + 6, x[:, 1] - 5)
        v = np.stack([15 * np.exp(-r / 3) * (ti > 0.01), np.zeros(len(x))], axis=1)
        damage = np.clip(10 * ti / (r + 0.5), 0, 1)
        w.write(
            i,
            ti,
            10 * i,
            {
                "x": x + v * ti,
                "v": v,
                "damage": damage,
                "mass": np.full(len(x), 0.25 * 2700),
                "rho": np.full(len(x), 2700.0),
                "id": np.arange(len(x)),
            },
        )
    return {
        "name": "el_aljibe",
        "face": face,
        "particles": len(x),
        "steps": 60,
        "wall_s": 42.0,
        "resolution": {"spacing_m": 0.5},
        "throw_m": 6.5,
        "flyrock": {"max_distance_m": 41.0, "max_speed_m_s": 33.0},
        "pile": {
            "slope_deg": 31.0,
            "range_m": 22.0,
            "max_height_m": 3.5,
            "profile": {
                "x_m": np.arange(0, 20, 0.5).tolist(),
                "height_m": np.clip(3.5 - np.abs(np.arange(0, 20, 0.5) - 6) / 4, 0, None).tolist(),
            },
        },
    }


def table_row(md, first_cell):
    rows = [r for r in md.splitlines() if r.startswith(f"| {first_cell} ")]
    return [c.strip() for c in rows[0].strip("|").split("|")] if rows else None


def test_report_table_errors_and_notes(tmp_path):
    folder = tmp_path / "run"
    summary = synthetic_run(folder)
    md = write_report(
        folder, summary, figures=("velocity_height", "response_burden", "velocity_history", "pile")
    ).read_text()
    # velocity: every row +20 %, MAPE 20 % > 10 % target: missed by 10.0 points
    row = table_row(md, "1 (9.72 m)")
    assert row[1:4] == ["14.03", f"{14.03 * 1.2:.2f}", "+20.0"]
    assert row[4:6] == ["17.50", f"{100 * (17.5 - 14.03) / 14.03:+.1f}"]
    mapes = [r for r in md.splitlines() if r.startswith("| MAPE")]
    assert [c.strip() for c in mapes[0].strip("|").split("|")][3] == "20.0"
    assert [c.strip() for c in mapes[1].strip("|").split("|")][3] == "5.0"
    assert "Face velocity MAPE: 20.0 % against the target ≤ 10 %: **missed** by 10.0" in md
    assert "Response time MAPE: 5.0 % against the target ≤ 8 %: met" in md
    assert "Response times within 20–28 ms: met for every fragment." in md
    assert re.search(r"convex with its peak inside the face \(η = 0\.\d\d\); target met", md)
    assert "| particles | " in md and "| wall time | 42.0 s (0.7 min) |" in md
    for name in ("velocity_height", "response_burden", "velocity_history", "pile"):
        assert f"]({name}.png)" in md
        assert Image.open(folder / f"{name}.png").size[0] in (768, 864)
    assert Image.open(folder / "velocity_height.png").size == (768, 528)  # 6.4 x 4.4 in


def test_response_outside_the_band_is_reported_with_the_margin(tmp_path):
    folder = tmp_path / "run"
    md = write_report(folder, synthetic_run(folder, vel=1.0, resp=1.2), figures=()).read_text()
    # 1.2 × (23.1 … 24.5 ms) = 27.72 … 29.4 ms: rows 2–5 beyond 28 ms
    assert "Response times within 20–28 ms: **missed** for" in md
    assert f"5 (3.02 m): {24.5 * 1.2:.1f} ms ({24.5 * 1.2 - 28:+.1f} ms beyond)" in md
    assert "1 (9.72 m):" not in md.split("**missed** for")[1].splitlines()[0]
    assert "Face velocity MAPE: 0.0 % against the target ≤ 10 %: met" in md


def test_rows_without_a_cluster_are_left_out(tmp_path):
    folder = tmp_path / "run"
    heights = list(REF.height_m)
    heights[2] += 0.3
    md = write_report(folder, synthetic_run(folder, heights=heights), figures=()).read_text()
    assert "reference heights 6.52 m: left out of the comparison" in md
    assert table_row(md, "3 (6.52 m)") is None and table_row(md, "4 (4.97 m)") is not None


def test_case_without_reference_and_missing_figures(tmp_path):
    summary = {"name": "other", "face": [], "particles": 10, "steps": 1, "wall_s": 1.0}
    md = write_report(
        tmp_path, summary, figures=("trajectories", "distribution", "velocity_history")
    ).read_text()
    assert "No face clusters" in md and "Comparison" not in md
    assert "- Flyrock trajectories: no data in this run" in md
    assert "- Fragment size distribution: no data in this run" in md


def test_read_clusters_both_layouts(tmp_path):
    t = np.linspace(0, 1, 11)
    write_history_csv(
        tmp_path / "monitors.csv", ["time_s", "a.vx", "a.vy"], np.stack([t, 2 * t, 3 * t], 1)
    )
    (tmp_path / "monitors").mkdir()
    write_history_csv(
        tmp_path / "monitors" / "b.csv",
        ["time_s", "step", "v_x_m_s", "v_y_m_s"],
        np.stack([t, t, -t, t], 1),
    )
    got = read_clusters(tmp_path)
    assert sorted(got) == ["a", "b"]
    assert np.array_equal(got["a"][1], np.stack([2 * t, 3 * t], 1))
    assert np.array_equal(got["b"][1], np.stack([-t, t], 1))


def blocks():
    """A bench block at rest on the ground and three separate flying 3 × 3 blocks."""
    h = 0.1
    gx, gy = np.meshgrid(np.arange(-2, 0, h) + h / 2, np.arange(0, 2, h) + h / 2)
    parts, vels = [np.stack([gx.ravel(), gy.ravel()], 1)], [np.zeros((400, 2))]
    for c, v in (((1.0, 3.0), (12.0, 8.0)), ((2.0, 4.0), (20.0, 2.0)), ((0.5, 5.0), (5.0, 0.0))):
        bx, by = np.meshgrid(np.arange(3) * h, np.arange(3) * h)
        parts.append(np.stack([bx.ravel() + c[0], by.ravel() + c[1]], 1))
        vels.append(np.tile(v, (9, 1)))
    x, v = np.vstack(parts), np.vstack(vels).astype(float)
    mass, rho = np.full(len(x), 2700 * h * h), np.full(len(x), 2700.0)
    return identify_fragments(x, v, mass, rho, spacing=h), x, h


def test_flight_round_trip_and_trajectories_land_where_the_handoff_did(tmp_path):
    frag, x, h = blocks()
    ho = hand_off(frag, x, h, cd=0.8)
    assert ho.flight.index.size == 3
    save_flight(tmp_path, ho, frag, cd=0.8, t_handoff=0.06)
    fl = load_flight(tmp_path)
    assert fl["landed"].all() and fl["t_handoff"] == 0.06
    # sphere of the fragment's equivalent diameter: k = 3 ρ_air C_D / (2 ρ_f d)
    rho_f = ho.flight.mass / ho.flight.volume
    assert fl["k"] == pytest.approx(3 * 1.2 * 0.8 / (2 * rho_f * ho.flight.size), rel=1e-12)
    paths = trajectories(fl["start"], fl["velocity"], fl["k"], fl["time_of_flight"])
    ends = np.array([p[-1] for p in paths])
    assert ends == pytest.approx(fl["end"], abs=2e-3)
    assert fl["fragment_size"].size == frag.n
    # vacuum check of the same path code: k = 0 gives the parabola's landing point
    p0, v0 = fl["start"][0], fl["velocity"][0]
    tof = (v0[1] + np.sqrt(v0[1] ** 2 + 2 * 9.81 * p0[1])) / 9.81
    (path,) = trajectories(p0, v0, [0.0], [tof])
    assert path[-1] == pytest.approx([p0[0] + v0[0] * tof, 0.0], abs=1e-6)


def test_report_with_flight_draws_trajectories_and_distribution(tmp_path):
    frag, x, h = blocks()
    save_flight(tmp_path, hand_off(frag, x, h, cd=0.8), frag, cd=0.8)
    summary = {
        "name": "other",
        "face": [],
        "particles": len(x),
        "steps": 1,
        "wall_s": 1.0,
        "pile": {"slope_deg": 20.0, "range_m": 5.0},
    }
    md = write_report(tmp_path, summary, figures=("trajectories", "distribution", "pile"))
    text = md.read_text()
    for name in ("trajectories", "distribution", "pile"):
        assert f"]({name}.png)" in text and (tmp_path / f"{name}.png").stat().st_size > 1000


def snapshots_only(folder, n_snap, n=400):
    rng = np.random.default_rng(1)
    x0 = rng.uniform(-5, 0, (n, 2))
    w = SnapshotWriter(folder / "snapshots.h5")
    for i, t in enumerate(np.linspace(0, 0.1, n_snap)):
        v = np.column_stack([10 * (x0[:, 1] > 2.5), np.zeros(n)])
        w.write(i, t, i, {"x": x0 + v * t, "v": v, "id": np.arange(n)})


def test_animation_is_small_and_has_the_frames(tmp_path):
    snapshots_only(tmp_path, 100)
    frag, x, h = blocks()
    save_flight(tmp_path, hand_off(frag, x, h, cd=0.8), frag, cd=0.8, t_handoff=0.1)
    gif = animate(tmp_path / "snapshots.h5", tmp_path / "a.gif", flight=load_flight(tmp_path))
    im = Image.open(gif)
    assert im.n_frames == 80  # 26 flight frames (a third) + 54 of the 100 snapshots
    assert gif.stat().st_size <= 5_000_000
    few = animate(tmp_path / "snapshots.h5", tmp_path / "b.gif")
    assert Image.open(few).n_frames == 80  # no flight: 80 of the 100 snapshots
    tiny = animate(tmp_path / "snapshots.h5", tmp_path / "c.gif", max_bytes=60_000)
    assert Image.open(tiny).n_frames < 80


def test_explicit_reference_overrides_lookup(tmp_path):
    ref = FaceReference(
        case="mine",
        source="my survey",
        model_label="their model",
        bench_height_m=10.0,
        height_m=(5.0, 2.0),
        burden_m=(3.0, 3.0),
        velocity_test_m_s=(10.0, 8.0),
        velocity_model_m_s=(11.0, 8.0),
        response_test_ms=(20.0, 22.0),
        response_model_ms=(20.0, 20.0),
    )
    summary = {
        "name": "el_aljibe",
        "face": [
            {"name": "a", "height_m": 5.0, "velocity_m_s": 12.0, "response_time_ms": 21.0},
            {"name": "b", "height_m": 2.0, "velocity_m_s": 8.0, "response_time_ms": 22.0},
        ],
    }
    md = write_report(tmp_path, summary, references=ref, figures=()).read_text()
    assert "Reference: my survey." in md and "Bermejo" not in md
    assert table_row(md, "MAPE")[3] == "10.0"  # (20 % + 0 %) / 2


# -- face velocity without a plateau ---------------------------------------------------------


def test_face_without_plateau_is_marked_with_the_end_velocity(tmp_path):
    folder = tmp_path / "run"
    summary = synthetic_run(folder)
    for k, row in enumerate(summary["face"]):
        row["plateau_found"] = k != 2
        row["end_velocity_m_s"] = 3.21 + k
        row["end_time_ms"] = 60.0
    md = write_report(folder, summary, figures=("velocity_history",)).read_text()
    row = table_row(md, "fragment_3")
    assert row[4:6] == ["**no**", "5.21"] and row[3].endswith("⚠")
    assert table_row(md, "fragment_1")[4:6] == ["yes", "3.21"]
    assert "No steady plateau in the record of fragment_3" in md
    assert "end of the record (60.0 ms)" in md


def test_velocity_history_without_plateau_says_so_and_marks_the_end():
    from rockblast.report.figures import plot_velocity_history

    t = np.linspace(0.0, 0.05, 101)
    v = np.column_stack([200 * t, 0 * t])  # still accelerating at the end of the record
    ax = plot_velocity_history(t, v, steady=8.0, name="f", plateau_found=False).axes[0]
    assert "no steady plateau" in ax.get_title()
    end = [ln for ln in ax.get_lines() if ln.get_label().startswith("end of record")]
    assert len(end) == 1 and "10.00 m/s" in end[0].get_label()
    assert np.allclose(np.ravel(end[0].get_data()), [50.0, 10.0])
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert not any(lab.startswith("99 %") for lab in labels)
    ax = plot_velocity_history(t, v, steady=8.0, name="f").axes[0]
    assert "plateau" not in ax.get_title()
    assert not any(ln.get_label().startswith("end of") for ln in ax.get_lines())


# -- figures: ground and bench drawn, one vertical axis name, titles name the case ------------


def test_trajectory_ground_and_bench_lie_inside_the_axes(tmp_path):
    from rockblast.report.figures import VERTICAL, plot_trajectories

    frag, x, h = blocks()
    save_flight(tmp_path, hand_off(frag, x, h, cd=0.8), frag, cd=0.8)
    fl = load_flight(tmp_path)
    ground = np.array([[-1e7, 0.0], [3.0, 0.0], [8.0, -2.0], [1e7, -2.0]])  # as the run stores it
    bench = np.array([[-2.0, 0.0], [0.0, 0.0], [0.0, 2.0], [-2.0, 2.0]])
    args = (fl["start"], fl["velocity"], fl["k"], fl["time_of_flight"])
    ax = plot_trajectories(*args, ground=ground, bench=bench, end=fl["end"]).axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    for name in ("ground", "bench before the blast"):
        gx, gy = (np.asarray(a) for a in lines[name].get_data())
        assert gx.min() >= x0 and gx.max() <= x1 and gy.min() >= y0 and gy.max() <= y1
    gx, gy = (np.asarray(a) for a in lines["ground"].get_data())
    assert gx.min() == pytest.approx(x0) and gx.max() == pytest.approx(x1)  # the whole range
    assert np.allclose(gy, np.interp(gx, ground[:, 0], ground[:, 1]))
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert set(legend) <= set(lines) and "ground" in legend
    assert ax.get_ylabel() == VERTICAL


def test_every_figure_title_names_the_case_and_preset(tmp_path, monkeypatch):
    import rockblast.analysis.distribution as dist
    from rockblast.report import figures as fg
    from rockblast.report import profiles

    made = []

    def spy(fn):
        def wrapped(*a, **k):
            fig = fn(*a, **k)
            made.append((fn.__name__, fig))
            return fig

        return wrapped

    for mod, name in (
        (fg, "plot_velocity_height"),
        (fg, "plot_response_burden"),
        (fg, "plot_velocity_history"),
        (fg, "plot_maps"),
        (fg, "plot_trajectories"),
        (fg, "plot_pile"),
        (dist, "plot_distribution"),
        (profiles, "plot_face_profiles"),
    ):
        monkeypatch.setattr(mod, name, spy(getattr(mod, name)))
    folder = tmp_path / "run"
    summary = synthetic_run(folder)
    summary["preset"] = "quick"
    summary["face_profiles"] = {"time_ms": [0, 10], "height_m": [1, 2], "front_m": [[0, 0]] * 2}
    frag, x, h = blocks()
    save_flight(folder, hand_off(frag, x, h, cd=0.8), frag, cd=0.8)
    write_report(folder, summary, figures=[f for f in FIGURES if f != "animation"])
    assert len(made) == 8, [n for n, _ in made]
    for name, fig in made:
        titles = [a.get_title() for a in fig.axes]
        if fig._suptitle is not None:
            titles.append(fig._suptitle.get_text())
        assert any("el_aljibe" in t and "preset quick" in t for t in titles), (name, titles)
        spatial = name in ("plot_maps", "plot_trajectories", "plot_pile", "plot_face_profiles")
        if spatial:  # one name for the vertical axis in every spatial figure
            plots = [a for a in fig.axes if a.get_label() != "<colorbar>"]
            assert {a.get_ylabel() for a in plots} == {fg.VERTICAL}, name


def test_animation_colour_bar_label_fits_and_flight_frames_are_drawn(tmp_path):
    from rockblast.report.animation import FLIGHT_AXES, _canvas, _speed_scatter

    fig, ax = _canvas((6.4, 3.6), 80)
    _, cax = _speed_scatter(fig, ax, 1234.0)  # four-digit ticks push the label outwards
    fig.canvas.draw()
    box = cax.yaxis.label.get_window_extent()
    assert cax.yaxis.label.get_text() == "speed (m/s)"
    assert box.x0 >= 0 and box.x1 <= fig.bbox.x1 and box.y0 >= 0 and box.y1 <= fig.bbox.y1
    snapshots_only(tmp_path, 12)
    frag, x, h = blocks()
    save_flight(tmp_path, hand_off(frag, x, h, cd=0.8), frag, cd=0.8, t_handoff=0.1)
    fl = load_flight(tmp_path)
    fl["ground"] = np.array([[-1e7, 0.0], [1e7, 0.0]])
    gif = animate(tmp_path / "snapshots.h5", tmp_path / "a.gif", flight=fl, title="case, quick")
    im = Image.open(gif)
    im.seek(im.n_frames - 1)  # a flight frame
    rgb = np.asarray(im.convert("RGB")).astype(int)
    hgt, wid = rgb.shape[:2]
    x0, y0, w, hh = FLIGHT_AXES
    inner = rgb[int(hgt * (1 - y0 - hh)) + 2 : int(hgt * (1 - y0)) - 2, int(wid * x0) + 2 :]
    inner = inner[:, : int(wid * w) - 4]
    white = np.all(inner >= 250, axis=2).mean()
    assert white < 0.01  # sky, ground and rock everywhere inside the frame


def test_face_results_give_the_end_velocity_and_the_plateau_flag():
    from pathlib import Path
    from types import SimpleNamespace

    from rockblast.blast.outcomes import face_results
    from rockblast.design import load_design

    d = load_design(Path(__file__).resolve().parents[1] / "examples" / "el_aljibe.toml")
    t = np.linspace(0.0, 0.06, 601)
    rising = 20.0 * t / 0.06  # still accelerating at the end of the record: no plateau
    steady, _ = face_history(t, 12.0, 0.02)
    hist = {}
    for name, s in (("fragment_1", rising), ("fragment_2", steady)):
        hist[name] = np.column_stack([t, np.arange(t.size), 0 * t, 0 * t, 0.6 * s, 0.8 * s])
    case = SimpleNamespace(
        monitors={n: SimpleNamespace(kind="cluster", ids=np.arange(7)) for n in hist}
    )
    mons = [SimpleNamespace(name=n, history=lambda h=h: h) for n, h in hist.items()]
    rows = {r["name"]: r for r in face_results(d, case, mons)}
    assert rows["fragment_1"]["plateau_found"] is False
    assert rows["fragment_1"]["end_velocity_m_s"] == pytest.approx(20.0)
    assert rows["fragment_1"]["end_time_ms"] == pytest.approx(60.0)
    assert rows["fragment_2"]["plateau_found"] is True
    assert rows["fragment_2"]["velocity_m_s"] == pytest.approx(12.0, rel=1e-3)
    assert rows["fragment_2"]["end_velocity_m_s"] == pytest.approx(12.0, rel=1e-6)


def test_a_3d_section_keeps_the_one_layer_at_the_plane(tmp_path):
    """A 3D snapshot of a lattice with 0.4 m cells, layers at z = 0.2, 0.6, 1.0 m, and a
    sliver layer of 0.1 m cells at z = 0.05 m (a half hole's core): the section at z = 0
    keeps the sliver and the first full layer (within 0.75 of each one's own size) and
    draws; a 2D snapshot is left as it is."""
    from rockblast.report.figures import plot_maps, section_layer

    xy = np.array([[x, y] for x in np.arange(0.2, 4.0, 0.4) for y in np.arange(0.2, 4.0, 0.4)])
    layers = [(0.05, 0.1), (0.2, 0.4), (0.6, 0.4), (1.0, 0.4)]
    x = np.vstack([np.c_[xy, np.full(len(xy), z)] for z, _ in layers])
    vol = np.concatenate([np.full(len(xy), 0.4 * 0.4 * s) for _, s in layers])
    snap = {
        "time": 0.01,
        "x": x,
        "v": np.ones_like(x),
        "mass": 2700.0 * vol,
        "rho": np.full(len(x), 2700.0),
        "damage": np.zeros(len(x)),
    }
    cut = section_layer(snap, 0.0)
    assert sorted(set(np.round(cut["x"][:, 2], 6))) == [0.05, 0.2]
    assert len(cut["mass"]) == len(cut["x"]) == 2 * len(xy) and cut["time"] == 0.01
    assert section_layer({"x": xy, "time": 0.0}, 0.0)["x"] is xy
    plot_maps([snap], tmp_path / "m.png", z_section=0.0)
    assert (tmp_path / "m.png").stat().st_size > 5000
