"""Quasi-static stick/slip cascade of fingerprint ridges (the thesis's algorithm, exact and fast).

Public API
----------
run(cfg, model=None) -> xarray.Dataset
    One cascade run (stepping or event-driven, thesis or Coulomb friction).
summary(ds) -> dict
    Slip wavelength (robust and thesis definitions), transition distance, normal forces.
simulate, to_dataset
    The same in two halves (raw :class:`History`, reuse of a prebuilt model / tip system).
build_tip_system, TipSystem
    Condensed or full tip response of a :class:`ridgedyn.fem.model.SkinModel`.
indentation_profile
    Curvature rules (flat, thesis, geometric).
run_stepping, run_events, FrictionRule, History
    The two algorithms on a tip system.
"""
from quasistatic.cascade import FrictionRule, History, run_stepping
from quasistatic.events import crossing_travel, run_events
from quasistatic.loading import indentation_profile
from quasistatic.metrics import cascade_wavelength, pattern_period, slip_events, slip_wavelength
from quasistatic.results import (SoftSpringWarning, StepQuantizationWarning, check_spring, friction_rule, run, simulate, summary, tip_indentation,
                                 tip_system, to_dataset)
from quasistatic.tipsystem import TipSystem, build_tip_system, patch_transformation

__all__ = [
    "run", "summary", "simulate", "to_dataset", "tip_system", "tip_indentation", "friction_rule", "StepQuantizationWarning",
    "SoftSpringWarning", "check_spring",
    "FrictionRule", "History", "run_stepping", "run_events", "crossing_travel",
    "indentation_profile", "slip_events", "slip_wavelength", "pattern_period", "cascade_wavelength",
    "TipSystem", "build_tip_system", "patch_transformation",
]
