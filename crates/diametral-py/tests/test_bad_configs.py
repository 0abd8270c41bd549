"""The CLI's corpus of bad configs: each raises ConfigError with the CLI's message."""

from __future__ import annotations

import pytest

import diametral
from conftest import BAD, cli_error, run_cli


def _table():
    out = []
    for line in (BAD / "EXPECTED.tsv").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        file, expected = line.split("\t", 1)
        out.append((file, expected))
    return out


TABLE = _table()


def test_corpus_is_large():
    assert len(TABLE) >= 25
    assert {f for f, _ in TABLE} == {p.name for p in BAD.glob("*.toml")}


@pytest.mark.parametrize("file,expected", TABLE)
def test_bad_config_raises_the_clis_message(cli, tmp_path, file, expected):
    path = BAD / file
    with pytest.raises(diametral.ConfigError) as e:
        diametral.load(path)
    msg = str(e.value)
    assert expected in msg
    assert "\n" not in msg and "panicked" not in msg
    out = tmp_path / "out"
    assert msg == cli_error(run_cli(cli, "simulate", str(path), "--out", str(out)))
    assert not out.exists()


def test_text_of_a_bad_config_raises_too():
    for file, expected in TABLE:
        raw = (BAD / file).read_bytes()
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            continue
        with pytest.raises(diametral.ConfigError) as e:
            diametral.Config.from_toml(text, name=str(BAD / file))
        assert expected in str(e.value), file


def test_missing_file():
    with pytest.raises(diametral.ConfigError, match="cannot read"):
        diametral.load("/nonexistent/config.toml")
