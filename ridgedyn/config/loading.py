"""Configuration loading: TOML files, presets and ``--set`` overrides into a validated :class:`Config`.

The one preset rule of every command is :func:`resolve_preset`; deprecated key names
(:data:`ridgedyn.config.schema.DEPRECATED_KEYS`) are mapped to their replacements here, with a warning.
"""
from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import fields
from pathlib import Path
from typing import Any

from ridgedyn.config.schema import DEPRECATED_KEYS, SECTIONS, Config, ConfigError, _warn_deprecated


def _renamed_dotted(items: dict) -> dict:
    """Dotted keys with deprecated names replaced (warning once each); both names in one source is an error."""
    out = {}
    for dotted, val in items.items():
        new = DEPRECATED_KEYS.get(dotted)
        if new is not None:
            if new in items:
                raise ConfigError(f"{dotted} is the deprecated name of {new}; give only {new}")
            _warn_deprecated(dotted, stacklevel=5)
            dotted = new
        out[dotted] = val
    return out


def _renamed_nested(data: dict) -> dict:
    """:func:`_renamed_dotted` for ``{section: {key: value}}`` data (non-table sections are left for validation)."""
    if not isinstance(data, dict) or not any(isinstance(v, dict) and any(f"{s}.{k}" in DEPRECATED_KEYS for k in v)
                                             for s, v in data.items()):
        return data
    flat = {f"{s}.{k}": val for s, v in data.items() if isinstance(v, dict) for k, val in v.items()}
    out = {s: ({} if isinstance(v, dict) else v) for s, v in data.items()}
    for dotted, val in _renamed_dotted(flat).items():
        sec, _, key = dotted.partition(".")
        out.setdefault(sec, {})[key] = val
    return out


def parse_value(text: str) -> Any:
    """Parse a ``--set`` right-hand side as a TOML value (bare words become strings)."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """Turn ``["section.key=value", ...]`` into ``{"section.key": value}``."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ConfigError(f"--set expects section.key=value, got {item!r}")
        key, _, val = item.partition("=")
        if not key.strip():
            raise ConfigError(f"--set expects section.key=value, got {item!r} (an empty key before '=')")
        out[key.strip()] = parse_value(val.strip())
    return out


def from_dict(data: dict, overrides: dict[str, Any] | None = None) -> Config:
    """Build a validated :class:`Config` from nested dict data plus dotted overrides."""
    if not isinstance(data, dict):
        raise ConfigError(f"configuration must be a table of sections, got {type(data).__name__}")
    data = _renamed_nested(data)
    overrides = _renamed_dotted(overrides or {})
    merged: dict[str, dict] = {}
    for sec, vals in data.items():
        if sec not in SECTIONS:
            what = "an empty section name" if sec == "" else f"unknown section {sec!r}"
            raise ConfigError(f"{what}; allowed: {', '.join(SECTIONS)}")
        if not isinstance(vals, dict):
            raise ConfigError(f"section {sec!r} must be a table of keys, got {vals!r}")
        merged[sec] = dict(vals)
    for dotted, val in (overrides or {}).items():
        sec, _, key = dotted.partition(".")
        if sec not in SECTIONS or not key:
            why = ("an empty key" if not dotted.strip() else "an empty section name" if not sec else
                   "no key name after the section" if sec in SECTIONS else "unknown section")
            raise ConfigError(f"unknown key {dotted!r} ({why}); keys look like section.key with section in: "
                              f"{', '.join(SECTIONS)}")
        merged.setdefault(sec, {})[key] = val
    kwargs = {}
    for sec, vals in merged.items():
        cls = SECTIONS[sec]
        known = {f.name for f in fields(cls)}
        for k in vals:
            if k not in known:
                name = f"{sec}.{k}"  # repr() when it holds control/line-break characters: one-line message
                what = (f"an empty key name in [{sec}]" if k == "" else
                        f"unknown key {name if name.isprintable() else repr(name)}")
                raise ConfigError(f"{what}; allowed in [{sec}]: {', '.join(sorted(known))}")
        kwargs[sec] = cls(**vals)
    return Config(**kwargs)


def resolve_preset(cli: str | None, file: str | None, default: str | None) -> str | None:
    """The one preset rule of every command: ``--preset``, else the file's ``preset`` key, else ``default``.

    ``default`` is the command's own (``"dynamic"`` for dynamic runs: the ``dynamic`` command,
    ``sweep --mode dynamic`` and the main job's dynamic stage; none otherwise).
    """
    for name in (cli, file, default):
        if name is not None:
            return name
    return None


def load_config(path: str | Path | None = None, overrides: dict[str, Any] | list[str] | None = None,
                preset: str | None = None, default_preset: str | None = None) -> Config:
    """Load a configuration.

    Parameters
    ----------
    path
        TOML file, or ``None`` for the built-in defaults. Besides its sections it may name its preset
        with a top-level ``preset = "name"`` key.
    overrides
        Dotted-key overrides, as a dict or as ``--set`` strings.
    preset
        Name of a built-in preset (:data:`PRESETS`) applied before file and overrides; overrides the
        file's ``preset`` key.
    default_preset
        Preset used when neither ``preset`` nor the file names one (:func:`resolve_preset`).

    Returns
    -------
    Config
        With the preset it was resolved from in ``Config.preset`` ("" for none).

    Raises
    ------
    ConfigError
        On a missing or malformed file, an unknown key or preset, a wrong type or an out-of-range value.
    """
    if isinstance(overrides, list):
        overrides = parse_overrides(overrides)
    from ridgedyn.config.presets import PRESETS

    file_data: dict = {}
    if path is not None:
        p = Path(path)
        if not str(path) or not p.is_file():
            raise ConfigError(f"config file {str(path)!r} does not exist or is not a file")
        try:
            file_data = tomllib.loads(p.read_bytes().decode("utf-8"))
        except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            raise ConfigError(f"config file {str(p)!r} is not valid TOML: {str(exc).splitlines()[0]}") from None
    file_preset = file_data.pop("preset", None)
    if file_preset is not None and not (isinstance(file_preset, str) and file_preset in PRESETS):
        raise ConfigError(f"preset (top-level key of {str(path)!r}) must be one of {', '.join(PRESETS)}, "
                          f"got {file_preset!r}")
    preset = resolve_preset(preset, file_preset, default_preset)
    data: dict = {}
    if preset is not None:
        if preset not in PRESETS:
            raise ConfigError(f"preset must be one of {', '.join(PRESETS)}, got {preset!r}")
        for dotted, val in PRESETS[preset].items():
            sec, _, key = dotted.partition(".")
            data.setdefault(sec, {})[key] = val
    if path is not None:
        for sec, vals in _renamed_nested(file_data).items():
            if isinstance(vals, dict) and isinstance(data.get(sec), dict):
                data[sec] = {**data[sec], **vals}
            else:
                data[sec] = vals
    return dataclasses.replace(from_dict(data, overrides), preset=preset or "")
