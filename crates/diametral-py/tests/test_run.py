"""Runs: the same summary, arrays and files as `diametral simulate`."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import diametral
from conftest import EXAMPLES, PRESETS, REPO, as_float, load_json, read_csv_columns, run_cli

TABLES = {"trajectory": "trajectory.csv", "legs": "legs.csv", "forces": "forces.csv"}


@pytest.fixture(scope="module")
def runs():
    return {name: diametral.simulate(diametral.preset(name)) for name in PRESETS}


@pytest.mark.parametrize("name", PRESETS)
def test_summary_equals_the_clis(runs, cli_runs, name):
    run = runs[name]
    expected = load_json(cli_runs[name] / "summary.json")
    assert run.summary == expected
    assert run.feasible is expected["feasible"]
    assert run.checks == expected["checks"] and run.cycles == expected["cycles"]
    assert run.outcome == expected["outcome"]


@pytest.mark.parametrize("name", PRESETS)
def test_save_is_byte_identical(runs, cli_runs, tmp_path, name):
    paths = runs[name].save(tmp_path / "py")
    files = sorted(p.name for p in (tmp_path / "py").iterdir())
    assert files == sorted(p.name for p in cli_runs[name].iterdir())
    assert [p.name for p in paths] == runs[name].summary["files"]
    for f in files:
        assert (tmp_path / "py" / f).read_bytes() == (cli_runs[name] / f).read_bytes(), f


@pytest.mark.parametrize("name", PRESETS)
@pytest.mark.parametrize("table", list(TABLES))
def test_arrays_equal_the_csv_columns(runs, cli_runs, name, table):
    cols = getattr(runs[name], table)
    csv_cols = read_csv_columns(cli_runs[name] / TABLES[table])
    assert list(cols) == list(csv_cols), "the columns of the CSV, in order"
    n = runs[name].summary["samples"] if table != "forces" or runs[name].summary["forces"] else 0
    for col, cells in csv_cols.items():
        a = cols[col]
        assert a.ndim == 1 and len(a) == len(cells) == n, col
        if col == "event":
            assert a.dtype.kind == "U"
            assert a.tolist() == cells
            continue
        assert a.dtype == np.float64, col
        expected = as_float(cells)
        # The CSV holds the shortest round-trip text: the numbers are equal, not just close.
        np.testing.assert_allclose(a, expected, rtol=1e-12, atol=0, equal_nan=True, err_msg=col)
        assert np.array_equal(a, expected, equal_nan=True), col


def test_dtypes_lengths_and_read_only(runs):
    run = runs["four-legs"]
    n = run.summary["samples"]
    assert n > 100
    for table in TABLES:
        cols = getattr(run, table)
        for col, a in cols.items():
            assert isinstance(a, np.ndarray) and a.shape == (n,), (table, col)
            assert a.dtype != object, (table, col)
            assert not a.flags.writeable
    legs = run.legs
    assert [c for c in legs if c.endswith("_m") and c.startswith("leg")] == [f"leg{k}_m" for k in range(1, 5)]
    assert set(np.unique(run.trajectory["phase"])) == {1.0, 2.0}
    assert {"start", "braking", "touchdown", "end"} <= set(run.trajectory["event"].tolist())
    # Time never goes back; each event instant is written twice.
    assert np.all(np.diff(run.trajectory["t_s"]) >= 0)
    with pytest.raises(ValueError):
        run.trajectory["t_s"][0] = 1.0


def test_a_run_that_does_not_start_has_empty_forces(runs):
    run = runs["paper-sim2"]
    assert run.summary["outcome"]["status"] == "not_started"
    assert all(len(a) == 0 for a in run.forces.values())
    assert "t_s" in run.forces


def test_overrides_equal_the_cli_flags(cli, tmp_path):
    run = diametral.simulate("four-legs", cycles=2, forces="min_norm")
    out = tmp_path / "cli"
    p = run_cli(cli, "simulate", "--preset", "four-legs", "--cycles", "2", "--forces", "min_norm", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert run.summary == load_json(out / "summary.json")
    assert run.config["simulation.cycles"] == 2 and run.config["forces.model"] == "min_norm"
    slow = diametral.simulate("four-legs", sample_rate_hz=100.0)
    fast = diametral.simulate("four-legs", sample_rate_hz=2000.0)
    assert len(fast.trajectory["t_s"]) > 10 * len(slow.trajectory["t_s"]) / 2
    assert slow.feasible == fast.feasible


def test_bad_overrides_raise_config_error():
    with pytest.raises(diametral.ConfigError, match="simulation.cycles = 0"):
        diametral.simulate("four-legs", cycles=0)
    with pytest.raises(diametral.ConfigError, match="forces.model"):
        diametral.simulate("four-legs", forces="nope")
    with pytest.raises(diametral.ConfigError, match="simulation.sample_rate_hz"):
        diametral.simulate("four-legs", sample_rate_hz=-1.0)
    with pytest.raises(TypeError):
        diametral.simulate(3)


def test_a_file_config_saves_as_the_cli(cli, tmp_path):
    path = EXAMPLES / "feasible-72.toml"
    rel = path.relative_to(REPO)
    # Same path text on both sides (the summary records it).
    cwd = os.getcwd()
    try:
        os.chdir(REPO)
        run = diametral.simulate(diametral.load(str(rel)))
        run.save(tmp_path / "py")
    finally:
        os.chdir(cwd)
    p = run_cli(cli, "simulate", str(rel), "--out", str(tmp_path / "cli"))
    assert p.returncode == 0, p.stderr
    assert run.feasible
    for f in run.summary["files"]:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f


def test_report_html_and_repr_html(runs, cli_runs):
    run = runs["paper-sim1"]
    html = run.report_html()
    assert html.encode() == (cli_runs["paper-sim1"] / "report.html").read_bytes()
    frame = run._repr_html_()
    assert frame.startswith("<iframe srcdoc=") and "&lt;html" in frame.lower()
    assert run.files()["report.html"] == html.encode()
    assert "paper-sim1" in repr(run) and "stalled" in repr(run)


def test_to_pandas(runs):
    pd = pytest.importorskip("pandas")
    run = runs["four-legs"]
    df = run.to_pandas()
    assert list(df.columns) == list(run.trajectory)
    assert len(df) == run.summary["samples"]
    assert np.array_equal(df["center_z_m"].to_numpy(), run.trajectory["center_z_m"])
    assert list(run.to_pandas("forces").columns) == list(run.forces)
    with pytest.raises(ValueError):
        run.to_pandas("nope")


def test_to_pandas_without_pandas_says_so():
    code = (
        "import sys; sys.modules['pandas'] = None\n"
        "import diametral\n"
        "run = diametral.simulate('four-legs', cycles=1)\n"
        "try:\n    run.to_pandas()\nexcept ImportError as e:\n    print('ImportError:', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert "ImportError: Run.to_pandas() needs pandas" in out.stdout, out.stderr


def test_save_into_a_file_path_raises_os_error(runs, tmp_path):
    f = tmp_path / "a-file"
    f.write_text("x")
    with pytest.raises(OSError):
        runs["four-legs"].save(f)
    assert f.read_text() == "x"
