"""The gait optimiser from Python: the same records and files as `diametral design optimize`,
every returned design feasible under a full simulate, deterministic, and its errors."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import diametral
from conftest import EXAMPLES, assert_releases_gil, cli_error, read_csv_columns, run_cli

# feasible-72: the paper's robot at theta0 = 72 deg, feasible at a constant rate (four-legs
# has no feasible constant rate once the touchdown impulses are checked).
FEASIBLE = EXAMPLES / "feasible-72.toml"
# A quick run: the tests check behaviour and equality with the CLI, not optimality.
QUICK = dict(knots=2, starts=2, max_evaluations=60, threads=2)
QUICK_FLAGS = ["--knots", "2", "--starts", "2", "--max-evals", "60", "--threads", "2"]


def _without(d, *keys):
    d = dict(d)
    for k in keys:
        d.pop(k)
    return d


@pytest.fixture(scope="module")
def base():
    return diametral.load(str(FEASIBLE))


@pytest.fixture(scope="module")
def optimum(base):
    return diametral.design.optimize(base, free={"gait.theta0_deg": (70.0, 74.0)},
                                     margins={"friction": 0.01}, **QUICK)


def test_optimize_equals_the_cli(cli, tmp_path, optimum):
    best = tmp_path / "best.toml"
    p = run_cli(cli, "design", "optimize", str(FEASIBLE), *QUICK_FLAGS,
                "--free", "gait.theta0_deg=70:74", "--margin", "friction=0.01",
                "--json", "--out", str(best))
    assert p.returncode == 0, p.stderr
    expected = json.loads(p.stdout)
    got = dataclasses.asdict(optimum)
    assert list(got) == list(expected), "the fields of the --json object, in order"
    assert got["files"] == [] and expected["files"] == [str(best)]
    # Everything but the wall time and the files written: equal, numbers bit for bit.
    assert _without(got, "elapsed_s", "files") == _without(expected, "elapsed_s", "files")
    # The optimum as a config file: byte-identical to --out.
    assert optimum.config_toml.encode() == best.read_bytes()
    assert optimum.feasible and optimum.confirmed_by_simulate


def test_every_returned_design_passes_a_full_simulate(optimum):
    assert optimum.config["gait.profile.kind"] == "spline"
    knots = [v.value for v in optimum.variables if v.name.startswith("gait.profile.rates_mps")]
    assert optimum.config["gait.profile.rates_mps"] == knots
    theta0 = [v.value for v in optimum.variables if v.name == "gait.theta0_deg"]
    assert theta0 == [optimum.config["gait.theta0_deg"]] and 70.0 <= theta0[0] <= 74.0
    run = diametral.simulate(optimum.config)
    assert run.feasible, run.checks
    # Its checks are the record's: the same margins, and the extra friction margin kept.
    margins = {c["name"]: c["margin"] for c in run.checks}
    for c in optimum.checks:
        assert margins[c.name] == pytest.approx(c.margin, rel=1e-12, abs=1e-12), c.name
    assert margins["friction"] >= 0.01
    # The reported speed is the run's: step length over the period of a cycle.
    s = run.summary
    period = s["cycles"][0]["phase2_end_s"] - s["cycles"][0]["phase1_start_s"]
    assert optimum.objective.value == pytest.approx(s["geometry"]["step_length_m"] / period, rel=1e-9)


def test_never_worse_than_the_best_constant_rate(base, optimum):
    assert optimum.objective.name == "average_speed" and optimum.objective.sense == "maximise"
    assert optimum.objective.value >= optimum.constant_rate.value
    assert optimum.improvement == pytest.approx(optimum.objective.value - optimum.constant_rate.value, rel=1e-12)
    # The constant-rate design it reports is itself feasible.
    rate, theta0 = (v.value for v in optimum.constant_rate.variables)
    run = diametral.simulate(base.replace({"gait.profile.rate_mps": rate, "gait.theta0_deg": theta0}))
    assert run.feasible


def test_one_knot_recovers_the_upper_rate_limit(base):
    # With one knot (a constant rate) the fastest feasible design is the upper end of the
    # feasible rate band, found independently by `design limits` (bisection of the verdict).
    rec = diametral.design.optimize(base, knots=1, starts=1, max_evaluations=100)
    limits = diametral.design.limits(base)
    assert limits.feasible
    rate = rec.variables[0].value
    assert rate == pytest.approx(limits.upper.value, rel=1e-5)
    # The limit is bisected to a relative tolerance; the optimum cannot lie beyond it.
    assert rate <= limits.upper.value * (1 + 2 * limits.scan.rel_tol)
    # A fine scan of the band finds nothing faster.
    scan = diametral.sweep(base, vary={"gait.profile.rate_mps": np.linspace(limits.lower.value, limits.upper.value, 200)})
    fastest = np.max(scan["average_speed_mps"][scan["feasible"]])
    assert rec.objective.value >= fastest * (1 - 1e-6)
    assert rec.improvement == 0.0


def test_deterministic_whatever_the_thread_count(base):
    settings = dict(QUICK, threads=None)
    one = diametral.design.optimize(base, **dict(settings, threads=1))
    two = diametral.design.optimize(base, **dict(settings, threads=2))
    again = diametral.design.optimize(base, **dict(settings, threads=2))
    assert one.threads == 1 and two.threads == 2
    strip = lambda r: _without(dataclasses.asdict(r), "elapsed_s", "threads")
    assert strip(one) == strip(two) == strip(again)
    assert one.config_toml == two.config_toml == again.config_toml


def test_no_feasible_design_is_reported_with_the_failing_checks(cli):
    cfg = diametral.preset("paper-sim2")
    with pytest.raises(diametral.design.NoFeasibleDesign) as e:
        diametral.design.optimize(cfg, **QUICK)
    assert isinstance(e.value, diametral.ConfigError)
    msg = str(e.value)
    assert "no feasible design found" in msg and "leg_travel" in msg
    assert msg == cli_error(run_cli(cli, "design", "optimize", "--preset", "paper-sim2", *QUICK_FLAGS))
    rec = e.value.record
    assert rec.feasible is False and rec.confirmed_by_simulate is False
    assert any(c.name == "leg_travel" and not c.ok for c in rec.checks)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        (dict(free={"robot.wheels": (1.0, 2.0)}), "unknown key `robot.wheels`"),
        (dict(free={"gait.theta0_deg": (76.0, 74.0)}), "empty bounds"),
        (dict(free={"gait.theta0_deg": (75.0, 75.0)}), "empty bounds"),
        (dict(free={"robot.legs": (3.0, 5.0)}), "integer key"),
        (dict(objective="fastest"), "unknown objective"),
        (dict(margins={"grip": 1.0}), "unknown check `grip`"),
        (dict(margins={"friction": -1.0}), "must be >= 0"),
        (dict(knots=13), "invalid knots `13`"),
        (dict(knots=1, periodic=True), "knots"),
        (dict(rate_bounds=(0.0, 1.0)), "LO must be > 0"),
        (dict(apex_margin=float("nan")), "apex_margin"),
        (dict(starts=0), "invalid starts"),
        (dict(seed=-1), "invalid seed"),
        (dict(threads=0), "invalid threads"),
    ],
)
def test_bad_settings_raise_config_error(base, kwargs, message):
    with pytest.raises(diametral.ConfigError, match=message) as e:
        diametral.design.optimize(base, **kwargs)
    assert "--" not in str(e.value), "flag names are given as argument names"
    assert "\n" not in str(e.value)


def test_bad_types_raise_type_error(base):
    for kwargs in (dict(free=[("gait.theta0_deg", 70, 74)]), dict(free={"gait.theta0_deg": 70}),
                   dict(knots="2"), dict(knots=2.0), dict(periodic=1), dict(objective=3),
                   dict(margins={"friction": "a"})):
        with pytest.raises(TypeError):
            diametral.design.optimize(base, **kwargs)
    with pytest.raises(TypeError):
        diametral.design.optimize("feasible-72")


def test_pareto_equals_the_cli(cli, tmp_path, base):
    csv = tmp_path / "front.csv"
    p = run_cli(cli, "design", "optimize", str(FEASIBLE), *QUICK_FLAGS, "--pareto",
                "--pareto-points", "3", "--pareto-out", str(csv), "--json")
    assert p.returncode == 0, p.stderr
    expected = json.loads(p.stdout)
    front = diametral.design.pareto(base, points=3, **QUICK)
    got = dataclasses.asdict(front)
    assert _without(got, "elapsed_s", "files") == _without(expected, "elapsed_s", "files")
    assert front.csv.encode() == csv.read_bytes()
    assert front.svg.encode() == csv.with_suffix(".svg").read_bytes()
    cols = read_csv_columns(csv)
    assert len(front.points) == len(cols["point"]) >= 1
    # Feasible and mutually non-dominated.
    pts = [(q.first, q.second) for q in front.points]
    for i, (s_i, c_i) in enumerate(pts):
        for j, (s_j, c_j) in enumerate(pts):
            assert not (s_j >= s_i and c_j <= c_i and (s_j > s_i or c_j < c_i)), (i, j)
    with pytest.raises(diametral.ConfigError, match="must differ"):
        diametral.design.pareto(base, objectives=("average_speed", "average_speed"))


def test_gil_is_released_during_an_optimisation(base):
    assert_releases_gil(
        lambda: diametral.design.optimize(base, knots=3, starts=2, max_evaluations=150, threads=1)
    )
