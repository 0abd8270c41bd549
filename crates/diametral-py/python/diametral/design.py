"""Design tools: the paper's Schemes 1 and 2, the feasible actuation limits, periodic gaits.

Each function returns a frozen dataclass whose fields are those of the JSON object that the
matching ``diametral design ... --json`` command prints (nested objects are dataclasses
too; ``dataclasses.asdict(record)`` gives back that JSON object).
"""

from __future__ import annotations

import dataclasses
import json
import keyword
from typing import Any, Dict, Optional, Tuple

from . import _native
from ._config import Config

__all__ = ["scheme1", "scheme2", "limits", "periodic"]

_classes: Dict[Tuple[str, Tuple[str, ...]], type] = {}


def _record(name: str, value: Any) -> Any:
    """JSON objects as frozen dataclasses named after their place, recursively."""
    if isinstance(value, dict):
        fields = tuple(value)
        for f in fields:
            if not f.isidentifier() or keyword.iskeyword(f):  # pragma: no cover - not in the CLI's JSON
                raise RuntimeError(f"field {f!r} of {name} is not a Python identifier")
        key = (name, fields)
        cls = _classes.get(key)
        if cls is None:
            cls = dataclasses.make_dataclass(name, list(fields), frozen=True)
            cls.__module__ = __name__
            cls.__doc__ = f"{name}: a record of the diametral CLI's JSON output (fields as there)."
            _classes[key] = cls
        return cls(**{f: _record(_class_name(f), v) for f, v in value.items()})
    if isinstance(value, list):
        return [_record(name, v) for v in value]
    return value


def _class_name(field: str) -> str:
    return "".join(p.capitalize() for p in field.split("_")) + "Record"


def _check_config(config: Config) -> None:
    if not isinstance(config, Config):
        raise TypeError(f"config must be a diametral.Config, not {type(config).__name__}")


def scheme1(legs: int = 3) -> Any:
    """Scheme 1 of the paper for ``legs`` legs (2..1000): the theta0 that minimises the
    larger of the two departures, in closed form, confirmed by a numerical minimisation
    (``diametral design scheme1 --legs N --json``)."""
    return _record("SchemeRecord", json.loads(_native.scheme(1, legs)))


def scheme2(legs: int = 3) -> Any:
    """Scheme 2 of the paper for ``legs`` legs (2..1000): the theta0 that minimises the sum
    of the two departures (``diametral design scheme2 --legs N --json``)."""
    return _record("SchemeRecord", json.loads(_native.scheme(2, legs)))


def limits(config: Config, scan: Optional[Tuple[float, float]] = None) -> Any:
    """The range of the Phase I actuation (the rate for ``constant_rate``) over which the
    robot of ``config`` passes every check, each bound with the check that sets it
    (``diametral design limits --json``). ``scan`` = (LO, HI) is the scanned range
    (default 0.001..50 m/s for rates, 0.001..500 m/s^2 for accelerations)."""
    _check_config(config)
    if scan is not None:
        lo, hi = scan
        scan = (float(lo), float(hi))
    return _record("LimitsRecord", json.loads(_native.limits(config._native, scan)))


def periodic(config: Config, apex_margin: float = 0.2) -> Any:
    """The smooth profile that makes the gait of ``config`` periodic with Phase II apex
    margin ``apex_margin`` (> 0): fixed point, energy per cycle, return-map derivative, a
    50-cycle confirmation and the ``[gait.profile]`` block (``diametral design periodic
    --json``)."""
    _check_config(config)
    return _record("PeriodicRecord", json.loads(_native.periodic(config._native, float(apex_margin))))
