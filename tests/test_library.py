"""Material library: entries, units, user files, errors naming file/entry/field, CLI."""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from rockblast.cli.main import cli
from rockblast.errors import InputError
from rockblast.materials.eos import JWLEOS, LinearEOS
from rockblast.materials.eos.jwl import ID as EOS_JWL
from rockblast.materials.export import write_library_toml
from rockblast.materials.library import (
    get_material,
    load_library,
    material_kind,
    material_names,
)
from rockblast.materials.material import Material
from rockblast.materials.strength.rht_params import ID as STRENGTH_RHT
from rockblast.materials.strength.rht_params import RHT_BETAC, RHT_FC, RHTParams
from rockblast.materials.strength.soil_and_foam import SoilAndFoamParams

EXPECTED = {
    "el_aljibe_rock": "rock",
    "el_aljibe_emulsion": "explosive",
    "el_aljibe_stemming": "stemming",
    "kalatongke_ore": "rock",
    "kalatongke_explosive": "explosive",
    "soil_blast_soil": "soil",
    "soil_blast_concrete": "concrete",
    "soil_blast_tnt": "explosive",
    "air": "air",
    "sandstone_bonded": "bonded",
    "limestone_bonded": "bonded",
    "mong_son_limestone": "rock",
    "mong_son_anfo": "explosive",
    "tnt": "explosive",
    "petn": "explosive",
    "comp_b": "explosive",
    "anfo": "explosive",
}


def test_all_case_and_handbook_entries_present():
    names = material_names()
    assert set(EXPECTED) <= set(names)
    for name, kind in EXPECTED.items():
        assert material_kind(name) == kind


def test_values_in_si_from_unit_strings():
    rock = get_material("el_aljibe_rock")
    assert rock.density == 2714.0
    assert rock.strength.fc == pytest.approx(182e6)
    assert rock.strength.shear_modulus == pytest.approx(41.6e9)
    assert rock.eos.A1 == pytest.approx(75e9) and rock.eos.rho0 == 2714.0
    assert rock.strength.beta_c == pytest.approx(4.0 / (20.0 + 3.0 * 182.0))
    emul = get_material("el_aljibe_emulsion")
    assert emul.eos.A == pytest.approx(35.243e9) and emul.eos.C == pytest.approx(0.406e9)
    assert emul.burn.D == 5448.0 and emul.eos.D == 5448.0  # burn fills the JWL row
    air = get_material("air")
    assert air.eos.p0 == pytest.approx(0.41 * 1.225 * 717.3 * 288.2, rel=1e-6)
    sand = get_material("sandstone_bonded")
    assert sand.bonded.cohesion == pytest.approx(350e6) and sand.bonded.friction_angle == 65.0
    lib = load_library()
    assert lib.entry("el_aljibe_rock")["strength"]["FC"] == "182 MPa"  # raw, with units


def test_flatten_rows():
    eos_id, eos_par, s_id, s_par, f_id, f_par = get_material("kalatongke_ore").flatten()
    assert (eos_id, s_id, f_id) == (2, STRENGTH_RHT, 0)
    assert s_par[RHT_FC] == pytest.approx(116.3e6) and s_par[RHT_BETAC] == 0.011
    assert eos_par[1] == pytest.approx(65.78e9) and not f_par.any()
    eos_id, eos_par, *_ = get_material("tnt").flatten()
    assert eos_id == EOS_JWL and eos_par[7] == 6930.0 and eos_par[8] == 21e9


def test_unknown_name_lists_close_matches():
    with pytest.raises(InputError) as exc:
        get_material("el_aljibe_rok")
    assert "el_aljibe_rock" in exc.value.reason


