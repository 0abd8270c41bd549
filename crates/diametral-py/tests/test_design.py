"""Design tools: the same records as `diametral design ... --json`."""

from __future__ import annotations

import dataclasses
import json

import pytest

import diametral
from conftest import EXAMPLES, run_cli

# feasible-72 has a feasible band of constant rates (four-legs has none once the touchdown
# impulses are checked).
FEASIBLE = EXAMPLES / "feasible-72.toml"


def _cli_json(cli, *args):
    p = run_cli(cli, "design", *args, "--json")
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


@pytest.mark.parametrize("legs", [3, 4, 7])
def test_schemes_equal_the_clis(cli, legs):
    for n, f in ((1, diametral.design.scheme1), (2, diametral.design.scheme2)):
        rec = f(legs)
        assert dataclasses.is_dataclass(rec)
        assert dataclasses.asdict(rec) == _cli_json(cli, f"scheme{n}", "--legs", str(legs))
        assert rec.legs == legs and rec.scheme == n


def test_scheme2_for_three_legs_is_the_papers():
    assert diametral.design.scheme2(3).theta0_deg == pytest.approx(68.08, abs=0.005)


def test_limits_equal_the_clis(cli):
    cfg = diametral.load(str(FEASIBLE))
    rec = diametral.design.limits(cfg)
    cli_rec = _cli_json(cli, "limits", str(FEASIBLE))
    assert dataclasses.asdict(rec) == cli_rec
    assert rec.feasible and rec.lower.value < 0.22 < rec.upper.value
    assert rec.upper.check == cli_rec["upper"]["check"]
    scanned = diametral.design.limits(cfg, scan=(0.01, 1.0))
    assert dataclasses.asdict(scanned) == _cli_json(cli, "limits", str(FEASIBLE), "--scan", "0.01:1")
    # A config with no feasible rate says so too, as the CLI does.
    sim1 = diametral.design.limits(diametral.preset("paper-sim1"))
    assert dataclasses.asdict(sim1) == _cli_json(cli, "limits", "--preset", "paper-sim1")
    assert sim1.feasible is False


def test_periodic_equals_the_clis(cli):
    rec = diametral.design.periodic(diametral.preset("four-legs"), apex_margin=0.3)
    assert dataclasses.asdict(rec) == _cli_json(cli, "periodic", "--preset", "four-legs", "--apex-margin", "0.3")
    assert rec.found and rec.fixed_point.start_rate_mps > 0
    assert rec.profile_toml.startswith("[gait.profile]")
    # Its profile, set by replace(), runs without a speed jump at touchdown.
    profile = {}
    for line in rec.profile_toml.splitlines()[1:]:
        k, v = line.split(" = ")
        profile[k] = json.loads(v)
    assert profile["kind"] == "smooth"
    assert profile["start_rate_mps"] == rec.fixed_point.start_rate_mps
    cfg = diametral.preset("four-legs").replace({"gait.profile": profile})
    run = diametral.simulate(cfg, cycles=2)
    assert run.summary["outcome"]["status"] == "completed"
    assert abs(run.cycles[0]["touchdown_speed_jump_mps"]) < 1e-6


def test_design_input_errors():
    with pytest.raises(diametral.ConfigError, match="legs"):
        diametral.design.scheme1(1)
    with pytest.raises(diametral.ConfigError, match="legs"):
        diametral.design.scheme2(1001)
    with pytest.raises(diametral.ConfigError, match="apex_margin"):
        diametral.design.periodic(diametral.preset("four-legs"), apex_margin=0.0)
    with pytest.raises(diametral.ConfigError, match="scan"):
        diametral.design.limits(diametral.preset("four-legs"), scan=(1.0, 0.5))
    with pytest.raises(TypeError):
        diametral.design.limits("four-legs")
