"""Model keys that the rest of the configuration switches off: giving one is refused, not ignored.

A key such as ``surface.wavelength`` describes one variant of the model (the sine grating); with
``surface.kind = 'random'`` nothing reads it. A run that silently ignored it would answer a
different question from the one asked and look like an answer to it, so a key of a variant that is
not selected must keep the value it would have had anyway: the preset's, else the default. Any
other value is refused with one line naming the key, the value it must keep, and the switch that
would make it count (:func:`check_inert`, run by :func:`ridgedyn.physics.preflight.preflight`).

Comparing with the preset's value, not with "was the key written", keeps the round trip of a
resolved configuration (``ridgedyn config``, ``Config.to_toml``) loadable: it writes every key, each
at its resolved value.

Only keys that change the *physical problem* are held to this (the texture, the loading, the core,
the skin law, the ridge shape, the scan's reversal, the friction law's reference pressure). A
numerical setting of a method that is not in use (``dynamic.modal_cutoff`` under the explicit solver,
``mesh.contact_band`` without ``mesh.contact_spacing``) changes no answer, and one file may carry the
settings of both solvers.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable

from ridgedyn.config.loading import load_config
from ridgedyn.config.schema import Config, ConfigError


#: The stages of a run (:data:`ridgedyn.physics.preflight.STAGES`) that the rules name.
MESH, QUASISTATIC, DYNAMIC = "mesh", "quasistatic", "dynamic"


@dataclass(frozen=True)
class InertRule:
    """The ``keys`` of ``section`` are read by the ``stages`` only when ``active(section.switch)``; ``when`` says
    so in words."""

    section: str
    keys: tuple[str, ...]
    switch: str
    active: Callable[[Any], bool]
    when: str
    stages: tuple[str, ...] = (DYNAMIC,)

    def names(self) -> list[str]:
        """The rule's keys, dotted."""
        return [f"{self.section}.{k}" for k in self.keys]

    def setting(self, cfg: Config) -> Any:
        """The switch's value in ``cfg``."""
        return getattr(getattr(cfg, self.section), self.switch)

    def on(self, cfg: Config) -> bool:
        """Whether ``cfg`` selects the variant whose keys these are."""
        return self.active(self.setting(cfg))


def _one_of(*values):
    return lambda v: v in values


#: Every switch of a model variant, the keys only that variant reads, and the stages that read them.
RULES: tuple[InertRule, ...] = (
    InertRule("surface", ("amplitude", "wavelength"), "kind", _one_of("sine"), "surface.kind = 'sine'"),
    InertRule("surface", ("rms", "hurst", "lambda_min", "lambda_max", "length", "seed", "points_per_lambda_min"), "kind", _one_of("random"),
              "surface.kind = 'random'"),
    InertRule("surface", ("file", "fill"), "kind", _one_of("file"), "surface.kind = 'file'"),
    InertRule("loading", ("normal_force", "core_mass"), "mode", _one_of("force"), "loading.mode = 'force'"),
    InertRule("loading", ("curvature_radius",), "curvature", _one_of("thesis", "geometric"),
              "loading.curvature is 'thesis' or 'geometric'", (QUASISTATIC,)),
    InertRule("core", ("fluid_bulk_modulus", "fluid_thickness", "fluid_density"), "model", _one_of("fluid"),
              "core.model = 'fluid'", (MESH, DYNAMIC)),
    InertRule("material", tuple(f"prony_{p}{i}" for i in (1, 2, 3) for p in ("g", "tau")), "model", _one_of("prony"),
              "material.model = 'prony'"),
    InertRule("geometry", ("tip_radius",), "ridge_profile", _one_of("rounded"), "geometry.ridge_profile = 'rounded'",
              (MESH, QUASISTATIC, DYNAMIC)),
    InertRule("geometry", ("top_width",), "ridge_profile", _one_of("trapezoid"), "geometry.ridge_profile = 'trapezoid'",
              (MESH, QUASISTATIC, DYNAMIC)),
    InertRule("scan", ("reverse_time",), "profile", _one_of("reverse", "vshape"), "scan.profile is 'reverse' or 'vshape'"),
    InertRule("friction", ("reference_pressure",), "pressure_exponent", lambda m: m != 1.0,
              "friction.pressure_exponent < 1"),
)


@lru_cache(maxsize=None)
def baseline(preset: str) -> Config:
    """The configuration of ``preset`` alone (``""``: the built-in defaults): the values inert keys must keep."""
    return load_config(preset=preset or None)


def _rules(stages) -> list[InertRule]:
    stages = set(stages)
    return [r for r in RULES if stages & set(r.stages)]


def inert_changes(cfg: Config, stages=(MESH, QUASISTATIC, DYNAMIC)) -> list[tuple[InertRule, str, Any, Any]]:
    """``(rule, key, value, kept)`` for every key that ``cfg`` sets to a value other than its preset's (``kept``)
    although its switch turns it off, among the rules of the ``stages`` run."""
    base = baseline(cfg.preset)
    out = []
    for rule in _rules(stages):
        if rule.on(cfg):
            continue
        sec, ref = getattr(cfg, rule.section), getattr(base, rule.section)
        out += [(rule, k, getattr(sec, k), getattr(ref, k)) for k in rule.keys if getattr(sec, k) != getattr(ref, k)]
    return out


def check_job(parts) -> None:
    """Refuse a key that a job's configurations set although none of them reads it.

    ``parts`` : ``[(cfg, stages)]``, the configuration each group of stages of one job runs on (the main job
    runs its mesh and quasi-static stages on the thesis's defaults and its dynamic stage on a preset of its
    own, and its ``--set`` goes to both: a fluid-core key is read by the dynamic stage even though the
    thesis's rigid base ignores it). Raises :class:`ConfigError` for the first such key.
    """
    read = {name for cfg, stages in parts for r in _rules(stages) if r.on(cfg) for name in r.names()}
    for cfg, stages in parts:
        for rule, key, value, kept in inert_changes(cfg, stages):
            if f"{rule.section}.{key}" in read:
                continue
            whose = f"its value under preset {cfg.preset}" if cfg.preset else "its default"
            raise ConfigError(f"{rule.section}.{key} must be {kept!r} ({whose}: it has no effect with "
                              f"{rule.section}.{rule.switch} = {rule.setting(cfg)!r}, only when {rule.when}), got {value!r}")


def check_inert(cfg: Config, stages=(MESH, QUASISTATIC, DYNAMIC)) -> None:
    """Raise :class:`ConfigError` for the first key ``cfg`` sets that its configuration switches off in the
    ``stages`` run (:data:`RULES`)."""
    check_job([(cfg, tuple(stages))])
