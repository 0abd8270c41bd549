"""Sweeps: the CLI's sweep, a loop of simulate calls, threads and the GIL."""

from __future__ import annotations

import math

import numpy as np
import pytest

import diametral
from conftest import EXAMPLES, as_float, assert_releases_gil, read_csv_columns, run_cli

BASE = "four-legs"
# Grids that cross the feasible region are around feasible-72 (four-legs has no feasible
# constant rate once the touchdown impulses are checked); its band at theta0 = 72 deg is
# about 0.210..0.227 m/s.
FEASIBLE = EXAMPLES / "feasible-72.toml"
VARY = {"gait.theta0_deg": [70.0, 72.0, 74.0], "gait.profile.rate_mps": [0.2, 0.22, 0.25]}


def feasible_72():
    return diametral.load(str(FEASIBLE))


def test_columns_are_the_csvs(cli, tmp_path):
    out = tmp_path / "sweep.csv"
    p = run_cli(cli, "sweep", str(FEASIBLE), "--vary", "gait.theta0_deg=70:76:2",
                "--vary", "gait.profile.rate_mps=0.16:0.24:0.02", "--out", str(out))
    assert p.returncode == 0, p.stderr
    csv_cols = read_csv_columns(out)
    # The grid values the CLI used (its CSV holds them exactly), in order of appearance.
    grid = {k: list(dict.fromkeys(float(v) for v in csv_cols[k]))
            for k in ("gait.theta0_deg", "gait.profile.rate_mps")}
    assert grid["gait.theta0_deg"] == [70.0, 72.0, 74.0, 76.0]
    np.testing.assert_allclose(grid["gait.profile.rate_mps"], np.arange(0.16, 0.2401, 0.02), rtol=1e-12)
    res = diametral.sweep(feasible_72(), vary=grid)
    assert list(res) == list(csv_cols)
    assert res.designs == 20 == len(res["feasible"])
    for col, cells in csv_cols.items():
        a = res[col]
        assert a.ndim == 1 and len(a) == len(cells), col
        if col == "feasible":
            assert a.dtype == np.bool_ and a.tolist() == [c == "true" for c in cells]
        elif col in ("status", "first_failed_check", "reason"):
            assert a.dtype == object and a.tolist() == cells, col
        else:
            assert a.dtype == np.float64
            assert np.array_equal(a, as_float(cells), equal_nan=True), col
    assert res["feasible"].any()


def _first_failed(summary):
    for c in summary["checks"]:
        if not c["ok"]:
            return c["name"], c["margin"]
    return ("", math.nan) if summary["outcome"]["status"] == "completed" else ("not_completed", math.nan)


def test_sweep_equals_a_loop_of_simulate():
    cfg = feasible_72()
    res = diametral.sweep(cfg, vary=VARY, threads=2)
    assert res.designs == 9
    i = 0
    for theta0 in VARY["gait.theta0_deg"]:
        for rate in VARY["gait.profile.rate_mps"]:
            assert res["gait.theta0_deg"][i] == theta0 and res["gait.profile.rate_mps"][i] == rate
            run = diametral.simulate(cfg.replace({"gait.theta0_deg": theta0, "gait.profile.rate_mps": rate}))
            s = run.summary
            assert res["feasible"][i] == s["feasible"]
            assert res["status"][i] == s["outcome"]["status"]
            name, margin = _first_failed(s)
            assert res["first_failed_check"][i] == name
            if not math.isnan(margin):
                assert res["first_failed_margin"][i] == pytest.approx(margin, rel=1e-12, abs=1e-15)
            assert res["step_length_m"][i] == pytest.approx(s["geometry"]["step_length_m"], rel=1e-12)
            c0 = s["cycles"][0] if s["cycles"] else {}
            if c0.get("phase2_end_s") is not None:
                period = c0["phase2_end_s"] - c0["phase1_start_s"]
                assert res["period_s"][i] == pytest.approx(period, rel=1e-12)
                assert res["average_speed_mps"][i] == pytest.approx(s["geometry"]["step_length_m"] / period, rel=1e-12)
            else:
                assert math.isnan(res["period_s"][i])
            if s["forces"] is not None:
                peak = s["forces"]["run"]["all"]["max_actuator_force_n"]["value"]
                mu = s["forces"]["run"]["all"]["max_mu_required"]["value"]
                assert res["peak_actuator_force_n"][i] == pytest.approx(peak, rel=1e-12)
                assert res["max_mu_required"][i] == pytest.approx(mu, rel=1e-12)
                cot = s["forces"]["energy"]["cost_of_transport"]
                if cot is not None:
                    assert res["cost_of_transport"][i] == pytest.approx(cot, rel=1e-9)
            i += 1
    assert res["feasible"].any() and not res["feasible"].all(), "the grid crosses the feasible region"


def test_threads_do_not_change_the_result():
    cfg = feasible_72()
    one = diametral.sweep(cfg, vary=VARY, threads=1)
    two = diametral.sweep(cfg, vary=VARY, threads=2)
    assert one.threads == 1 and two.threads == 2
    for k in one:
        assert np.array_equal(one[k], two[k]) if one[k].dtype != np.float64 else np.array_equal(one[k], two[k], equal_nan=True), k


def test_invalid_designs_are_rows_not_errors():
    res = diametral.sweep(diametral.preset(BASE), vary={"gait.theta0_deg": [60.0, 75.0], "robot.legs": [4, 2]})
    assert res["status"].tolist()[0] == "invalid"
    assert "gait.theta0_deg" in res["reason"][0]
    assert res["robot.legs"].tolist() == [4.0, 2.0, 4.0, 2.0]
    assert not res["feasible"][0] and math.isnan(res["step_length_m"][0])


def test_gil_is_released_during_a_sweep():
    cfg = diametral.preset(BASE)
    vary = {"gait.theta0_deg": np.linspace(70, 80, 40), "gait.profile.rate_mps": np.linspace(0.1, 0.3, 25)}

    def sweep():
        assert diametral.sweep(cfg, vary=vary, threads=1).designs == 1000

    assert_releases_gil(sweep)


@pytest.mark.parametrize(
    "vary,threads,message",
    [
        ({}, None, "at least one key"),
        ({"robot.nope": [1.0]}, None, "unknown key"),
        ({"gait.impact_model": [1.0]}, None, "not numeric"),
        ({"gait.profile.acceleration_mps2": [1.0]}, None, "not a key of the config's profile kind"),
        ({"gait.theta0_deg": []}, None, "no values"),
        ({"gait.theta0_deg": [70.0, float("nan")]}, None, "must be finite"),
        ({"robot.legs": [3.5]}, None, "whole number"),
        ({"gait.theta0_deg": [[70.0, 72.0]]}, None, "1-D"),
        ({"gait.theta0_deg": ["a"]}, None, "must be numbers"),
        ({"gait.theta0_deg": [70.0]}, 0, "threads"),
        ({"gait.theta0_deg": [70.0]}, 100000, "threads"),
    ],
)
def test_sweep_input_errors(vary, threads, message):
    with pytest.raises(diametral.ConfigError, match=message):
        diametral.sweep(diametral.preset(BASE), vary=vary, threads=threads)


def test_sweep_result_extras():
    res = diametral.sweep(diametral.preset(BASE), vary={"gait.theta0_deg": 75.0})
    assert res.designs == 1 and res.elapsed_s > 0 and res.designs_per_s > 0
    pd = pytest.importorskip("pandas")
    assert list(res.to_pandas().columns) == list(res)
