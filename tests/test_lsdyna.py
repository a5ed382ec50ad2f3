"""LS-DYNA keyword import: hand-converted g-cm-µs cards, fixed and free format, CLI."""

import dataclasses
import json

import numpy as np
import pytest
from click.testing import CliRunner

from rockblast.cli.main import cli
from rockblast.errors import InputError
from rockblast.materials.library import get_material, load_library
from rockblast.materials.lsdyna import factors, import_cards, import_lsdyna, read_keyword_file

# g-cm-µs: 1 Mbar = 1e11 Pa, 1 g/cm³ = 1000 kg/m³, 1 cm/µs = 1e4 m/s, 1/µs = 1e6 1/s
EMULSION = [
    ["*PART"],
    ["El Aljibe emulsion"],
    ["1", "1", "1", "7"],
    ["*MAT_HIGH_EXPLOSIVE_BURN"],
    ["1", "1.1775", "0.5448", "0.0794", "0.0"],
    ["*EOS_JWL"],
    ["7", "0.35243", "0.04163", "5.612", "1.185", "0.37", "0.02757", "1.0"],
]
ROCK = [
    ["*PART"],
    ["El Aljibe rock"],
    ["2", "1", "2"],
    ["*MAT_RHT"],
    ["2", "2.714", "0.416", "1.0e-5", "2.0", "1.2", "1.2", "0.75"],
    ["1.6", "0.61", "0.00182", "0.18", "0.1", "0.68", "0.0105", "0.0"],
    ["3.0e-11", "3.0e-12", "3.0e19", "3.0e19", "", "", "0.001"],
    ["0.53", "0.7", "0.5", "0.015", "1.0", "8.0e-4", "1.6", "0.61"],
    ["0.0", "0.75", "0.90", "0.155", "0.00182", "0.06", "3.0", "1.0"],
]
OTHERS = [
    ["*MAT_ELASTIC_TITLE"],
    ["granite"],
    ["3", "2.65", "0.5", "0.25"],
    ["*MAT_SOIL_AND_FOAM"],
    ["4", "1.65", "1.0e-4", "0.136", "1.0e-8", "0.0", "0.670549", "-1.0e-6"],
    ["0.0", "0.0"],
    ["0.0", "-0.1"],
    [""],
    ["0.0", "0.02"],
    [""],
]


def _deck(rows, fmt):
    out = ["*KEYWORD", "$ comment line"]
    for row in rows:
        if row[0].startswith("*") or len(row) == 1 and not row[0].replace(".", "").isdigit():
            out.append(row[0])
        elif fmt == "fixed":
            out.append("".join(f"{v:>10}" for v in row))
        else:
            out.append(", ".join(row))
    return "\n".join(out + ["*END"]) + "\n"


@pytest.fixture(params=["fixed", "comma"])
def deck(request, tmp_path):
    path = tmp_path / f"cards_{request.param}.k"
    path.write_text(_deck(EMULSION + ROCK + OTHERS, request.param))
    return path


def _by_name(mats):
    return {m.name: m for m in mats}


def test_emulsion_in_si(deck):
    m = _by_name(import_lsdyna(deck, "g-cm-us"))["el_aljibe_emulsion"]
    assert m.kind == "explosive" and m.density == pytest.approx(1177.5, rel=1e-14)
    assert m.burn.D == pytest.approx(5448.0, rel=1e-14)
    assert m.burn.P_CJ == pytest.approx(7.94e9, rel=1e-14)
    eos = m.eos
    assert (eos.A, eos.B, eos.E0) == pytest.approx((35.243e9, 4.163e9, 2.757e9), rel=1e-14)
    assert (eos.R1, eos.R2, eos.omega) == (5.612, 1.185, 0.37)
    ref = get_material("el_aljibe_emulsion").eos  # the same set, entered in SI by hand
    np.testing.assert_allclose(eos.to_array(), ref.to_array(), rtol=1e-14)


def test_rht_rock_matches_library_entry(deck):
    rock = _by_name(import_lsdyna(deck, "g-cm-us"))["el_aljibe_rock"]
    s = rock.strength
    assert s.shear_modulus == pytest.approx(41.6e9) and s.fc == pytest.approx(182e6)
    assert s.eps0_c == pytest.approx(3e-5) and s.eps_c_break == pytest.approx(3e25)
    assert s.p_co == pytest.approx(6e9) and s.a3 == pytest.approx(15.5e9)
    assert s.beta_c == pytest.approx(4 / (20 + 3 * 182))  # blank BETAC -> derived
    lib = get_material("el_aljibe_rock").strength
    for f in dataclasses.fields(s):
        mine, ref = getattr(s, f.name), getattr(lib, f.name)
        if ref is None:  # a blank card field stays blank
            assert mine is None, f.name
        else:
            assert mine == pytest.approx(ref, rel=1e-13), f.name
    np.testing.assert_allclose(
        rock.eos.to_array(), get_material("el_aljibe_rock").eos.to_array(), rtol=1e-13
    )


def test_elastic_and_soil_and_foam(deck):
    mats = _by_name(import_lsdyna(deck, "g-cm-us"))
    granite = mats["granite"]
    E, nu = 0.5e11, 0.25
    assert granite.strength.shear_modulus == pytest.approx(E / (2 * (1 + nu)))
    assert granite.eos.K == pytest.approx(E / (3 * (1 - 2 * nu)))
    stem = mats["mat_4"].strength
    assert stem.G == pytest.approx(10e6) and stem.K_unload == pytest.approx(13.6e9)
    assert stem.a0 == pytest.approx(1e-8 * 1e22)  # Mbar² -> Pa²
    assert stem.p_cut == pytest.approx(-1e5)
    assert stem.curve == ((0.0, 0.0), (-0.1, pytest.approx(2e9)))


