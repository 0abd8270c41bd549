"""Configs: presets, files, TOML text, dict-like access and replace()."""

from __future__ import annotations

import re

import pytest

import diametral
from conftest import EXAMPLES, PRESETS, REPO, cli_error, run_cli


def test_presets_are_the_clis(cli):
    names = list(diametral.presets())
    assert names == PRESETS
    listing = run_cli(cli, "presets").stdout
    for n in names:
        assert n in listing


def test_config_error_is_a_value_error():
    assert issubclass(diametral.ConfigError, ValueError)
    with pytest.raises(ValueError):
        diametral.preset("no-such-preset")


def test_unknown_preset_message_is_the_clis(cli):
    with pytest.raises(diametral.ConfigError) as e:
        diametral.preset("no-such-preset")
    expected = cli_error(run_cli(cli, "check", "--preset", "no-such-preset"))
    assert str(e.value) == expected


@pytest.mark.parametrize("name", PRESETS)
def test_to_toml_round_trips_and_is_show_config(cli, name):
    c = diametral.preset(name)
    text = c.to_toml()
    assert diametral.Config.from_toml(text) == c
    assert text == run_cli(cli, "show-config", "--preset", name).stdout


def test_load_equals_from_toml_and_records_the_path():
    path = EXAMPLES / "feasible-72.toml"
    a = diametral.load(path)
    b = diametral.Config.from_toml(path.read_text(), name=str(path))
    assert a == b
    assert a.source == ("file", str(path))
    assert diametral.load(str(path)) == a


def test_dict_like_read_access():
    c = diametral.preset("paper-sim1")
    assert c["gait.theta0_deg"] == 70.0
    assert c["robot.legs"] == 3 and isinstance(c["robot.legs"], int)
    assert c["gait.profile.kind"] == "constant_rate"
    assert c["robot"]["leg_length_m"] == 0.6
    assert "gait.profile.rate_mps" in c and "gait.nope" not in c
    with pytest.raises(KeyError):
        c["gait.nope"]
    keys = list(c)
    assert len(keys) == len(c) and len(set(keys)) == len(keys)
    assert "simulation.cycles" in keys and "forces.model" in keys
    assert all(not isinstance(c[k], dict) for k in keys)
    # Section dicts are copies: the config cannot be changed through them.
    c["robot"]["legs"] = 99
    assert c["robot.legs"] == 3
    assert c.to_dict()["gait"]["theta0_deg"] == 70.0


def test_replace_returns_a_new_validated_config():
    c = diametral.preset("paper-sim1")
    d = c.replace({"gait.theta0_deg": 72.0, "gait.profile.rate_mps": 0.22, "robot.legs": 3})
    assert d["gait.theta0_deg"] == 72.0 and d["gait.profile.rate_mps"] == 0.22
    assert c["gait.theta0_deg"] == 70.0, "the original is unchanged"
    assert d != c and d.source == c.source
    assert c.replace({}) == c
    # numpy scalars are numbers too
    np = pytest.importorskip("numpy")
    assert c.replace({"robot.legs": np.int64(4), "gait.theta0_deg": np.float64(75)})["robot.legs"] == 4


def test_replace_profile_kind_and_none():
    c = diametral.preset("paper-sim1")
    s = c.replace({"gait.profile.kind": "smooth", "gait.profile.start_rate_mps": 0.1,
                   "gait.profile.end_rate_mps": 0.3})
    assert s["gait.profile"] == {"kind": "smooth", "start_rate_mps": 0.1, "end_rate_mps": 0.3,
                                 "duration_s": None}
    t = c.replace({"gait.profile": {"kind": "constant_acceleration", "start_rate_mps": 0.2,
                                    "acceleration_mps2": 0.5}})
    assert t["gait.profile.acceleration_mps2"] == 0.5
    assert c.replace({"robot.core_inertia_kgm2": None})["robot.core_inertia_kgm2"] is None
    assert c.replace({"robot.core_inertia_kgm2": 0.1})["robot.core_inertia_kgm2"] == 0.1