USER = """
[granite_x]
kind = "rock"
density = "2650 kg/m3"
source = "test entry"
[granite_x.eos]
model = "linear"
K = "40 GPa"

[tnt]
kind = "explosive"
density = "1600 kg/m3"
source = "override"
[tnt.eos]
model = "jwl"
A = "371.2 GPa"
B = "3.231 GPa"
R1 = 4.15
R2 = 0.95
omega = 0.3
E0 = "7 GPa"
[tnt.burn]
D = "6800 m/s"
P_CJ = "20 GPa"
"""


def test_user_file_adds_and_overrides(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text(USER)
    lib = load_library([f])
    assert lib.get("granite_x").eos == LinearEOS(rho0=2650.0, K=40e9)
    assert lib.get("tnt").density == 1600.0 and lib.get("tnt").burn.D == 6800.0
    assert get_material("tnt").density == 1630.0  # built-in untouched
    assert get_material("granite_x", extra_files=[f]).kind == "rock"


BAD = [
    ('FC = "182 MPa"', 'FCC = "182 MPa"', "strength.FCC", "unknown parameter"),
    ('FC = "182 MPa"', 'FC = "182 m/s"', "strength.FC", "velocity"),
    ('FC = "182 MPa"\n', "", "strength.fc", "missing parameter"),
    ('kind = "rock"', 'kind = "magma"', "kind", "must be one of"),
    ('source = "s"', 'sorce = "s"', "sorce", "unknown key"),
    ('model = "rht"', 'model = "rhtt"', "strength.model", "unknown model"),
    ('"FT*" = 0.1', '"FT*" = 1.5', "strength.ft_star", "<= 1"),
]
BAD_BASE = """
[rock_y]
kind = "rock"
density = "2700 kg/m3"
source = "s"
[rock_y.strength]
model = "rht"
SHEAR = "20 GPa"
FC = "182 MPa"
A1 = "40 GPa"
"FT*" = 0.1
"""


@pytest.mark.parametrize("old,new,field,reason", BAD)
def test_malformed_entries_name_file_entry_field(tmp_path, old, new, field, reason):
    f = tmp_path / "bad.toml"
    text = BAD_BASE.replace(old, new, 1)
    assert text != BAD_BASE
    f.write_text(text)
    with pytest.raises(InputError) as exc:
        load_library([f])
    assert str(f) in exc.value.field and f"rock_y.{field}" in exc.value.field
    assert reason in exc.value.reason


def test_material_checks():
    jwl = JWLEOS(1630.0, 371.2e9, 3.231e9, 4.15, 0.95, 0.3, 7e9)
    with pytest.raises(InputError, match="burn"):
        Material("x", "explosive", 1630.0, eos=jwl, source="s")
    with pytest.raises(InputError, match="differs from the density"):
        Material("x", "rock", 2000.0, eos=LinearEOS(2100.0, 1e9), source="s")
    with pytest.raises(InputError, match="source"):
        Material("x", "rock", 2000.0, source=" ")


def test_rht_names_defaults_and_rate_continuity():
    a = RHTParams.from_lsdyna(RO=2714, SHEAR=41.6e9, FC=182e6, A1=75e9, **{"FT*": 0.1})
    b = RHTParams(density=2714, shear_modulus=41.6e9, fc=182e6, a1=75e9, ft_star=0.1)
    assert a == b
    assert a.beta_t == pytest.approx(2.0 / (20.0 + 182.0)) and a.t1 == 75e9
    assert a.p_el == pytest.approx(2 * 182e6 / 3) and a.erosion_strain == 2.0
    assert a.ptf == 0.001
    gc, gt = a.rate_gammas()
    assert gc * a.eps_c_break ** (1 / 3) == pytest.approx(
        (a.eps_c_break / a.eps0_c) ** a.beta_c, rel=1e-12
    )
    assert gt * a.eps_t_break ** (1 / 3) == pytest.approx(
        (a.eps_t_break / a.eps0_t) ** a.beta_t, rel=1e-12
    )
    with pytest.raises(InputError, match="ONEMPA"):
        RHTParams.from_lsdyna(RO=2714, SHEAR=41.6e9, FC=182e6, A1=75e9, ONEMPA=-1)
    with pytest.raises(InputError, match="twice"):
        RHTParams.from_lsdyna(RO=2714, SHEAR=41.6e9, FC=182e6, A1=75e9, density=2714)


def test_soil_and_foam_matches_mohr_coulomb_compression_meridian():
    phi, c = 30.0, 50e3
    sf = SoilAndFoamParams.from_friction(1e7, 1e9, phi, c)
    s = math.sin(math.radians(phi))
    for s3 in (0.0, 1e5, 1e6):
        # Mohr–Coulomb: σ1 − σ3 = 2c cosφ + (σ1 + σ3) sinφ  (compression positive)
        s1 = (2 * c * math.cos(math.radians(phi)) + s3 * (1 + s)) / (1 - s)
        p, q = (s1 + 2 * s3) / 3, (s1 - s3) / math.sqrt(3)
        assert sf.yield_sqrt_j2(p) == pytest.approx(q, rel=1e-12)
    stem = get_material("el_aljibe_stemming").strength
    assert stem.a2 == pytest.approx(SoilAndFoamParams.from_friction(1e7, 1e9, 35.0).a2, rel=1e-5)


def test_write_library_round_trip(tmp_path):
    lib = load_library()
    mats = [lib.get(n) for n in lib.names()]
    path = write_library_toml(mats, tmp_path / "all.toml")
    back = load_library([path])
    for m in mats:
        got = back.get(m.name)
        assert got == m and got.bonded == m.bonded
        for x, y in zip(got.flatten(), m.flatten(), strict=True):
            np.testing.assert_array_equal(x, y)


def test_cli_list_show_and_errors():
    runner = CliRunner()
    res = runner.invoke(cli, ["materials", "--json"])
    assert res.exit_code == 0
    assert set(EXPECTED) <= set(json.loads(res.output)["materials"])
    res = runner.invoke(cli, ["materials", "el_aljibe_emulsion", "--json"])
    out = json.loads(res.output)
    assert out["eos"]["A_Pa"] == pytest.approx(35.243e9) and out["burn"]["D_m_s"] == 5448
    assert out["density_kg_m3"] == 1177.5 and out["cj"]["consistent"] is False
    res = runner.invoke(cli, ["materials", "kalatongke_ore"])
    assert res.exit_code == 0 and "116.3" in res.output and "MPa" in res.output
    res = runner.invoke(cli, ["materials", "granit"])
    assert res.exit_code == 2 and "not in the material library" in res.output


def test_el_aljibe_field_reading_carries_the_measured_p_wave_speed():
    """The two readings of the paper's 75 GPa (published-cases.md §1): as the bulk modulus
    (el_aljibe_rock) the rock's P-wave speed is √((K + 4G/3)/ρ) = 6.93 km/s; as the P-wave
    modulus (el_aljibe_rock_field_cp) it is the field's 5250 m/s, with the same Poisson
    ratio ν = (3K − 2G)/(2(3K + G))."""
    from rockblast.materials.library import get_material

    def speed_and_nu(name):
        m = get_material(name)
        k, g, rho = m.eos.A1, m.strength.shear_modulus, m.density
        return math.sqrt((k + 4.0 * g / 3.0) / rho), (3 * k - 2 * g) / (2 * (3 * k + g))

    c1, nu1 = speed_and_nu("el_aljibe_rock")
    c2, nu2 = speed_and_nu("el_aljibe_rock_field_cp")
    assert c1 == pytest.approx(6933.0, rel=1e-3)
    assert c2 == pytest.approx(5250.0, rel=2e-3)
    assert nu2 == pytest.approx(nu1, abs=2e-3)
    field = get_material("el_aljibe_rock_field_cp")
    assert field.eos.A2 / field.eos.A1 == pytest.approx(90.0 / 75.0, rel=2e-3)
