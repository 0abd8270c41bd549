"""Shared fixtures: the repository, the CLI binary (built with cargo if needed) and its
outputs, against which the package is compared."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import threading
import time
from pathlib import Path
from typing import Dict, List

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]
BAD = REPO / "crates" / "diametral-cli" / "tests" / "bad"
EXAMPLES = REPO / "docs" / "examples"
PRESETS = ["paper-sim1", "paper-sim2", "rigid-sim1", "four-legs"]


def _build_cli() -> Path:
    exe = os.environ.get("DIAMETRAL_CLI")
    if exe:
        return Path(exe)
    # The release profile, as the wheel: the library crates are shared with its build.
    subprocess.run(
        ["cargo", "build", "--release", "--locked", "-q", "-p", "diametral-cli", "--bin", "diametral"],
        cwd=REPO,
        check=True,
    )
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "diametral"


@pytest.fixture(scope="session")
def cli() -> Path:
    """Path of the `diametral` CLI binary."""
    exe = _build_cli()
    assert exe.is_file(), exe
    return exe


def run_cli(cli: Path, *args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True)


@pytest.fixture(scope="session")
def cli_runs(cli: Path, tmp_path_factory) -> Dict[str, Path]:
    """`diametral simulate --preset NAME --out DIR` for every preset: name -> DIR."""
    root = tmp_path_factory.mktemp("cli-runs")
    out = {}
    for name in PRESETS:
        d = root / name
        p = run_cli(cli, "simulate", "--preset", name, "--out", str(d))
        assert p.returncode == 0, p.stderr
        out[name] = d
    return out


def read_csv_columns(path: Path) -> Dict[str, List[str]]:
    """A CSV file as column name -> list of cell texts."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {h: [r[i] for r in body] for i, h in enumerate(header)}


def as_float(cells: List[str]) -> np.ndarray:
    return np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)


def cli_error(p: subprocess.CompletedProcess) -> str:
    """The CLI's one-line message, without `error: `."""
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = [l for l in p.stderr.splitlines() if l.strip()]
    assert len(lines) == 1, p.stderr
    assert lines[0].startswith("error: ")
    return lines[0][len("error: "):]


def load_json(path: Path):
    return json.loads(path.read_text())


def assert_releases_gil(call, seconds: float = 0.3) -> None:
    """Runs ``call()`` repeatedly for ``seconds`` while a second Python thread ticks every
    millisecond, and asserts that it ticked throughout: a call that held the GIL would let
    it tick only between calls. Repeating the call makes the window independent of how
    fast the machine and the engine are."""
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    start = time.perf_counter()
    calls = 0
    while time.perf_counter() - start < seconds:
        call()
        calls += 1
    end = time.perf_counter()
    done.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    assert len(during) >= 0.25 * (end - start) / 0.002, (len(during), end - start, calls)
