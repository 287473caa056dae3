"""Configuration: the one source of defaults, TOML loading, overrides and validation.

Every key lives in a frozen dataclass per section (:mod:`ridgedyn.config.schema`), whose field
metadata carries the unit, the allowed range and a description; files, ``--set`` overrides and
presets become a validated configuration in :mod:`ridgedyn.config.loading`; presets are named overrides
(:mod:`ridgedyn.config.presets`). A key that the rest of the configuration switches off is refused,
not ignored (:mod:`ridgedyn.config.inert`). All values are SI.
"""
from ridgedyn.config.presets import PRESETS
from ridgedyn.config.inert import check_inert
from ridgedyn.config.schema import (
    INCH,
    SECTIONS,
    Config,
    ConfigError,
    ContactConfig,
    CoreConfig,
    DynamicConfig,
    FrictionConfig,
    GeometryConfig,
    LoadingConfig,
    MaterialConfig,
    MeshConfig,
    OutputConfig,
    QuasistaticConfig,
    ScanConfig,
    SpectrumConfig,
    SurfaceConfig,
    reference_table,
)
from ridgedyn.config.loading import from_dict, load_config, parse_overrides, parse_value, resolve_preset

__all__ = [
    "Config", "ConfigError", "PRESETS", "SECTIONS", "INCH", "load_config", "resolve_preset", "from_dict", "parse_overrides",
    "parse_value", "reference_table", "GeometryConfig", "MeshConfig", "MaterialConfig", "CoreConfig", "ContactConfig",
    "FrictionConfig", "LoadingConfig", "SurfaceConfig", "ScanConfig", "QuasistaticConfig", "DynamicConfig",
    "SpectrumConfig", "OutputConfig", "check_inert",
]
