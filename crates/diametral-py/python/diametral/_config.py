"""Configs: presets, TOML files and text, ``replace`` and dict-like read access."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from typing import Any, Dict, List, Optional, Tuple, Union

from . import _native

__all__ = ["Config", "preset", "load", "presets"]


def _leaves(prefix: str, value: Any, out: List[str]) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _leaves(f"{prefix}.{k}" if prefix else k, v, out)
    else:
        out.append(prefix)


class Config(Mapping):
    """A complete, validated config: the robot, the gait, the run and the force settings.

    Immutable. Read it like a dict by dotted key path (``config["gait.theta0_deg"]``, or a
    section: ``config["robot"]`` is a dict); iterating yields every leaf key. Make a changed
    copy with :meth:`replace`. Every ``Config`` has passed the same validation as
    ``diametral check``: a bad one raises :class:`diametral.ConfigError` when it is made.

    Build one with :func:`diametral.preset`, :func:`diametral.load` or
    :meth:`Config.from_toml`.
    """

    __slots__ = ("_native", "_data_cache")

    def __init__(self, native: "_native.NativeConfig") -> None:
        if not isinstance(native, _native.NativeConfig):
            raise TypeError(
                "make a Config with diametral.preset(name), diametral.load(path) "
                "or Config.from_toml(text)"
            )
        self._native = native
        self._data_cache: Optional[Dict[str, Any]] = None

    # -- construction -------------------------------------------------------------------

    @classmethod
    def from_toml(cls, text: str, name: str = "<string>") -> "Config":
        """Parse TOML ``text`` (the format of docs/config.md); ``name`` names it in error
        messages and in the ``source`` of ``summary.json`` (as a file path).

        Raises :class:`diametral.ConfigError` with the CLI's message for a bad config.
        """
        if not isinstance(text, str):
            raise TypeError(f"text must be a str, not {type(text).__name__}")
        return cls(_native.NativeConfig.from_toml(text, str(name)))

    def to_toml(self) -> str:
        """The config as complete, commented TOML (what ``diametral show-config`` prints);
        :meth:`from_toml` parses it back to an equal config."""
        return self._native.to_toml()

    def replace(self, changes: Optional[Mapping[str, Any]] = None, /, **sections: Any) -> "Config":
        """A new config with some values changed, e.g.
        ``config.replace({"gait.theta0_deg": 72.0, "gait.profile.rate_mps": 0.22})``.

        Keys are dotted paths as in the TOML file; a value may be a number, an integer, a
        string, a dict (a whole table, e.g. ``{"gait.profile": {"kind": "smooth", ...}}``)
        or ``None`` (remove the key: its default applies). Setting ``gait.profile.kind`` to
        another kind starts that profile afresh: give its keys too. The result is
        validated exactly as a config file with those values: a bad key, type or value
        raises :class:`diametral.ConfigError` with the CLI's message.
        """
        items: Dict[str, Any] = {}
        if changes is not None:
            if not isinstance(changes, Mapping):
                raise TypeError(
                    f"replace() takes a mapping of dotted keys to values, not {type(changes).__name__}"
                )
            items.update(changes)
        items.update(sections)
        for k in items:
            if not isinstance(k, str):
                raise TypeError(f"config keys are dotted strings, not {type(k).__name__}: {k!r}")
        return Config(self._native.replace(list(items.items())))

    # -- reading ------------------------------------------------------------------------

    @property
    def _data(self) -> Dict[str, Any]:
        if self._data_cache is None:
            self._data_cache = json.loads(self._native.to_json())
        return self._data_cache

    @property
    def source(self) -> Tuple[str, str]:
        """Where the config came from: ``("preset", name)`` or ``("file", path)``."""
        kind, name = self._native.source()
        return (kind, name)

    def to_dict(self) -> Dict[str, Any]:
        """The effective config as nested dicts (the ``config`` object of ``summary.json``)."""
        return json.loads(self._native.to_json())

    def __getitem__(self, key: str) -> Any:
        if not isinstance(key, str):
            raise KeyError(key)
        value: Any = self._data
        for part in key.split("."):
            if not isinstance(value, dict) or part not in value:
                raise KeyError(key)
            value = value[part]
        if isinstance(value, dict):
            return json.loads(json.dumps(value))  # a copy: the config stays immutable
        return value

    def __iter__(self) -> Iterator[str]:
        out: List[str] = []
        _leaves("", self._data, out)
        return iter(out)

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def __contains__(self, key: object) -> bool:
        if not isinstance(key, str):
            return False
        try:
            self[key]
        except KeyError:
            return False
        return True

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Config):
            return self._native == other._native
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self._native.to_json())

    def __repr__(self) -> str:
        kind, name = self.source
        return f"<diametral.Config from {kind} {name!r}>"


def preset(name: str) -> Config:
    """The built-in config ``name`` (see :func:`presets`): ``paper-sim1``, ``paper-sim2``,
    ``rigid-sim1``, ``four-legs``. Raises :class:`diametral.ConfigError` for an unknown name."""
    if not isinstance(name, str):
        raise TypeError(f"a preset name is a str, not {type(name).__name__}")
    return Config(_native.NativeConfig.preset(name))


def load(path: Union[str, "os.PathLike[str]"]) -> Config:
    """The TOML config file at ``path``. Raises :class:`diametral.ConfigError` with the
    CLI's message (file, line, column, field, value, allowed range) for a bad file."""
    return Config(_native.NativeConfig.load(os.fspath(path)))


def presets() -> Dict[str, str]:
    """Every built-in preset: name -> one-line description."""
    return dict(_native.presets())
