"""[run.output] of a design: the snapshot fields, interval, precision and compression a run
writes; unknown fields refused naming the field; the lists agree with the solver's."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from rockblast.design import design_from_dict, load_design
from rockblast.design.control import REQUIRED_FIELDS, SNAPSHOT_FIELDS, OutputControl
from rockblast.errors import InputError, InputErrors
from rockblast.io import fields as io_fields
from rockblast.verification.setups import elastic_block

ROOT = Path(__file__).resolve().parents[1]
KALATONGKE = ROOT / "examples" / "kalatongke_section.toml"


def _raw():
    return load_design(KALATONGKE).to_dict()


def _errors(raw) -> list[InputError]:
    with pytest.raises((InputError, InputErrors)) as info:
        design_from_dict(raw, base_dir=KALATONGKE.parent)
    exc = info.value
    return exc.errors if isinstance(exc, InputErrors) else [exc]


def test_field_lists_match_the_solver_and_the_units_table():
    solver_fields = set(elastic_block(n=4).solver().fields())
    assert set(SNAPSHOT_FIELDS) == solver_fields
    assert set(io_fields.SNAPSHOT_FIELDS) == solver_fields
    assert set(REQUIRED_FIELDS) <= set(SNAPSHOT_FIELDS)


def test_defaults_keep_the_old_designs_meaning():
    d = load_design(KALATONGKE)  # no [run.output] table
    assert d.run.output == OutputControl()
    assert d.run.output.selected() is None  # every field
    assert d.run.output.precision == "float64" and d.run.output.compression
    assert d.run.output_interval == pytest.approx(0.002)


def test_fields_interval_and_precision_from_the_design():
    raw = _raw()
    del raw["run"]["output_interval"]
    raw["run"]["output"] = {"fields": ["p", "stress"], "interval": "5 ms", "precision": "float32"}
    d = design_from_dict(raw, base_dir=KALATONGKE.parent)
    assert d.run.output_interval == pytest.approx(0.005)  # output.interval fills it
    assert d.run.output.selected() == (*REQUIRED_FIELDS, "p", "stress")
    assert d.run.output.precision == "float32"
    back = design_from_dict(d.to_dict(), base_dir=KALATONGKE.parent)  # round trip
    assert back.run.output == d.run.output and back.run.output_interval == d.run.output_interval


@pytest.mark.parametrize(
    "output, field, value",
    [
        ({"fields": ["p", "pressure"]}, "run.output.fields", "pressure"),
        ({"precision": "float16"}, "run.output.precision", "float16"),
        ({"interval": "3 ms"}, "run.output.interval", 0.003),  # differs from output_interval
        ({"colour": "red"}, "run.output.colour", "red"),
    ],
)
def test_bad_output_tables_name_the_field(output, field, value):
    raw = _raw()
    raw["run"]["output"] = output
    errs = _errors(raw)
    assert any(e.field == field for e in errs), [e.field for e in errs]
    hit = next(e for e in errs if e.field == field)
    assert hit.value == value or hit.value == pytest.approx(value)


def test_no_interval_at_all_is_an_error_naming_output_interval():
    raw = _raw()
    del raw["run"]["output_interval"]
    assert any(e.field == "run.output_interval" for e in _errors(raw))


def test_a_run_writes_only_the_chosen_fields_in_float32(tmp_path):
    from rockblast.io.hdf5 import StorageOptions
    from rockblast.run import run

    solver = elastic_block(n=8).solver()
    out = OutputControl(fields=["p"], precision="float32")
    res = run(
        solver,
        2e-4,
        1e-4,
        tmp_path,
        progress=False,
        output_fields=out.selected(),
        storage=StorageOptions(precision=out.precision, compress=out.compression),
    )
    with h5py.File(res.snapshots) as f:
        g = f["snapshots/000001"]
        assert list(g.attrs["fields"].split()) == [*REQUIRED_FIELDS, "p"]
        assert g["p"].dtype == np.float32 and g["id"].dtype == np.int64
        assert list(f.attrs["material_names"].astype(str)) == list(solver.table.names)
    with h5py.File(res.checkpoint) as f:
        assert f["solver/x"].dtype == np.float64
