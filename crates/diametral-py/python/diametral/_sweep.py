"""Sweeps: a grid of designs around a config, evaluated in parallel in Rust."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Dict, Optional

import numpy as np

from . import _native
from ._config import Config

__all__ = ["sweep", "SweepResult"]


class SweepResult(dict):
    """The result of :func:`sweep`: a dict of column name -> 1-D numpy array, one entry per
    column of the CSV that ``diametral sweep`` writes, one row per design, in the same
    order. Also carries ``designs``, ``threads``, ``elapsed_s`` (wall time of the
    evaluations) and ``designs_per_s``."""

    designs: int
    threads: int
    elapsed_s: float

    @property
    def designs_per_s(self) -> float:
        """Designs evaluated per second of wall time."""
        return self.designs / max(self.elapsed_s, 1e-12)

    def to_pandas(self) -> Any:
        """The result as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("SweepResult.to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(dict(self))


def sweep(
    config: Config,
    vary: Mapping[str, Any],
    threads: Optional[int] = None,
) -> SweepResult:
    """Evaluate every design of a grid around ``config``, as ``diametral sweep`` does.

    ``vary`` maps numeric config keys (dotted paths, e.g. ``"gait.theta0_deg"``) to their
    values (array-like, 1-D); the grid is their Cartesian product, the first key varying
    slowest. Each design is the library's summary-only evaluation with every check; a
    design the library rejects is a row with status ``"invalid"`` and the reason.

    Returns a :class:`SweepResult`: one column per varied key (float64), then ``feasible``
    (bool), ``status``, ``first_failed_check`` (str, object arrays; ``""`` when none),
    ``first_failed_margin``, ``step_length_m``, ``period_s``, ``average_speed_mps``,
    ``peak_actuator_force_n``, ``max_mu_required``, ``cost_of_transport`` (float64, NaN
    where the CSV cell is empty) and ``reason`` (str).

    Runs on ``threads`` workers (default: one per core) with the GIL released, so other
    Python threads run meanwhile. Bad keys or values raise :class:`diametral.ConfigError`.
    """
    if not isinstance(config, Config):
        raise TypeError(f"config must be a diametral.Config, not {type(config).__name__}")
    if not isinstance(vary, Mapping):
        raise TypeError(f"vary must be a mapping of config keys to values, not {type(vary).__name__}")
    axes = []
    for key, values in vary.items():
        if not isinstance(key, str):
            raise TypeError(f"vary keys are dotted config keys (str), not {type(key).__name__}")
        try:
            arr = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise _native.ConfigError(f"invalid vary key `{key}`: its values must be numbers ({e})") from None
        if arr.ndim == 0:
            arr = arr.reshape(1)
        if arr.ndim != 1:
            raise _native.ConfigError(
                f"invalid vary key `{key}`: its values must be a 1-D sequence, got shape {arr.shape}"
            )
        axes.append((key, arr.tolist()))
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)):
        raise TypeError(f"threads must be an int or None, not {type(threads).__name__}")
    numeric, feasible, text, elapsed, used = _native.sweep(config._native, axes, threads)
    text = dict(text)
    out = SweepResult()
    for key, _ in axes:
        out[key] = numeric[key]
    for col in _native.SWEEP_RESULT_COLUMNS:
        if col == "feasible":
            out[col] = feasible
        elif col in text:
            a = np.empty(len(text[col]), dtype=object)
            a[:] = text[col]
            out[col] = a
        else:
            out[col] = numeric[col]
    out.designs = len(feasible)
    out.threads = int(used)
    out.elapsed_s = float(elapsed)
    return out

