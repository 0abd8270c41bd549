"""No Rust panic crosses into Python; the example script runs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import diametral
from diametral import _native


@pytest.mark.parametrize("in_worker", [False, True])
def test_a_panic_becomes_internal_error(in_worker):
    with pytest.raises(diametral.InternalError, match="test panic"):
        _native._panic_for_test(in_worker)
    assert issubclass(diametral.InternalError, RuntimeError)
    # The module still works afterwards.
    assert diametral.simulate("four-legs", cycles=1).outcome["status"] == "completed"


def test_public_api_has_docstrings():
    names = ["Config", "Run", "SweepResult", "load", "preset", "presets", "simulate", "sweep",
             "ConfigError", "InternalError"]
    for n in names:
        assert getattr(diametral, n).__doc__, n
    for n in ["scheme1", "scheme2", "limits", "periodic", "optimize", "pareto", "NoFeasibleDesign"]:
        assert getattr(diametral.design, n).__doc__, n
    for cls in (diametral.Config, diametral.Run):
        for attr, v in vars(cls).items():
            if not attr.startswith("_") and (callable(v) or isinstance(v, property)):
                assert v.__doc__, f"{cls.__name__}.{attr}"


def test_typing_files_are_installed():
    pkg = Path(diametral.__file__).parent
    assert (pkg / "py.typed").is_file()
    assert (pkg / "_native.pyi").is_file()


def test_example_plots_fig7(tmp_path):
    pytest.importorskip("matplotlib")
    script = Path(__file__).resolve().parents[1] / "examples" / "fig7.py"
    out = tmp_path / "fig7.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