# (changes, the TOML line of the same change in a file, expected substring)
BAD_REPLACEMENTS = [
    ({"gait.theta0_deg": 95.0}, ("theta0_deg = 70.0", "theta0_deg = 95.0"), "gait.theta0_deg = 95"),
    ({"robot.legs": 1}, ("legs = 3", "legs = 1"), "robot.legs = 1 is invalid"),
    ({"robot.legs": "three"}, ("legs = 3", 'legs = "three"'), "has the wrong type (string)"),
    ({"robot.legs": 3.5}, ("legs = 3", "legs = 3.5"), "has the wrong type (float)"),
    ({"robot.core_radius_m": float("nan")}, ("core_radius_m = 0.15", "core_radius_m = nan"), "robot.core_radius_m = NaN"),
    ({"robot.legz": 3}, ("legs = 3", "legs = 3\nlegz = 3"), "unknown key `robot.legz`"),
    ({"gait.impact_model": "elastic"}, ('impact_model = "paper"', 'impact_model = "elastic"'), "must be one of"),
    ({"simulation.cycles": 0}, ("cycles = 3", "cycles = 0"), "simulation.cycles = 0"),
    ({"gait.profile.rate_mps": -0.1}, ("rate_mps = 0.25", "rate_mps = -0.1"), "gait.profile.rate_mps"),
    ({"forces.model": "magic"}, ('model = "particle"', 'model = "magic"'), "forces.model"),
    ({"gait.profile.kind": "smooth"}, ('kind = "constant_rate"\n', 'kind = "smooth"\n'), "missing required key `gait.profile.start_rate_mps`"),
    ({"gait.profile.kind": "smooth", "gait.profile.rate_mps": 0.25}, ('kind = "constant_rate"\n', 'kind = "smooth"\n'), "`gait.profile.rate_mps` is not a key of profile kind \"smooth\""),
    ({"robot.leg_length_m": 0.2}, ("leg_length_m = 0.6", "leg_length_m = 0.2"), "robot.leg_length_m = 0.2"),
]


def _without_source(message: str) -> str:
    """The message after `SOURCE[, line L, column C]: `."""
    m = re.match(r"^(preset `[^`]*`|config `[^`]*`)(, line \d+, column \d+)?: (.*)$", message)
    assert m, message
    return m.group(3)


@pytest.mark.parametrize("changes,edit,expected", BAD_REPLACEMENTS)
def test_replace_errors_are_the_clis(cli, tmp_path, changes, edit, expected):
    c = diametral.preset("paper-sim1")
    with pytest.raises(diametral.ConfigError) as e:
        c.replace(changes)
    msg = str(e.value)
    assert expected in msg
    assert msg.startswith("preset `paper-sim1`: ")
    # The same change made in a config file: the CLI says the same after its location.
    text = c.to_toml()
    old, new = edit
    assert old in text, old
    text = text.replace(old, new, 1)
    if changes.get("gait.profile.kind") and "gait.profile.rate_mps" not in changes:
        text = text.replace("rate_mps = 0.25\n", "", 1)  # a new kind: the old keys go
    path = tmp_path / "edited.toml"
    path.write_text(text)
    cli_msg = cli_error(run_cli(cli, "check", str(path)))
    assert _without_source(cli_msg) == _without_source(msg)


def test_replace_rejects_non_mapping_and_bad_values():
    c = diametral.preset("paper-sim1")
    with pytest.raises(TypeError):
        c.replace([("robot.legs", 3)])
    with pytest.raises(diametral.ConfigError, match="wrong type"):
        c.replace({"robot.legs": object()})
    with pytest.raises(diametral.ConfigError, match="is a value, not a table"):
        c.replace({"robot.legs.x": 1})
    with pytest.raises(diametral.ConfigError, match="must be an integer in 2..=1000"):
        c.replace({"robot.legs": 2**80})


def test_from_toml_errors_are_located():
    with pytest.raises(diametral.ConfigError) as e:
        diametral.Config.from_toml("[robot]\ncore_radius_m = 0.15.3\n", name="mine.toml")
    assert str(e.value).startswith("config `mine.toml`, line 2, column")
    with pytest.raises(TypeError):
        diametral.Config.from_toml(b"[robot]")