def test_fixed_and_comma_forms_agree(tmp_path):
    got = []
    for fmt in ("fixed", "comma"):
        p = tmp_path / f"{fmt}.k"
        p.write_text(_deck(EMULSION + ROCK + OTHERS, fmt))
        got.append(read_keyword_file(p))
    assert [b.fields for b in got[0]] == [b.fields for b in got[1]]


def test_unit_systems():
    f = factors("ton-mm-s")
    assert f["density"] == pytest.approx(1e12) and f["pressure"] == pytest.approx(1e6)
    f = factors("g-mm-ms")
    assert f["velocity"] == pytest.approx(1.0) and f["pressure"] == pytest.approx(1e6)
    f = factors("kg-m-s")
    assert all(v == 1.0 for v in f.values())
    with pytest.raises(InputError):
        factors("furlong-fortnight")


def test_errors(tmp_path):
    bad = [r[:] for r in ROCK]
    bad[4] = ["2", "2.714", "0.416", "-1", "2.0", "1.2", "1.2", "0.75"]
    p = tmp_path / "bad.k"
    p.write_text(_deck(bad, "comma"))
    with pytest.raises(InputError, match="ONEMPA"):
        import_lsdyna(p, "g-cm-us")
    p.write_text(_deck(EMULSION[3:5], "comma"))  # explosive without JWL
    with pytest.raises(InputError, match="EOS_JWL"):
        import_lsdyna(p, "g-cm-us")
    p.write_text("*KEYWORD\n*MAT_HIGH_EXPLOSIVE_BURN\n1, 1.1775, abc\n")
    with pytest.raises(InputError, match="not a number"):
        import_lsdyna(p, "g-cm-us")


def test_cli_import_writes_a_library(deck, tmp_path):
    out = tmp_path / "imported.toml"
    res = CliRunner().invoke(
        cli,
        ["materials", "import", str(deck), "--units", "g-cm-us", "--output", str(out), "--json"],
    )
    assert res.exit_code == 0, res.output
    names = [m["name"] for m in json.loads(res.output)["materials"]]
    assert "el_aljibe_rock" in names
    lib = load_library([out])
    assert lib.get("el_aljibe_emulsion").burn.D == pytest.approx(5448.0)
    res = CliRunner().invoke(cli, ["materials", "import", str(deck), "--units", "cgs"])
    assert res.exit_code == 2


# A card rockblast does not read (Holmquist, Johnson & Cook 1993 concrete), a section card,
# and a JWL that no explosive uses: each must be named, none dropped silently.
JHC = [
    ["*MAT_JOHNSON_HOLMQUIST_CONCRETE"],
    ["9", "2.44", "0.1486", "0.79", "1.6", "0.007", "0.61", "0.0"],
    ["*SECTION_SOLID"],
    ["1", "0"],
    ["*EOS_JWL"],
    ["8", "5.242", "0.0768", "4.2", "1.1", "0.34", "0.07", "1.0"],
]


def test_skipped_cards_are_named(tmp_path):
    p = tmp_path / "mixed.k"
    p.write_text(_deck(ROCK + JHC, "comma"))
    lines = p.read_text().splitlines()
    with pytest.warns(UserWarning, match="MAT_JOHNSON_HOLMQUIST_CONCRETE 9") as rec:
        mats = import_lsdyna(p, "g-cm-us")
    assert [m.name for m in mats] == ["el_aljibe_rock"]
    message = str(rec[0].message)
    assert "*SECTION_SOLID" in message and "*EOS_JWL 8" in message
    _, skipped = import_cards(p, "g-cm-us")
    assert [(c["keyword"], c["id"]) for c in skipped] == [
        ("MAT_JOHNSON_HOLMQUIST_CONCRETE", "9"),
        ("SECTION_SOLID", "1"),
        ("EOS_JWL", "8"),
    ]
    for c in skipped:  # the line named is the card's keyword line
        assert lines[c["line"] - 1].startswith("*" + c["keyword"])


def test_cli_import_names_skipped_cards(tmp_path):
    p = tmp_path / "mixed.k"
    p.write_text(_deck(ROCK + JHC, "fixed"))
    out = tmp_path / "lib.toml"
    res = CliRunner().invoke(
        cli, ["materials", "import", str(p), "--units", "g-cm-us", "--output", str(out), "--json"]
    )
    assert res.exit_code == 0, res.output
    body = json.loads(res.stdout)
    assert [c["keyword"] for c in body["skipped"]] == [
        "MAT_JOHNSON_HOLMQUIST_CONCRETE",
        "SECTION_SOLID",
        "EOS_JWL",
    ]
    assert "warning: skipped 3 card(s)" in res.stderr and "JOHNSON_HOLMQUIST" in res.stderr
    assert "MAT_JOHNSON_HOLMQUIST_CONCRETE" in out.read_text()  # the file says so too
    assert load_library([out]).get("el_aljibe_rock").density == pytest.approx(2714.0)
    # only an unsupported card: refused, naming what was skipped
    q = tmp_path / "jhc.k"
    q.write_text(_deck(JHC[:2], "comma"))
    res = CliRunner().invoke(cli, ["materials", "import", str(q), "--units", "g-cm-us", "--json"])
    assert res.exit_code == 2
    assert "MAT_JOHNSON_HOLMQUIST_CONCRETE" in json.loads(res.stdout)["errors"][0]["reason"]
