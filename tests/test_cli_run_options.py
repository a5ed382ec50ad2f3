"""`rockblast run` options of issue 16: --threads (Numba's thread count), run.log in the run
folder (settings, versions, warnings, outcome) and -v/-q verbosity."""

from __future__ import annotations

import json
import logging
import warnings
from pathlib import Path

import numba
import pytest
from click.testing import CliRunner

from rockblast.cli.main import cli
from rockblast.cli.runlog import run_log, set_threads, verbosity
from rockblast.io.runfolder import RunFolder

MINIMAL = str(Path(__file__).resolve().parents[1] / "examples" / "minimal.toml")


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """The minimal example's quick preset cut to 2 ms: the face has no plateau yet, so the
    run warns (no steady velocity), which run.log must record."""
    out = tmp_path_factory.mktemp("short") / "run"
    args = ["-q", "run", MINIMAL, "--quick", "--end-time", "2 ms", "--threads", "1"]
    res = CliRunner().invoke(cli, [*args, "--output", str(out), "--json"])
    return res, out


def test_run_log_has_settings_versions_warnings(short_run):
    res, out = short_run
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["output_dir"] == str(out)
    text = (out / "run.log").read_text()
    assert "setting: threads = 1" in text and "setting: preset = 'quick'" in text
    assert "setting: end_time_s = 0.002" in text
    for pkg in ("python", "numpy", "numba", "rockblast"):
        assert f"version: {pkg} " in text, pkg
    assert f"version: numba {numba.__version__}" in text
    assert "warning: UserWarning: face cluster" in text and "no steady velocity" in text
    assert text.rstrip().splitlines()[-1].split(" ", 1)[1].startswith("finished: ")


def test_quiet_run_prints_no_warnings(short_run):
    res, _ = short_run
    assert "UserWarning" not in res.stderr and "info:" not in res.stderr


@pytest.mark.parametrize("n", [0, -1, "pool+1"])
def test_bad_thread_count_is_refused_before_anything_is_written(tmp_path, n):
    n = numba.config.NUMBA_NUM_THREADS + 1 if n == "pool+1" else n
    out = tmp_path / "run"
    res = CliRunner().invoke(
        cli, ["run", MINIMAL, "--quick", "--threads", str(n), "--output", str(out), "--json"]
    )
    assert res.exit_code == 2
    (e,) = json.loads(res.stdout)["errors"]
    assert e["field"] == "--threads" and e["value"] == n
    assert not out.exists()


def test_set_threads_sets_numba():
    before = numba.get_num_threads()
    try:
        assert set_threads(1) == 1 == numba.get_num_threads()
        assert set_threads(None) == 1  # None leaves it
    finally:
        numba.set_num_threads(before)


def test_run_log_records_warnings_and_log_messages(tmp_path, capsys):
    folder = RunFolder(tmp_path)
    with run_log(folder, {"preset": "quick"}, echo_warnings=False):
        warnings.warn("a warning for the log", UserWarning, stacklevel=1)
        logging.getLogger("rockblast.test").warning("a logged warning")
    text = (tmp_path / "run.log").read_text()
    assert "warning: UserWarning: a warning for the log" in text
    assert "warning: rockblast.test: a logged warning" in text
    assert "a warning for the log" not in capsys.readouterr().err  # echo_warnings=False


def test_run_log_of_a_run_that_wrote_nothing_is_removed(tmp_path):
    folder = RunFolder(tmp_path)
    with pytest.raises(RuntimeError), run_log(folder, {}):
        raise RuntimeError("failed at once")
    assert not (tmp_path / "run.log").exists()
    (tmp_path / "summary.json").write_text("{}")  # something written: the log stays
    with pytest.raises(RuntimeError), run_log(folder, {}):
        raise RuntimeError("failed later")
    assert "failed after" in (tmp_path / "run.log").read_text()


@pytest.mark.parametrize(
    ("level", "shown"),
    [(-1, {"error"}), (0, {"warning", "error"}), (1, {"info", "warning", "error"})],
)
def test_verbosity_levels(capsys, level, shown):
    log = logging.getLogger("rockblast.test")
    with verbosity(level):
        log.debug("d-msg")
        log.info("i-msg")
        log.warning("w-msg")
        log.error("e-msg")
    err = capsys.readouterr().err
    got = {k for k, m in [("info", "i-msg"), ("warning", "w-msg"), ("error", "e-msg")] if m in err}
    assert got == shown and "d-msg" not in err


def test_quiet_and_verbose_together_is_a_usage_error():
    res = CliRunner().invoke(cli, ["-q", "-v", "examples"])
    assert res.exit_code == 2 and "opposite" in res.output
