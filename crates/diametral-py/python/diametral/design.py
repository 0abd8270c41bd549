"""Design tools: the paper's Schemes 1 and 2, the feasible actuation limits, periodic gaits,
the gait optimiser and its Pareto fronts.

Each function returns a frozen dataclass whose fields are those of the JSON object that the
matching ``diametral design ... --json`` command prints (nested objects are dataclasses
too; ``dataclasses.asdict(record)`` gives back that JSON object).
"""

from __future__ import annotations

import dataclasses
import json
import keyword
from collections.abc import Mapping
from typing import Any, Dict, List, Optional, Tuple

from . import _native
from ._config import Config

__all__ = ["scheme1", "scheme2", "limits", "periodic", "optimize", "pareto", "NoFeasibleDesign"]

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


class NoFeasibleDesign(_native.ConfigError):
    """:func:`optimize` found no feasible design: the message is the one ``diametral design
    optimize`` exits with (the least infeasible design and its failing checks); ``record``
    is the record of that least infeasible design (``record.feasible`` is False, its
    ``checks`` say by how much each check fails)."""

    def __init__(self, message: str, record: Any) -> None:
        super().__init__(message)
        self.record = record


def _int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        try:
            import operator

            return operator.index(value)
        except TypeError:
            raise TypeError(f"{name} must be an int, not {type(value).__name__}") from None
    return int(value)


def _float(name: str, value: Any) -> float:
    if isinstance(value, (bool, str)):
        raise TypeError(f"{name} must be a number, not {type(value).__name__}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, not {type(value).__name__}") from None


def _settings(
    config: Config,
    knots: Any,
    free: Optional[Mapping[str, Any]],
    margins: Optional[Mapping[str, Any]],
    apex_margin: Any,
    periodic: Any,
    rate_bounds: Any,
    starts: Any,
    max_evaluations: Any,
    seed: Any,
    threads: Any,
) -> Dict[str, Any]:
    _check_config(config)
    free_items: List[Tuple[str, float, float]] = []
    if free is not None:
        if not isinstance(free, Mapping):
            raise TypeError(f"free must be a mapping of config keys to (lo, hi), not {type(free).__name__}")
        for key, bounds in free.items():
            if not isinstance(key, str):
                raise TypeError(f"free keys are dotted config keys (str), not {type(key).__name__}")
            try:
                lo, hi = bounds
            except (TypeError, ValueError):
                raise TypeError(f"free[{key!r}] must be a pair (lo, hi), not {bounds!r}") from None
            free_items.append((key, _float(f"free[{key!r}]", lo), _float(f"free[{key!r}]", hi)))
    margin_items: List[Tuple[str, float]] = []
    if margins is not None:
        if not isinstance(margins, Mapping):
            raise TypeError(f"margins must be a mapping of check names to values, not {type(margins).__name__}")
        for name, v in margins.items():
            if not isinstance(name, str):
                raise TypeError(f"margins keys are check names (str), not {type(name).__name__}")
            margin_items.append((name, _float(f"margins[{name!r}]", v)))
    try:
        lo, hi = rate_bounds
    except (TypeError, ValueError):
        raise TypeError(f"rate_bounds must be a pair (lo, hi), not {rate_bounds!r}") from None
    if not isinstance(periodic, bool):
        raise TypeError(f"periodic must be a bool, not {type(periodic).__name__}")
    return dict(
        knots=_int("knots", knots),
        free=free_items,
        margins=margin_items,
        apex_margin=None if apex_margin is None else _float("apex_margin", apex_margin),
        periodic=periodic,
        rate_bounds=(_float("rate_bounds", lo), _float("rate_bounds", hi)),
        starts=_int("starts", starts),
        max_evaluations=_int("max_evaluations", max_evaluations),
        seed=_int("seed", seed),
        threads=None if threads is None else _int("threads", threads),
    )


def _with_extras(name: str, value: Dict[str, Any], extras: Dict[str, Any], doc: str) -> Any:
    """A record whose fields are the JSON object's, with extra read-only attributes that
    are not fields (``dataclasses.asdict`` still gives back the JSON object)."""
    fields = tuple(value)
    key = (name, fields)
    cls = _classes.get(key)
    if cls is None:
        namespace = {
            k: property(lambda self, k=k: self.__dict__["_extras"][k], doc=f"{k} (not a JSON field)")
            for k in extras
        }
        cls = dataclasses.make_dataclass(name, list(fields), frozen=True, namespace=namespace)
        cls.__module__ = __name__
        cls.__doc__ = doc
        _classes[key] = cls
    rec = cls(**{f: _record(_class_name(f), v) for f, v in value.items()})
    object.__setattr__(rec, "_extras", dict(extras))
    return rec


