"""Runs: ``simulate`` and the :class:`Run` it returns."""

from __future__ import annotations

import html
import json
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _native
from ._config import Config, preset

__all__ = ["Run", "simulate"]

Columns = Dict[str, np.ndarray]


class Run:
    """A finished run of one config: the verdict, the per-cycle records, every sample.

    * ``summary``: a dict equal to the ``summary.json`` that ``diametral simulate`` writes;
      ``feasible``, ``outcome``, ``checks``, ``cycles`` are its entries.
    * ``trajectory``, ``legs``, ``forces``: the columns of ``trajectory.csv``, ``legs.csv``
      and ``forces.csv``, each a dict of column name -> 1-D numpy array (float64; the
      ``event`` column of the trajectory is a numpy str array, ``""`` between events; an
      empty cell of ``forces.csv``, an absent contact, is NaN).
    * ``save(directory)`` writes the CLI's files, byte for byte; ``report_html()`` the
      report; in Jupyter a run shows its report.

    Arrays are built once, on first access, straight from the simulation (no per-element
    Python objects); they are read-only views of the run.
    """

    __slots__ = ("_native", "config", "_summary", "_tables")

    def __init__(self, native: "_native.NativeRun", config: Config) -> None:
        self._native = native
        #: The config that ran (with any ``cycles``/``forces``/``sample_rate_hz`` applied).
        self.config = config
        self._summary: Optional[Dict[str, Any]] = None
        self._tables: Dict[str, Columns] = {}

    @property
    def summary(self) -> Dict[str, Any]:
        """``summary.json`` as a dict (a fresh copy each time)."""
        if self._summary is None:
            self._summary = json.loads(self._native.summary_json())
        return json.loads(json.dumps(self._summary))

    @property
    def feasible(self) -> bool:
        """Whether every check passed and every cycle completed."""
        return bool(self._native.feasible())

    @property
    def outcome(self) -> Dict[str, Any]:
        """How the run ended (``summary["outcome"]``)."""
        return self.summary["outcome"]

    @property
    def checks(self) -> List[Dict[str, Any]]:
        """Every check with its signed margin (``summary["checks"]``)."""
        return self.summary["checks"]

    @property
    def cycles(self) -> List[Dict[str, Any]]:
        """One record per started cycle (``summary["cycles"]``)."""
        return self.summary["cycles"]

    def _table(self, name: str) -> Columns:
        if name not in self._tables:
            if name == "trajectory":
                numeric, codes, names = self._native.trajectory()
                event = np.asarray(names)[codes]
                cols: Columns = {}
                for col in _native.TRAJECTORY_COLUMNS:
                    cols[col] = event if col == "event" else numeric[col]
            elif name == "legs":
                cols = dict(self._native.legs())
            else:
                cols = dict(self._native.forces())
            for a in cols.values():
                a.flags.writeable = False
            self._tables[name] = cols
        return dict(self._tables[name])

    @property
    def trajectory(self) -> Columns:
        """The columns of ``trajectory.csv``: time, phase, cycle, event, the centre's
        position, velocity and acceleration, core angle and spin, theta, beta, r1, r2 and
        the energies; one row per sample (each event instant twice: last row of the old
        mode, first of the new)."""
        return self._table("trajectory")

    @property
    def legs(self) -> Columns:
        """The columns of ``legs.csv``: every leg's protrusion and rate at every sample."""
        return self._table("legs")

    @property
    def forces(self) -> Columns:
        """The columns of ``forces.csv``: actuator forces, contact forces, friction needed,
        bearing forces, couples and powers (empty arrays when the run did not start)."""
        return self._table("forces")

    def to_pandas(self, table: str = "trajectory") -> Any:
        """One table (``"trajectory"``, ``"legs"`` or ``"forces"``) as a pandas DataFrame.

        Needs pandas (``pip install pandas``); raises ImportError without it.
        """
        if table not in ("trajectory", "legs", "forces"):
            raise ValueError(f"table must be 'trajectory', 'legs' or 'forces', not {table!r}")
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError(
                "Run.to_pandas() needs pandas, which is not installed: pip install pandas"
            ) from e
        return pd.DataFrame(self._table(table))

    def files(self) -> Dict[str, bytes]:
        """Every file ``diametral simulate`` writes for this run: name -> contents."""
        return dict(self._native.files())

    def save(self, directory: Union[str, "os.PathLike[str]"]) -> List[Path]:
        """Write the run's files into ``directory`` (created if needed), byte-identical to
        ``diametral simulate --out DIRECTORY``, atomically as the CLI does. Returns the
        paths written. Raises OSError if they cannot be written."""
        d = Path(os.fspath(directory))
        return [d / name for name in self._native.save(str(d))]

    def report_html(self) -> str:
        """The self-contained HTML report (``report.html``)."""
        return self._native.report_html()

    def _repr_html_(self) -> str:
        # The report is a whole page with its own styles and script: an iframe keeps it
        # apart from the notebook's page.
        doc = html.escape(self.report_html(), quote=True)
        return (
            f'<iframe srcdoc="{doc}" style="width: 100%; height: 720px; border: 0" '
            f'title="diametral report"></iframe>'
        )

    def __repr__(self) -> str:
        o = self._summary["outcome"] if self._summary else json.loads(self._native.summary_json())["outcome"]
        kind, name = self.config.source
        verdict = "feasible" if self.feasible else "infeasible"
        return f"<diametral.Run of {kind} {name!r}: {verdict}, {o.get('status')}>"


def simulate(
    config: Union[Config, str],
    cycles: Optional[int] = None,
    forces: Optional[str] = None,
    sample_rate_hz: Optional[float] = None,
) -> Run:
    """Run ``config`` (a :class:`Config`, or a preset name) as ``diametral simulate``
    does, with its force analysis and every check.

    ``cycles``, ``forces`` (the force model: ``"particle"``, ``"min_norm"`` or
    ``"min_friction"``) and ``sample_rate_hz`` override ``simulation.cycles``,
    ``forces.model`` and ``simulation.sample_rate_hz``. A bad value raises
    :class:`diametral.ConfigError`. The GIL is released while the run is computed.
    """
    if isinstance(config, str):
        config = preset(config)
    if not isinstance(config, Config):
        raise TypeError(f"config must be a diametral.Config or a preset name, not {type(config).__name__}")
    changes: Dict[str, Any] = {}
    if cycles is not None:
        changes["simulation.cycles"] = cycles
    if forces is not None:
        changes["forces.model"] = forces
    if sample_rate_hz is not None:
        changes["simulation.sample_rate_hz"] = sample_rate_hz
    if changes:
        config = config.replace(changes)
    return Run(_native.simulate(config._native), config)