def optimize(
    config: Config,
    objective: str = "average_speed",
    knots: int = 4,
    free: Optional[Mapping[str, Tuple[float, float]]] = None,
    margins: Optional[Mapping[str, float]] = None,
    apex_margin: Optional[float] = None,
    periodic: bool = False,
    rate_bounds: Tuple[float, float] = (0.01, 3.0),
    starts: int = 8,
    max_evaluations: int = 400,
    seed: int = 1,
    threads: Optional[int] = None,
) -> Any:
    """The best Phase I actuation of ``config``'s robot under every check of the verdict
    (``diametral design optimize --json``; the same code, the same numbers).

    The rear leg's rate over Phase I is a ``spline`` of ``knots`` knots (1..12; 1 is a
    constant rate), each in ``rate_bounds`` (m/s); ``free`` adds numeric config keys with
    bounds as decision variables, e.g. ``{"gait.theta0_deg": (70, 80)}`` (set through the
    library's key table); ``margins`` asks extra margins of checks in their units, e.g.
    ``{"normal_force": 2.0, "friction": 0.05}``; ``apex_margin`` the Phase II apex margin;
    ``periodic`` makes the first knot the rate the touchdown leaves. ``objective`` is
    ``average_speed`` (max), ``cost_of_transport`` (min), ``peak_actuator_force`` (min) or
    ``robustness`` (max). COBYLA from ``starts`` deterministic starts (``seed``), at most
    ``max_evaluations`` evaluations each, on ``threads`` workers (default one per core),
    with the GIL released; the result does not depend on ``threads``.

    Returns a frozen dataclass with the fields of the ``--json`` object (objective, every
    check's margin at the optimum, the decision variables, evaluations, runs, the best
    constant-rate design and the improvement; ``files`` is empty), plus ``config`` (the
    optimum as a :class:`diametral.Config`, which :func:`diametral.simulate` runs
    feasible) and ``config_toml`` (the file ``--out`` writes, byte for byte).

    Bad settings raise :class:`diametral.ConfigError` with the CLI's message (flag names
    given as these argument names); no feasible design raises :class:`NoFeasibleDesign`.
    """
    if not isinstance(objective, str):
        raise TypeError(f"objective must be a str, not {type(objective).__name__}")
    settings = _settings(config, knots, free, margins, apex_margin, periodic, rate_bounds,
                         starts, max_evaluations, seed, threads)
    text, config_toml, no_feasible = _native.optimize(config._native, objective, **settings)
    best = Config.from_toml(config_toml, name="<optimum>")
    rec = _with_extras(
        "OptimizeRecord",
        json.loads(text),
        {"config": best, "config_toml": config_toml},
        "The result of diametral.design.optimize: the fields of `diametral design optimize "
        "--json`, plus `config` (the optimum as a Config) and `config_toml` (its file).",
    )
    if no_feasible is not None:
        raise NoFeasibleDesign(no_feasible, rec)
    return rec


def pareto(
    config: Config,
    objectives: Tuple[str, str] = ("average_speed", "cost_of_transport"),
    points: int = 7,
    knots: int = 4,
    free: Optional[Mapping[str, Tuple[float, float]]] = None,
    margins: Optional[Mapping[str, float]] = None,
    apex_margin: Optional[float] = None,
    periodic: bool = False,
    rate_bounds: Tuple[float, float] = (0.01, 3.0),
    starts: int = 8,
    max_evaluations: int = 400,
    seed: int = 1,
    threads: Optional[int] = None,
) -> Any:
    """The trade-off front of two objectives (``diametral design optimize --pareto
    FIRST,SECOND --pareto-points POINTS --json``): ``points`` (2..100) levels of the first
    objective, the second optimised at each; every point a feasible, non-dominated design
    confirmed by a full simulate. The other settings are :func:`optimize`'s.

    Returns a frozen dataclass with the fields of the ``--json`` object (``files`` empty),
    plus ``csv`` and ``svg``: the texts of the files the CLI writes.
    """
    try:
        first, second = objectives
    except (TypeError, ValueError):
        raise TypeError(f"objectives must be a pair of objective names, not {objectives!r}") from None
    if not (isinstance(first, str) and isinstance(second, str)):
        raise TypeError("objectives must be a pair of objective names (str)")
    settings = _settings(config, knots, free, margins, apex_margin, periodic, rate_bounds,
                         starts, max_evaluations, seed, threads)
    text, csv, svg = _native.optimize(config._native, "average_speed", **settings,
                                      pareto=(first, second, _int("points", points)))
    return _with_extras(
        "ParetoRecord",
        json.loads(text),
        {"csv": csv, "svg": svg},
        "The result of diametral.design.pareto: the fields of `diametral design optimize "
        "--pareto --json`, plus `csv` and `svg` (the texts of its files).",
    )
